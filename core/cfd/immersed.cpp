#include "core/cfd/immersed.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace beamride::cfd {

namespace {

// Cell-centre lattice coordinates of x: cell (i, j, k) has centre at integer (i, j, k).
Vec3 lattice(const Grid& g, const Vec3& x) {
  Vec3 q;
  for (int d = 0; d < 3; ++d) q[d] = (x[d] - g.origin()[d]) / g.spacing(d) - 0.5;
  return q;
}

// Whether the segment a→b, both ends outside the solids (phi >= 0), meets a solid: sphere tracing
// with the signed distance (a step never overshoots the surface); walls thinner than 1e-3 of the
// segment are not seen.
bool segment_meets_solid(const SolidShape& shape, const Vec3& a, const Vec3& b, double phi_a, double phi_b) {
  const double len = norm(b - a);
  if (phi_a + phi_b >= len) return false;  // the two balls of clearance cover the segment
  const Vec3 dir = (1.0 / len) * (b - a);
  double t = phi_a;
  for (int it = 0; it < 256 && t < len; ++it) {
    const double phi = shape.distance(a + t * dir);
    if (phi <= 0.0) return true;
    t += std::max(phi, 1e-3 * len);
  }
  return false;
}

}  // namespace

SolidShape SolidShape::of(const BodyOfRevolution& body) {
  return {[body](const Vec3& p) { return body.distance(p); },
          [body](const Vec3& p) { return body.normal(p); }};
}

Vec3 central_difference_normal(const std::function<double(const Vec3&)>& distance, const Vec3& p,
                               double step) {
  Vec3 g;
  for (int m = 0; m < 3; ++m) {
    Vec3 a = p, b = p;
    a[m] += step;
    b[m] -= step;
    g[m] = distance(a) - distance(b);
  }
  const double l = norm(g);
  if (!(l > 0.0)) throw std::invalid_argument("SolidShape: zero gradient of the signed distance");
  return (1.0 / l) * g;
}

Vec3 SolidShape::normal_at(const Vec3& p, double h) const {
  if (normal) return normal(p);
  return central_difference_normal(distance, p, 1e-3 * h);
}

ImmersedBoundary::ImmersedBoundary(const Grid& grid, const BodyOfRevolution& body, WallModel walls)
    : ImmersedBoundary(grid, SolidShape::of(body), walls) {}

ImmersedBoundary::ImmersedBoundary(const Grid& grid, const SolidShape& shape, WallModel walls,
                                   Redistribution redistribution) {
  if (!grid.has_lattice())
    throw std::invalid_argument(
        "ImmersedBoundary: needs a block with a uniform lattice (Cartesian or axisymmetric)");
  if (!shape.distance) throw std::invalid_argument("ImmersedBoundary: no signed distance");
  shape_ = shape;
  if (walls == WallModel::cut_cell)
    classify_cut(grid, shape, redistribution);
  else
    classify(grid, shape);
}

// Cut-cell walls: fluid wherever kappa > 0; the covered cells near the fluid are ghost cells as
// with the staircase (their image points feed the reconstruction stencils of the cut cells).
void ImmersedBoundary::classify_cut(const Grid& grid, const SolidShape& shape,
                                    Redistribution redistribution) {
  cut_.emplace(grid, shape, 8, redistribution);
  const Extent& e = grid.extent();
  fluid_.assign(e.cells_with_ghosts(), 1.0);
  walls_.assign(e.cells_with_ghosts(), 0);
  const std::vector<double>& kappa = cut_->kappa();
  for (int k = -e.ng; k < e.nk + e.ng; ++k)
    for (int j = -e.ng; j < e.nj + e.ng; ++j)
      for (int i = -e.ng; i < e.ni + e.ng; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (kappa[c] > 0.0) continue;
        fluid_[c] = 0.0;
        if (i >= 0 && i < e.ni && j >= 0 && j < e.nj && k >= 0 && k < e.nk) ++solid_count_;
      }
  find_ghosts(grid, shape, cut_->center_distance());
}

void ImmersedBoundary::classify(const Grid& grid, const SolidShape& shape) {
  const Extent& e = grid.extent();
  fluid_.assign(e.cells_with_ghosts(), 1.0);
  walls_.assign(e.cells_with_ghosts(), 0);
  std::vector<double> phi(e.cells_with_ghosts());
  for (int k = -e.ng; k < e.nk + e.ng; ++k)
    for (int j = -e.ng; j < e.nj + e.ng; ++j)
      for (int i = -e.ng; i < e.ni + e.ng; ++i) {
        const std::size_t c = e.index(i, j, k);
        phi[c] = shape.distance(grid.center(i, j, k));
        if (!std::isfinite(phi[c]))
          throw std::invalid_argument("ImmersedBoundary: signed distance not finite");
        if (phi[c] < 0.0) {
          fluid_[c] = 0.0;
          if (i >= 0 && i < e.ni && j >= 0 && j < e.nj && k >= 0 && k < e.nk) ++solid_count_;
        }
      }
  // Wall faces: the lower face of cell c in direction d, for the faces the sweep computes (interior
  // cells' faces, including the block's boundary faces).
  for (int d = 0; d < 3; ++d) {
    if (e.n(d) == 1) continue;  // inactive direction: no faces
    const std::ptrdiff_t s = e.stride(d);
    for (int k = 0; k < e.nk + (d == 2); ++k)
      for (int j = 0; j < e.nj + (d == 1); ++j)
        for (int i = 0; i < e.ni + (d == 0); ++i) {
          const std::size_t c = e.index(i, j, k), lo = c - s;
          const bool fl = fluid_[lo] != 0.0, fu = fluid_[c] != 0.0;
          if (!fl && !fu) continue;
          bool wall = fl != fu;
          if (!wall) {
            int q[3] = {i, j, k};
            --q[d];
            // traced from both ends, so that mirror-image faces get the same answer
            const Vec3 a = grid.center(q[0], q[1], q[2]), b = grid.center(i, j, k);
            wall = segment_meets_solid(shape, a, b, phi[lo], phi[c]) ||
                   segment_meets_solid(shape, b, a, phi[c], phi[lo]);
            if (wall) ++thin_count_;
          }
          if (wall) {
            walls_[c] |= std::uint8_t(1u << d);
            ++wall_count_;
            // the fluid cells on either side keep their distance to the surface and its normal
            for (std::size_t fc : {lo, c}) {
              if (fluid_[fc] == 0.0) continue;
              if (wall_cell_index_.empty()) wall_cell_index_.assign(e.cells_with_ghosts(), -1);
              if (wall_cell_index_[fc] >= 0) continue;
              const int si = e.si(), sj = e.sj();
              const Vec3 x = grid.center(int(fc % si) - e.ng, int((fc / si) % sj) - e.ng,
                                         int(fc / (std::size_t(si) * sj)) - e.ng);
              double h = 0.0;
              for (int dd = 0; dd < 3; ++dd)
                if (e.n(dd) > 1) h = std::max(h, grid.spacing(dd));
              wall_cell_index_[fc] = std::int32_t(wall_cells_.size());
              wall_cells_.push_back({phi[fc], shape.normal_at(x, h)});
            }
          }
        }
  }
  find_ghosts(grid, shape, phi);
}

// Ghost cells: solid cells with a fluid cell within ng cells along a grid direction (the reach of
// the reconstruction stencil); their image point is mirrored across the surface, at least half a
// cell into the fluid so that its interpolation stencil holds fluid cells.
void ImmersedBoundary::find_ghosts(const Grid& grid, const SolidShape& shape,
                                   const std::vector<double>& phi) {
  const Extent& e = grid.extent();
  double h = 0.0;
  for (int d = 0; d < 3; ++d)
    if (e.n(d) > 1) h = std::max(h, grid.spacing(d));
  for (int k = -e.ng; k < e.nk + e.ng; ++k)
    for (int j = -e.ng; j < e.nj + e.ng; ++j)
      for (int i = -e.ng; i < e.ni + e.ng; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (fluid_[c] != 0.0) continue;
        // cut cells: the block's ghost layers keep the boundary condition's states
        if (cut_ && !(i >= 0 && i < e.ni && j >= 0 && j < e.nj && k >= 0 && k < e.nk)) continue;
        bool near = false;
        for (int d = 0; d < 3 && !near; ++d)
          for (int m = -e.ng; m <= e.ng && !near; ++m) {
            int q[3] = {i, j, k};
            q[d] += m;
            if (q[d] < -e.ng || q[d] >= e.n(d) + e.ng) continue;
            near = fluid_[e.index(q[0], q[1], q[2])] != 0.0;
          }
        if (!near) continue;
        GhostCell g;
        g.cell = c;
        const Vec3 xc = grid.center(i, j, k);
        g.normal = shape.normal_at(xc, h);
        const double depth = std::max(-phi[c], 0.0);
        Vec3 xi = xc + (2.0 * depth) * g.normal;
        if (depth < 0.5 * h) xi = xc + (depth + 0.5 * h) * g.normal;
        bool found = false;
        for (int attempt = 0; attempt < 4 && !found; ++attempt) {
          const Vec3 q = lattice(grid, xi);
          int base[3];
          double t[3];
          for (int d = 0; d < 3; ++d) {
            base[d] = std::clamp(int(std::floor(q[d])), -e.ng, e.n(d) + e.ng - 2);
            t[d] = std::clamp(q[d] - base[d], 0.0, 1.0);
          }
          double wsum = 0.0;
          for (int n = 0; n < 8; ++n) {
            const int di = n & 1, dj = (n >> 1) & 1, dk = (n >> 2) & 1;
            const std::size_t dc = e.index(base[0] + di, base[1] + dj, base[2] + dk);
            const double w = (di ? t[0] : 1 - t[0]) * (dj ? t[1] : 1 - t[1]) * (dk ? t[2] : 1 - t[2]);
            g.donor[n] = dc;
            g.weight[n] = fluid_[dc] != 0.0 ? w : 0.0;
            wsum += g.weight[n];
          }
          if (wsum > 1e-3) {
            for (double& w : g.weight) w /= wsum;
            found = true;
          } else {
            xi = xi + (0.5 * h) * g.normal;  // push the image point further out
          }
        }
        // A solid cell whose image finds no fluid (a wall thinner than the lattice resolves, seen
        // edge-on) keeps a copy of its nearest fluid neighbour: it only feeds limited slopes, the wall
        // faces themselves take each side's own mirror state.
        if (!found) {
          double best = -1.0;
          for (int d = 0; d < 3; ++d)
            for (int m : {-1, 1}) {
              int q[3] = {i, j, k};
              q[d] += m;
              if (q[d] < -e.ng || q[d] >= e.n(d) + e.ng) continue;
              const std::size_t dc = e.index(q[0], q[1], q[2]);
              if (fluid_[dc] != 0.0 && phi[dc] > best) {
                best = phi[dc];
                g.donor.fill(dc);
                g.weight.fill(0.0);
                g.weight[0] = 1.0;
              }
            }
          if (best < 0.0) continue;  // no fluid neighbour along the axes: stencils never reach it
        }
        ghosts_.push_back(g);
        ghost_center_.push_back(xc);
      }
}

void ImmersedBoundary::fill(Field& w) const {
  double* v[kNumVars];
  for (int n = 0; n < kNumVars; ++n) v[n] = w.var(n);
  // Ghost cells read fluid donors only, so the order of filling does not matter.
  for (std::size_t gi = 0; gi < ghosts_.size(); ++gi) {
    const GhostCell& g = ghosts_[gi];
    double q[kNumVars] = {0, 0, 0, 0, 0};
    for (int n = 0; n < 8; ++n) {
      const double wt = g.weight[n];
      if (wt == 0.0) continue;
      for (int m = 0; m < kNumVars; ++m) q[m] += wt * v[m][g.donor[n]];
    }
    // velocity reflected relative to the wall: v' = v - 2 ((v - V_wall) . n) n
    const Vec3 vw = motion_.at(ghost_center_[gi]);
    const double vn =
        (q[1] - vw[0]) * g.normal[0] + (q[2] - vw[1]) * g.normal[1] + (q[3] - vw[2]) * g.normal[2];
    v[0][g.cell] = q[0];
    if (no_slip_)  // the velocity relative to the wall reversed as a whole
      for (int m = 0; m < 3; ++m) v[1 + m][g.cell] = 2.0 * vw[m] - q[1 + m];
    else
      for (int m = 0; m < 3; ++m) v[1 + m][g.cell] = q[1 + m] - 2.0 * vn * g.normal[m];
    v[4][g.cell] = q[4];
  }
}

double interpolate(const Grid& grid, const Field& w, int var, const Vec3& x) {
  if (!grid.has_lattice()) throw std::invalid_argument("interpolate: needs a block with a uniform lattice");
  const Extent& e = grid.extent();
  const Vec3 q = lattice(grid, x);
  int base[3];
  double t[3];
  for (int d = 0; d < 3; ++d) {
    if (e.n(d) == 1) {  // inactive direction: the single cell
      base[d] = 0, t[d] = 0.0;
      continue;
    }
    const double qc = std::clamp(q[d], 0.0, double(e.n(d) - 1));
    base[d] = std::min(int(std::floor(qc)), e.n(d) - 2);
    t[d] = qc - base[d];
  }
  const double* a = w.var(var);
  double r = 0.0;
  for (int n = 0; n < 8; ++n) {
    const int di = n & 1, dj = (n >> 1) & 1, dk = (n >> 2) & 1;
    const double wt = (di ? t[0] : 1 - t[0]) * (dj ? t[1] : 1 - t[1]) * (dk ? t[2] : 1 - t[2]);
    if (wt == 0.0) continue;
    r += wt * a[e.index(base[0] + di, base[1] + dj, base[2] + dk)];
  }
  return r;
}

ForceMoment integrate_pressure(const Grid& grid, const Field& w, const Surface& surface,
                               const Vec3& reference) {
  ForceMoment fm;
  for (std::size_t t = 0; t < surface.area.size(); ++t) {
    const double p = interpolate(grid, w, IPR, surface.centroid[t]);
    const Vec3 f = (-p) * surface.area[t];
    fm.force = fm.force + f;
    fm.moment = fm.moment + cross(surface.centroid[t] - reference, f);
  }
  return fm;
}

}  // namespace beamride::cfd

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
}  // namespace

ImmersedBoundary::ImmersedBoundary(const Grid& grid, const BodyOfRevolution& body) : body_(body) {
  if (!grid.is_uniform()) throw std::invalid_argument("ImmersedBoundary: needs a uniform Cartesian block");
  const Extent& e = grid.extent();
  fluid_.assign(e.cells_with_ghosts(), 1.0);
  std::vector<double> phi(e.cells_with_ghosts());
  for (int k = -e.ng; k < e.nk + e.ng; ++k)
    for (int j = -e.ng; j < e.nj + e.ng; ++j)
      for (int i = -e.ng; i < e.ni + e.ng; ++i) {
        const std::size_t c = e.index(i, j, k);
        phi[c] = body_.distance(grid.center(i, j, k));
        if (phi[c] < 0.0) {
          fluid_[c] = 0.0;
          ++solid_count_;
        }
      }
  // Ghost cells: solid cells with a fluid cell within ng cells along a grid direction (the reach of
  // the reconstruction stencil).
  const double h = std::max({grid.spacing(0), grid.spacing(1), grid.spacing(2)});
  for (int k = -e.ng; k < e.nk + e.ng; ++k)
    for (int j = -e.ng; j < e.nj + e.ng; ++j)
      for (int i = -e.ng; i < e.ni + e.ng; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (fluid_[c] != 0.0) continue;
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
        g.normal = body_.normal(xc);
        // image point: mirrored across the surface, at least half a cell into the fluid so that its
        // interpolation stencil holds fluid cells
        const double depth = std::max(-phi[c], 0.0);
        Vec3 xi = xc + (2.0 * depth) * g.normal;
        if (depth < 0.5 * h) xi = xc + (depth + 0.5 * h) * g.normal;
        for (int attempt = 0; attempt < 4; ++attempt) {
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
            break;
          }
          if (attempt == 3)
            throw std::invalid_argument(
                "ImmersedBoundary: no fluid cell near the image point of a ghost cell "
                "(the body is thinner than the grid resolves)");
          xi = xi + (0.5 * h) * g.normal;  // push the image point further out
        }
        ghosts_.push_back(g);
      }
}

void ImmersedBoundary::fill(Field& w) const {
  double* v[kNumVars];
  for (int n = 0; n < kNumVars; ++n) v[n] = w.var(n);
  // Ghost cells read fluid donors only, so the order of filling does not matter (and threads could
  // share the list); the list is short compared with the block.
  for (const GhostCell& g : ghosts_) {
    double q[kNumVars] = {0, 0, 0, 0, 0};
    for (int n = 0; n < 8; ++n) {
      const double wt = g.weight[n];
      if (wt == 0.0) continue;
      for (int m = 0; m < kNumVars; ++m) q[m] += wt * v[m][g.donor[n]];
    }
    const double vn = q[1] * g.normal[0] + q[2] * g.normal[1] + q[3] * g.normal[2];
    v[0][g.cell] = q[0];
    for (int m = 0; m < 3; ++m) v[1 + m][g.cell] = q[1 + m] - 2.0 * vn * g.normal[m];
    v[4][g.cell] = q[4];
  }
}

double interpolate(const Grid& grid, const Field& w, int var, const Vec3& x) {
  if (!grid.is_uniform()) throw std::invalid_argument("interpolate: needs a uniform Cartesian block");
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

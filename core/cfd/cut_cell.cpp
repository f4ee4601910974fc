#include "core/cfd/cut_cell.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

#include "core/cfd/immersed.hpp"

namespace beamride::cfd {

namespace {

// Fluid fraction of a sub-cell (or sub-face) whose centre is at signed distance phi, for a plane of
// the given extent across it, sum_d |n_d| s_d: exact for a plane along a lattice direction, the
// linear-phi estimate otherwise.
double fraction(double phi, double extent) {
  return std::clamp(0.5 + phi / extent, 0.0, 1.0);
}

// The 2*dims-connected components of the set cells of an n[0] x n[1] x n[2] grid (inactive
// directions of size 1): label[s] = the component of cell s (0, 1, ...), -1 outside the set; returns
// their number.
int components(const std::vector<std::uint8_t>& set, const int n[3], std::vector<int>& label) {
  label.assign(set.size(), -1);
  std::vector<int> stack;
  int count = 0;
  for (int s = 0; s < int(set.size()); ++s) {
    if (!set[s] || label[s] >= 0) continue;
    stack.push_back(s);
    label[s] = count;
    while (!stack.empty()) {
      const int q = stack.back();
      stack.pop_back();
      const int a = q % n[0], b = (q / n[0]) % n[1], c = q / (n[0] * n[1]);
      const int nb[6][3] = {{a - 1, b, c}, {a + 1, b, c}, {a, b - 1, c},
                            {a, b + 1, c}, {a, b, c - 1}, {a, b, c + 1}};
      for (const auto& t : nb) {
        if (t[0] < 0 || t[0] >= n[0] || t[1] < 0 || t[1] >= n[1] || t[2] < 0 || t[2] >= n[2]) continue;
        const int r = (t[2] * n[1] + t[1]) * n[0] + t[0];
        if (set[r] && label[r] < 0) label[r] = count, stack.push_back(r);
      }
    }
    ++count;
  }
  return count;
}

// Covering the minor parts of a split cell: the sub-cells to make solid, given the components of its
// fluid-centred sub-cells and the r-weighted fluid wt f of every sub-cell. The part of largest fluid
// is kept; a sub-cell of another part is covered, and so is a sub-cell whose centre is in the solid
// (a sliver of fluid at most half its volume) with a face neighbour in a covered part and none in the
// kept one (its fluid lies on the covered side). Returns the covered fluid sum of wt f.
double cover_minor_parts(const std::vector<int>& label, int count, const std::vector<double>& wf,
                         const int n[3], std::vector<std::uint8_t>& covered) {
  std::vector<double> part(std::size_t(count), 0.0);
  for (std::size_t s = 0; s < label.size(); ++s)
    if (label[s] >= 0) part[std::size_t(label[s])] += wf[s];
  const int keep = int(std::max_element(part.begin(), part.end()) - part.begin());
  covered.assign(label.size(), 0);
  double sum = 0.0;
  for (int s = 0; s < int(label.size()); ++s) {
    bool cover = label[s] >= 0 && label[s] != keep;
    if (label[s] < 0 && wf[s] > 0.0) {
      const int a = s % n[0], b = (s / n[0]) % n[1], c = s / (n[0] * n[1]);
      const int nb[6][3] = {{a - 1, b, c}, {a + 1, b, c}, {a, b - 1, c},
                            {a, b + 1, c}, {a, b, c - 1}, {a, b, c + 1}};
      bool minor = false, kept = false;
      for (const auto& t : nb) {
        if (t[0] < 0 || t[0] >= n[0] || t[1] < 0 || t[1] >= n[1] || t[2] < 0 || t[2] >= n[2]) continue;
        const int l = label[std::size_t((t[2] * n[1] + t[1]) * n[0] + t[0])];
        minor = minor || (l >= 0 && l != keep);
        kept = kept || l == keep;
      }
      cover = minor && !kept;
    }
    if (cover) covered[std::size_t(s)] = 1, sum += wf[std::size_t(s)];
  }
  return sum;
}

}  // namespace

Redistribution parse_redistribution(const std::string& name) {
  const auto& names = redistribution_names();
  for (std::size_t q = 0; q < names.size(); ++q)
    if (name == names[q]) return Redistribution(q);
  throw std::invalid_argument("unknown redistribution '" + name +
                              "' (expected piecewise_constant, linear, linear_wall_bounds or weighted)");
}

CutCellGeometry::CutCellGeometry(const Grid& grid, const SolidShape& shape, int m,
                                 Redistribution redistribution)
    : redistribution_(redistribution) {
  if (!grid.has_lattice()) throw std::invalid_argument("cut-cell walls need a block with a uniform lattice");
  if (m < 2) throw std::invalid_argument("cut-cell walls: at least 2 sub-cells per direction");
  const Extent& e = grid.extent();
  const bool act[3] = {e.ni > 1, e.nj > 1, e.nk > 1};
  const bool axi = grid.is_axisymmetric();
  const std::size_t ncell = e.cells_with_ghosts();
  double hmax = 0.0, diag2 = 0.0;
  double sub[3];
  int ns[3];
  for (int d = 0; d < 3; ++d) {
    ns[d] = act[d] ? m : 1;
    sub[d] = grid.spacing(d) / ns[d];
    if (act[d]) hmax = std::max(hmax, grid.spacing(d)), diag2 += grid.spacing(d) * grid.spacing(d);
  }
  const double half_diag = 0.5 * std::sqrt(diag2);
  kappa_.assign(ncell, 1.0);
  phi_.assign(ncell, 0.0);
  volume_.assign(ncell, 0.0);
  std::vector<double> meridional(ncell, 1.0);
  std::vector<Vec3> fcentroid(ncell);
  std::vector<std::uint8_t> near(ncell, 0);
  const std::size_t nsub = std::size_t(ns[0]) * ns[1] * ns[2];
  std::vector<std::uint8_t> signs(nsub), mask;
  std::vector<int> label;
  std::vector<double> sub_wf(nsub), sub_f(nsub), sub_wt(nsub);
  std::vector<Vec3> sub_p(nsub);
  // the covered sub-cells of each covered cell (nsub per cell, in the order of covered_)
  std::vector<std::uint8_t> covered_subcells;
  std::vector<std::int32_t> covered_index(ncell, -1);
  for (int k = -e.ng; k < e.nk + e.ng; ++k)
    for (int j = -e.ng; j < e.nj + e.ng; ++j)
      for (int i = -e.ng; i < e.ni + e.ng; ++i) {
        const std::size_t c = e.index(i, j, k);
        const Vec3 xc = grid.center(i, j, k);
        const double phi = shape.distance(xc);
        if (!std::isfinite(phi)) throw std::invalid_argument("cut-cell walls: signed distance not finite");
        phi_[c] = phi;
        volume_[c] = grid.volume(i, j, k);
        fcentroid[c] = xc;
        if (phi > half_diag) continue;
        if (phi < -half_diag) {
          kappa_[c] = meridional[c] = 0.0;
          continue;
        }
        near[c] = 1;
        const Vec3 n = shape.normal_at(xc, hmax);
        double extent = 0.0;
        for (int d = 0; d < 3; ++d)
          if (act[d]) extent += std::fabs(n[d]) * sub[d];
        extent = std::max(extent, 1e-12 * hmax);
        double w = 0.0;
        int s = 0;
        for (int c2 = 0; c2 < ns[2]; ++c2)
          for (int b = 0; b < ns[1]; ++b)
            for (int a = 0; a < ns[0]; ++a, ++s) {
              const int q[3] = {a, b, c2};
              Vec3 p = xc;
              for (int d = 0; d < 3; ++d)
                if (act[d]) p[d] += ((q[d] + 0.5) / ns[d] - 0.5) * grid.spacing(d);
              const double ph = shape.distance(p);
              sub_f[s] = fraction(ph, extent);
              sub_wt[s] = axi ? std::fabs(p[1]) : 1.0;
              sub_wf[s] = sub_wt[s] * sub_f[s];
              sub_p[s] = p;
              w += sub_wt[s];
              signs[s] = ph > 0.0;
            }
        // a split cell (interior, with fluid): cover its minor parts if they are small enough
        mask.assign(nsub, 0);
        const bool interior = i >= 0 && i < e.ni && j >= 0 && j < e.nj && k >= 0 && k < e.nk;
        const int parts = interior ? components(signs, ns, label) : 1;
        if (parts > 1) {
          thin_.push_back(c);
          const double fraction_covered = cover_minor_parts(label, parts, sub_wf, ns, mask) / w;
          if (fraction_covered <= kMaxCoveredFraction) {
            covered_index[c] = std::int32_t(covered_.size());
            covered_.push_back(c);
            covered_fraction_.push_back(fraction_covered);
            covered_subcells.insert(covered_subcells.end(), mask.begin(), mask.end());
            covered_volume_ += fraction_covered * volume_[c];
            max_covered_fraction_ = std::max(max_covered_fraction_, fraction_covered);
          } else {
            refused_.push_back(c);
            mask.assign(nsub, 0);  // left as sampled: the solver refuses the body
          }
        }
        double wf = 0.0, f_sum = 0.0;
        Vec3 fc{0, 0, 0};
        for (std::size_t q = 0; q < nsub; ++q) {
          if (mask[q]) continue;
          wf += sub_wf[q], f_sum += sub_f[q];
          fc = fc + sub_wf[q] * sub_p[q];
        }
        kappa_[c] = wf / w;
        meridional[c] = f_sum / double(nsub);
        fcentroid[c] = wf > 0.0 ? (1.0 / wf) * fc : xc;
        // a sliver of nothing: covered (never a split cell: a fluid-centred sub-cell is half fluid)
        if (kappa_[c] < 1e-10) kappa_[c] = meridional[c] = 0.0;
      }
  inv_kappa_.assign(ncell, 0.0);
  for (std::size_t c = 0; c < ncell; ++c)
    if (kappa_[c] > 0.0) inv_kappa_[c] = 1.0 / kappa_[c];

  std::vector<std::uint8_t> beside_covered(ncell, 0);  // a face with sub-faces closed by covering
  // Apertures of the faces the sweep computes (the interior cells' faces and the block's boundary
  // faces), indexed by the upper cell: closed beside a covered cell, sampled beside a cut one.
  for (int d = 0; d < 3; ++d) {
    alpha_[d].assign(ncell, 1.0);
    if (!act[d]) continue;
    const std::ptrdiff_t st = e.stride(d);
    const int t1 = (d + 1) % 3, t2 = (d + 2) % 3;
    for (int k = 0; k < e.nk + (d == 2); ++k)
      for (int j = 0; j < e.nj + (d == 1); ++j)
        for (int i = 0; i < e.ni + (d == 0); ++i) {
          const std::size_t c = e.index(i, j, k), lo = c - st;
          // closed beside a covered interior cell (conservation); a block ghost's fraction does not
          // matter (the boundary condition fills it), so a boundary face keeps the geometry's aperture
          const bool lo_inside = (d == 0   ? i
                                  : d == 1 ? j
                                           : k) > 0,
                     hi_inside = (d == 0   ? i
                                  : d == 1 ? j
                                           : k) < e.n(d);
          if ((hi_inside && kappa_[c] == 0.0) || (lo_inside && kappa_[lo] == 0.0) ||
              (kappa_[c] == 0.0 && kappa_[lo] == 0.0)) {
            alpha_[d][c] = 0.0;
            continue;
          }
          if (!near[c] && !near[lo]) continue;
          Vec3 xf = grid.center(i, j, k);
          xf[d] -= 0.5 * grid.spacing(d);
          const Vec3 n = shape.normal_at(xf, hmax);
          double extent = 0.0;
          for (int t : {t1, t2})
            if (act[t]) extent += std::fabs(n[t]) * sub[t];
          extent = std::max(extent, 1e-12 * hmax);
          // the sub-face (a, b) lies between sub-cell q[d] = 0, q[t1] = a, q[t2] = b of the upper cell
          // and sub-cell q[d] = m - 1 of the lower one (the same sub-lattice): closed if either is
          // covered, so that both cells see the same wall there
          const std::uint8_t* cov_hi =
              covered_index[c] >= 0 ? &covered_subcells[std::size_t(covered_index[c]) * nsub] : nullptr;
          const std::uint8_t* cov_lo =
              covered_index[lo] >= 0 ? &covered_subcells[std::size_t(covered_index[lo]) * nsub] : nullptr;
          double wf = 0.0, w = 0.0;
          bool closed_some = false;
          for (int b = 0; b < ns[t2]; ++b)
            for (int a = 0; a < ns[t1]; ++a) {
              Vec3 p = xf;
              if (act[t1]) p[t1] += ((a + 0.5) / ns[t1] - 0.5) * grid.spacing(t1);
              if (act[t2]) p[t2] += ((b + 0.5) / ns[t2] - 0.5) * grid.spacing(t2);
              const double wt = axi && d == 0 ? std::fabs(p[1]) : 1.0;
              w += wt;
              if (cov_hi || cov_lo) {
                int q[3];
                q[t1] = a, q[t2] = b, q[d] = 0;
                const std::size_t s_hi = std::size_t((q[2] * ns[1] + q[1]) * ns[0] + q[0]);
                q[d] = ns[d] - 1;
                const std::size_t s_lo = std::size_t((q[2] * ns[1] + q[1]) * ns[0] + q[0]);
                if ((cov_hi && cov_hi[s_hi]) || (cov_lo && cov_lo[s_lo])) {
                  closed_some = true;
                  continue;
                }
              }
              wf += wt * fraction(shape.distance(p), extent);
            }
          alpha_[d][c] = wf / w;
          // a neighbour of a covered cell may be all fluid: it gets a wall (a cut cell) here
          if (closed_some) beside_covered[c] = beside_covered[lo] = 1;
        }
  }

  // Rows with fractions or apertures other than 1 (the sweep skips the others' multiplications).
  const std::size_t nrows = std::size_t(e.sj()) * e.sk();
  row_kappa_.assign(nrows, 0);
  for (int d = 0; d < 3; ++d) row_alpha_[d].assign(nrows, 0);
  for (std::size_t c = 0; c < ncell; ++c) {
    const std::size_t r = c / std::size_t(e.si());
    if (kappa_[c] != 1.0) row_kappa_[r] = 1;
    for (int d = 0; d < 3; ++d)
      if (alpha_[d][c] != 1.0) row_alpha_[d][r] = 1;
  }

  // The wall of every cut cell from the closure of its faces.
  row_start_.assign(std::size_t(e.nj) * e.nk + 1, 0);
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j) {
      row_start_[std::size_t(k) * e.nj + j] = std::uint32_t(cut_.size());
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if ((!near[c] && !beside_covered[c]) || kappa_[c] == 0.0) continue;
        min_kappa_ = std::min(min_kappa_, kappa_[c]);
        Vec3 a{0, 0, 0};
        bool open_face_cut = false;
        for (int d = 0; d < 3; ++d) {
          if (!act[d]) continue;
          const double lo = alpha_[d][c], hi = alpha_[d][c + e.stride(d)];
          open_face_cut = open_face_cut || lo != 1.0 || hi != 1.0;
          if (axi && d == 1) {
            const double dr = grid.spacing(1);
            a[1] = (hi * grid.face_radius(j + 1) - lo * grid.face_radius(j) - meridional[c] * dr) /
                   (grid.ring_radius(j) * dr);
          } else {
            a[d] = (hi - lo) / grid.spacing(d);
          }
        }
        if (kappa_[c] == 1.0 && !open_face_cut) continue;
        const Vec3 xc = grid.center(i, j, k);
        const Vec3 n = shape.normal_at(xc, hmax);
        cut_.push_back({c, a, xc - phi_[c] * n, fcentroid[c], axi ? meridional[c] : 1.0});
        // A sharp edge (EdgeWall): the surface elements of the cut sub-cells (normal times area, the
        // linear-phi surface of a sub-cell being its volume over the ramp's extent) in two groups by
        // the sign of their normals' x, split where each group holds at least a quarter of the other's
        // axial area. Only in cells of kappa >= 1/2 that are not covered: a small cell's wall load
        // stays the single vector that its redistribution was built for, and a covered cell's kept
        // part lies on one side of its wall.
        if (!act[0] || kappa_[c] < 0.5 || covered_index[c] >= 0) continue;
        Vec3 g[2] = {{0, 0, 0}, {0, 0, 0}}, gp[2] = {{0, 0, 0}, {0, 0, 0}};
        double gw[2] = {0, 0};
        // a sub-cell's volume in the units of volume_: with the inactive directions' spacings on a
        // planar block (its cells are h_z thick), without them on an axisymmetric one (per radian)
        double subvol = 1.0;
        for (int d = 0; d < 3; ++d)
          if (act[d] || !axi) subvol *= sub[d];
        for (int c2 = 0; c2 < ns[2]; ++c2)
          for (int b = 0; b < ns[1]; ++b)
            for (int ia = 0; ia < ns[0]; ++ia) {
              const int q[3] = {ia, b, c2};
              Vec3 p = xc;
              for (int d = 0; d < 3; ++d)
                if (act[d]) p[d] += ((q[d] + 0.5) / ns[d] - 0.5) * grid.spacing(d);
              const Vec3 nrm = shape.normal_at(p, hmax);
              double ext = 0.0;
              for (int d = 0; d < 3; ++d)
                if (act[d]) ext += std::fabs(nrm[d]) * sub[d];
              ext = std::max(ext, 1e-12 * hmax);
              const double f = fraction(shape.distance(p), ext);
              if (!(f > 0.0 && f < 1.0)) continue;
              const double area = (axi ? std::fabs(p[1]) : 1.0) * subvol / ext / volume_[c];
              const int side = nrm[0] >= 0.0 ? 1 : 0;
              g[side] = g[side] + area * nrm;
              gp[side] = gp[side] + area * p;
              gw[side] += area;
            }
        const double lo = std::fabs(g[0][0]), hi = std::fabs(g[1][0]);
        if (!(gw[0] > 0.0 && gw[1] > 0.0) || std::min(lo, hi) < 0.25 * std::max(lo, hi)) continue;
        EdgeWall ew;
        ew.cut = std::uint32_t(cut_.size() - 1);
        const Vec3 rest = 0.5 * (a - g[0] - g[1]);  // the closure's share: exactly a in sum
        for (int side = 0; side < 2; ++side) {
          ew.wall[side] = g[side] + rest;
          ew.point[side] = (1.0 / gw[side]) * gp[side];
        }
        edge_.push_back(ew);
      }
    }
  edge_index_.assign(cut_.size(), -1);
  for (std::size_t q = 0; q < edge_.size(); ++q) edge_index_[edge_[q].cut] = std::int32_t(q);
  row_start_.back() = std::uint32_t(cut_.size());
  cut_index_.assign(ncell, -1);
  for (std::size_t q = 0; q < cut_.size(); ++q) cut_index_[cut_[q].cell] = std::int32_t(q);
  build_neighbourhoods(grid);
  build_same_side(grid);
}

void CutCellGeometry::build_same_side(const Grid& grid) {
  const Extent& e = grid.extent();
  const bool act[3] = {e.ni > 1, e.nj > 1, e.nk > 1};
  // whether the neighbour at `off` is reached from cell c (at c0) along the axes in `axes`' order
  auto reached = [&](std::size_t c, const std::array<int, 3>& c0, const std::array<int, 3>& off) {
    std::array<int, 3> axes{};
    int n = 0;
    for (int d = 0; d < 3; ++d)
      if (off[std::size_t(d)] != 0) axes[std::size_t(n++)] = d;
    do {
      std::size_t a = c;
      std::array<int, 3> at = c0;
      bool open = true;
      for (int s = 0; s < n && open; ++s) {
        const int d = axes[std::size_t(s)];
        const bool up = off[std::size_t(d)] > 0;
        const std::size_t b = up ? a + e.stride(d) : a - e.stride(d);
        at[std::size_t(d)] += up ? 1 : -1;
        bool inside = true;
        for (int q = 0; q < 3; ++q) inside = inside && at[std::size_t(q)] >= 0 && at[std::size_t(q)] < e.n(q);
        open = alpha_[std::size_t(d)][up ? b : a] > 0.0 && kappa_[b] > 0.0 && (inside || s == n - 1);
        a = b;
      }
      if (open) return true;
    } while (std::next_permutation(axes.begin(), axes.begin() + n));
    return false;
  };
  same_side_.assign(cut_.size(), 0);
  const int si = e.si(), sj = e.sj();
  for (std::size_t q = 0; q < cut_.size(); ++q) {
    const std::size_t c = cut_[q].cell;
    const std::array<int, 3> c0{int(c % std::size_t(si)) - e.ng,
                                int(c / std::size_t(si) % std::size_t(sj)) - e.ng,
                                int(c / (std::size_t(si) * std::size_t(sj))) - e.ng};
    for (int dk = act[2] ? -1 : 0; dk <= (act[2] ? 1 : 0); ++dk)
      for (int dj = act[1] ? -1 : 0; dj <= (act[1] ? 1 : 0); ++dj)
        for (int di = act[0] ? -1 : 0; di <= (act[0] ? 1 : 0); ++di)
          if ((di != 0 || dj != 0 || dk != 0) && reached(c, c0, {di, dj, dk}))
            same_side_[q] |= std::uint32_t(1) << neighbour_bit(di, dj, dk);
  }
}

// Merging neighbourhoods of the small cells (kappa < 1/2), after Berger & Giuliani (2021), Sec. 3:
// the cell, its neighbour along the dominant component of the wall normal (into the fluid), the
// neighbours along the other components of more than sin(22.5 deg) and the diagonals between them;
// then the 3^d and 5^d blocks around the cell until the neighbourhood holds half a cell of fluid.
void CutCellGeometry::build_neighbourhoods(const Grid& grid) {
  const Extent& e = grid.extent();
  const bool act[3] = {e.ni > 1, e.nj > 1, e.nk > 1};
  std::vector<std::int64_t> touched_index(kappa_.size(), -1);
  std::vector<std::vector<std::size_t>> hoods;
  auto ijk = [&](std::size_t c, int q[3]) {
    const int si = e.si(), sj = e.sj();
    q[0] = int(c % si) - e.ng, q[1] = int((c / si) % sj) - e.ng,
    q[2] = int(c / (std::size_t(si) * sj)) - e.ng;
  };
  for (const CutCell& cc : cut_) {
    if (kappa_[cc.cell] >= 0.5) continue;
    std::vector<std::size_t> hood{cc.cell};
    double vol = fluid_volume(cc.cell);
    int q[3];
    ijk(cc.cell, q);
    auto add = [&](int di, int dj, int dk) {
      const int p[3] = {q[0] + di, q[1] + dj, q[2] + dk};
      for (int d = 0; d < 3; ++d)
        if (p[d] < 0 || p[d] >= e.n(d)) return;
      const std::size_t c = e.index(p[0], p[1], p[2]);
      if (kappa_[c] == 0.0 || std::find(hood.begin(), hood.end(), c) != hood.end()) return;
      hood.push_back(c);
      vol += fluid_volume(c);
    };
    const double len = norm(cc.wall);
    if (len > 0.0) {
      const Vec3 n = (1.0 / len) * cc.wall;
      int order[3] = {0, 1, 2};
      std::sort(order, order + 3, [&](int x, int y) {
        const double ax = act[x] ? std::fabs(n[x]) : -1.0, ay = act[y] ? std::fabs(n[y]) : -1.0;
        return ax > ay || (ax == ay && x < y);
      });
      int sgn[3];
      for (int d = 0; d < 3; ++d) sgn[d] = n[d] >= 0.0 ? 1 : -1;
      auto step = [&](std::initializer_list<int> dirs) {
        int o[3] = {0, 0, 0};
        for (int d : dirs) o[d] = sgn[d];
        add(o[0], o[1], o[2]);
      };
      const int d1 = order[0], d2 = order[1], d3 = order[2];
      constexpr double kOblique = 0.38268343236508984;  // sin(22.5 deg)
      step({d1});
      if (act[d2] && std::fabs(n[d2]) >= kOblique) step({d2}), step({d1, d2});
      if (act[d3] && std::fabs(n[d3]) >= kOblique)
        step({d3}), step({d1, d3}), step({d2, d3}), step({d1, d2, d3});
      for (int r = 1; r <= 2 && vol < 0.5 * volume_[cc.cell]; ++r)
        for (int dk = act[2] ? -r : 0; dk <= (act[2] ? r : 0); ++dk)
          for (int dj = act[1] ? -r : 0; dj <= (act[1] ? r : 0); ++dj)
            for (int di = act[0] ? -r : 0; di <= (act[0] ? r : 0); ++di) add(di, dj, dk);
    }
    small_.push_back(cc.cell);
    small_wall_point_.push_back(cc.centroid);
    hoods.push_back(std::move(hood));
  }
  // touched cells, their overlap counts and holders
  touched_mask_.assign(kappa_.size(), 0);
  for (const auto& h : hoods)
    for (std::size_t c : h)
      if (touched_index[c] < 0) {
        touched_index[c] = std::int64_t(touched_.size());
        touched_.push_back(c);
        touched_mask_[c] = 1;
      }
  overlap_.assign(touched_.size(), 0.0);
  for (std::size_t t = 0; t < touched_.size(); ++t)
    if (kappa_[touched_[t]] >= 0.5) overlap_[t] = 1.0;  // its own neighbourhood: itself
  std::vector<std::vector<std::uint32_t>> holders(touched_.size());
  nb_start_.assign(1, 0);
  for (std::size_t n = 0; n < hoods.size(); ++n) {
    for (std::size_t c : hoods[n]) {
      const std::size_t t = std::size_t(touched_index[c]);
      nb_.push_back(t);
      overlap_[t] += 1.0;
      holders[t].push_back(std::uint32_t(n));
    }
    nb_start_.push_back(std::uint32_t(nb_.size()));
  }
  holder_start_.assign(1, 0);
  for (const auto& h : holders) {
    holder_.insert(holder_.end(), h.begin(), h.end());
    holder_start_.push_back(std::uint32_t(holder_.size()));
  }
  // The weights (times N_j) of each cell's share in the neighbourhoods: 1 in the unweighted forms,
  // where cell j gives each of the N_j neighbourhoods holding it (its own included) 1/N_j of itself.
  // Weighted SRD (Giuliani, Almgren, Bell, Berger, Henry de Frahan & Rangarajan, J. Comput. Phys. 464,
  // 111305, 2022): the neighbourhood of small cell n takes of its other cells j the weight
  //   a_n = (V_n / 2 - kappa_n V_n) / sum_{j in N_n, j != n} kappa_j V_j    (clamped to [0, 1])
  // of the shares they give it, so that it would hold half a cell were its cells in no other
  // neighbourhood, V^_n = kappa_n V_n + a_n sum kappa_j V_j = V_n / 2 (with shared neighbours, N_j > 1,
  // less), and a_n falls to 0 as kappa_n rises to 1/2 (the redistribution shuts off continuously); cell
  // j keeps the rest for its own neighbourhood (itself, or its own small cell's), 1 - sum_{n taking of
  // j} a_n / N_j of itself, at least 1 / N_j since every a_n <= 1. A cell's shares still sum to 1
  // (conservation), and with every a_n = 1 (the others holding exactly the half cell's remainder) this
  // is the unweighted form. The clamp at 1 acts only where the 3^d and 5^d blocks did not reach half a
  // cell.
  nb_weight_.assign(nb_.size(), 1.0);
  own_weight_.assign(touched_.size(), 1.0);
  if (redistribution_ == Redistribution::weighted) {
    std::vector<double> lent(touched_.size(), 0.0);
    for (std::size_t n = 0; n < small_.size(); ++n) {
      double others = 0.0;
      for (std::uint32_t s = nb_start_[n] + 1; s < nb_start_[n + 1]; ++s)
        others += fluid_volume(touched_[nb_[s]]);
      const double lack = 0.5 * volume_[small_[n]] - fluid_volume(small_[n]);
      const double a = others > 0.0 ? std::clamp(lack / others, 0.0, 1.0) : 0.0;
      for (std::uint32_t s = nb_start_[n] + 1; s < nb_start_[n + 1]; ++s)
        nb_weight_[s] = a, lent[nb_[s]] += a;
    }
    for (std::size_t t = 0; t < touched_.size(); ++t) own_weight_[t] = overlap_[t] - lent[t];
    // a small cell's own share is the first entry of its neighbourhood
    for (std::size_t n = 0; n < small_.size(); ++n) nb_weight_[nb_start_[n]] = own_weight_[nb_[nb_start_[n]]];
  }
  // the same weights in the holders' order (each cell's holders are in increasing n)
  holder_weight_.assign(holder_.size(), 1.0);
  std::vector<std::uint32_t> next(holder_start_.begin(), holder_start_.end() - 1);
  for (std::size_t n = 0; n < small_.size(); ++n)
    for (std::uint32_t s = nb_start_[n]; s < nb_start_[n + 1]; ++s)
      holder_weight_[next[nb_[s]]++] = nb_weight_[s];
  qhat_.assign(small_.size() * kNumVars, 0.0);
  grad_.assign(small_.size() * kNumVars * 3, 0.0);

  // Linear redistribution (Berger & Giuliani 2021, Sec. 3.2): each neighbourhood's average is the
  // value at its centroid (weighted like the average, so the slopes conserve), with the least-squares
  // slope over the neighbourhoods of the 3^d block around its cell (a cell of kappa >= 1/2 is its own).
  std::vector<std::int32_t> hood_of(kappa_.size(), -1);
  for (std::size_t n = 0; n < small_.size(); ++n) hood_of[small_[n]] = std::int32_t(n);
  auto centre = [&](std::size_t c) {
    int q[3];
    ijk(c, q);
    return fluid_centroid(c, grid.center(q[0], q[1], q[2]));
  };
  touched_centroid_.resize(touched_.size());
  for (std::size_t t = 0; t < touched_.size(); ++t) touched_centroid_[t] = centre(touched_[t]);
  hood_centroid_.assign(small_.size(), Vec3{0, 0, 0});
  for (std::size_t n = 0; n < small_.size(); ++n) {
    double w = 0.0;
    Vec3 x{0, 0, 0};
    for (std::uint32_t s = nb_start_[n]; s < nb_start_[n + 1]; ++s) {
      const std::size_t t = nb_[s];
      const double wt = redistribution_ == Redistribution::weighted
                            ? nb_weight_[s] * fluid_volume(touched_[t]) / overlap_[t]
                            : fluid_volume(touched_[t]) / overlap_[t];
      x = x + wt * touched_centroid_[t];
      w += wt;
    }
    hood_centroid_[n] = (1.0 / w) * x;
  }
  stencil_start_.assign(1, 0);
  for (std::size_t n = 0; n < small_.size(); ++n) {
    int q[3];
    ijk(small_[n], q);
    std::vector<StencilEntry> entries;
    std::vector<Vec3> dxs;
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (int dk = act[2] ? -1 : 0; dk <= (act[2] ? 1 : 0); ++dk)
      for (int dj = act[1] ? -1 : 0; dj <= (act[1] ? 1 : 0); ++dj)
        for (int di = act[0] ? -1 : 0; di <= (act[0] ? 1 : 0); ++di) {
          if (di == 0 && dj == 0 && dk == 0) continue;
          const int p[3] = {q[0] + di, q[1] + dj, q[2] + dk};
          bool inside = true;
          for (int d = 0; d < 3; ++d) inside = inside && p[d] >= 0 && p[d] < e.n(d);
          if (!inside) continue;
          const std::size_t c = e.index(p[0], p[1], p[2]);
          if (kappa_[c] == 0.0) continue;
          const std::int32_t h = hood_of[c];
          const Vec3 dx = (h >= 0 ? hood_centroid_[std::size_t(h)] : centre(c)) - hood_centroid_[n];
          const Eigen::Vector3d d(dx[0], dx[1], dx[2]);
          m += d * d.transpose();
          entries.push_back({h, c, Vec3{0, 0, 0}});
          dxs.push_back(dx);
        }
    for (int d = 0; d < 3; ++d)
      if (!act[d]) m(d, d) = 1.0;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(m);
    if (ldlt.info() == Eigen::Success && ldlt.rcond() > 1e-8)
      for (std::size_t s = 0; s < entries.size(); ++s) {
        Eigen::Vector3d w = ldlt.solve(Eigen::Vector3d(dxs[s][0], dxs[s][1], dxs[s][2]));
        for (int d = 0; d < 3; ++d)
          if (!act[d]) w(d) = 0.0;
        entries[s].weight = Vec3{w(0), w(1), w(2)};
        stencil_.push_back(entries[s]);
      }
    stencil_start_.push_back(std::uint32_t(stencil_.size()));
  }
}

// Q^_n = sum_{j in N_n} (w_nj kappa_j V_j / N_j) U_j / V^_n,  V^_n = sum_{j in N_n} w_nj kappa_j V_j / N_j;
// U_j <- (sum_{n holding j} w_nj Q^_n(x_j) [+ w_jj U_j if kappa_j >= 1/2]) / N_j, the weights w (times
// N_j) of build_neighbourhoods: all 1 unweighted, a_n and the remainder with weighted SRD. Sum kappa V U
// is unchanged, since each cell's weights sum to N_j and x^_n is the centroid with the same weights.
void CutCellGeometry::redistribute(Field& u) const {
  if (redistribution_ == Redistribution::weighted)
    redistribute_with<true>(u, nullptr);
  else
    redistribute_with<false>(u, nullptr);
}

void CutCellGeometry::redistribute(Field& u, const RedistributionPart& part) const {
  if (redistribution_ == Redistribution::weighted)
    redistribute_with<true>(u, &part);
  else
    redistribute_with<false>(u, &part);
}

CutCellGeometry::RedistributionPart CutCellGeometry::redistribution_part(
    const std::vector<std::size_t>& cells) const {
  std::vector<std::int64_t> index(kappa_.size(), -1);
  for (std::size_t t = 0; t < touched_.size(); ++t) index[touched_[t]] = std::int64_t(t);
  RedistributionPart part;
  std::vector<std::uint8_t> slope(small_.size(), 0), mean(small_.size(), 0);
  for (const std::size_t c : cells) {
    if (c >= index.size() || index[c] < 0)
      throw std::invalid_argument(
          "CutCellGeometry::redistribution_part: a cell redistribution does not touch");
    const auto t = std::size_t(index[c]);
    part.cells.push_back(std::uint32_t(t));
    for (std::uint32_t s = holder_start_[t]; s < holder_start_[t + 1]; ++s) slope[holder_[s]] = 1;
  }
  const bool slopes = redistribution_ != Redistribution::piecewise_constant;
  for (std::size_t n = 0; n < small_.size(); ++n) {
    if (!slope[n]) continue;
    mean[n] = 1;
    if (slopes)
      for (std::uint32_t s = stencil_start_[n]; s < stencil_start_[n + 1]; ++s)
        if (stencil_[s].hood >= 0) mean[std::size_t(stencil_[s].hood)] = 1;
  }
  for (std::size_t n = 0; n < small_.size(); ++n) {
    if (mean[n]) part.means.push_back(std::uint32_t(n));
    if (slope[n] && slopes) part.slopes.push_back(std::uint32_t(n));
  }
  std::sort(part.cells.begin(), part.cells.end());
  return part;
}

// (The unweighted forms' instance has no multiplications by their weights of 1, so that its sums are
// formed as they were before the weighted form: with fused multiply-adds, the compiler's choice of
// which products to fuse follows the code around them.)
template <bool weighted>
void CutCellGeometry::redistribute_with(Field& u, const RedistributionPart* part) const {
  // Each neighbourhood's average, each one's slopes and each cell's value are computed alone from
  // what the steps before wrote, so a part (redistribution_part) does the same operations on its own.
  const auto mean = [&](std::size_t n) {
    double q[kNumVars] = {0, 0, 0, 0, 0}, vhat = 0.0;
    for (std::uint32_t s = nb_start_[n]; s < nb_start_[n + 1]; ++s) {
      const std::size_t t = nb_[s], c = touched_[t];
      double w;
      if constexpr (weighted)
        w = nb_weight_[s] * fluid_volume(c) / overlap_[t];
      else
        w = fluid_volume(c) / overlap_[t];
      vhat += w;
      for (int v = 0; v < kNumVars; ++v) q[v] += w * u.var(v)[c];
    }
    for (int v = 0; v < kNumVars; ++v) qhat_[n * kNumVars + v] = q[v] / vhat;
  };
  // limited slopes (Barth & Jespersen: the neighbourhood's values at its cells' centroids stay within
  // the stencil's values, as the weighted form's limited slopes also are; with linear_wall_bounds,
  // within that range widened to the value at the wall point)
  const bool slopes = redistribution_ != Redistribution::piecewise_constant;
  const bool to_wall = redistribution_ == Redistribution::linear_wall_bounds;
  const auto slope = [&](std::size_t n) {
    for (int v = 0; v < kNumVars; ++v) {
      const double q0 = qhat_[n * kNumVars + v];
      Vec3 g{0, 0, 0};
      double lo = q0, hi = q0;
      for (std::uint32_t s = stencil_start_[n]; s < stencil_start_[n + 1]; ++s) {
        const StencilEntry& st = stencil_[s];
        const double val = st.hood >= 0 ? qhat_[std::size_t(st.hood) * kNumVars + v] : u.var(v)[st.cell];
        g = g + (val - q0) * st.weight;
        lo = std::min(lo, val), hi = std::max(hi, val);
      }
      if (to_wall) {
        // The stencil holds no values beyond the wall, so the cell nearest the wall is an extremum of
        // it whenever the state has a wall-normal gradient, and the stencil's range alone clips that
        // gradient (first order at every wall). The range is widened to the linear state at the small
        // cell's wall point, itself kept within one range of the stencil's (a wild slope of an
        // ill-shaped stencil stays bounded).
        const double span = hi - lo;
        const double qw =
            std::clamp(q0 + dot(g, small_wall_point_[n] - hood_centroid_[n]), lo - span, hi + span);
        lo = std::min(lo, qw), hi = std::max(hi, qw);
      }
      double phi = 1.0;
      for (std::uint32_t s = nb_start_[n]; s < nb_start_[n + 1]; ++s) {
        const double dq = dot(g, touched_centroid_[nb_[s]] - hood_centroid_[n]);
        if (dq > 0.0) phi = std::min(phi, (hi - q0) / dq);
        if (dq < 0.0) phi = std::min(phi, (lo - q0) / dq);
      }
      for (int d = 0; d < 3; ++d) grad_[(n * kNumVars + v) * 3 + d] = phi * g[d];
      if (v + 1 < kNumVars) continue;
      // positivity: the neighbourhood's linear state must be physical at each of its cells (the
      // cells then average physical states); else its slopes are dropped (conservative either way)
      bool ok = true;
      for (std::uint32_t s = nb_start_[n]; ok && s < nb_start_[n + 1]; ++s) {
        const Vec3 dx = touched_centroid_[nb_[s]] - hood_centroid_[n];
        double q[kNumVars];
        for (int w = 0; w < kNumVars; ++w) {
          const double* gw = &grad_[(n * kNumVars + w) * 3];
          q[w] = qhat_[n * kNumVars + w] + gw[0] * dx[0] + gw[1] * dx[1] + gw[2] * dx[2];
        }
        const double eint = q[4] - 0.5 * (q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) / q[0];
        ok = q[0] > 0.0 && eint > 0.0 && std::isfinite(eint);
      }
      if (!ok)
        std::fill(grad_.begin() + std::ptrdiff_t(n * kNumVars * 3),
                  grad_.begin() + std::ptrdiff_t((n + 1) * kNumVars * 3), 0.0);
    }
  };
  const auto value = [&](std::size_t t) {
    const std::size_t c = touched_[t];
    double q[kNumVars] = {0, 0, 0, 0, 0};
    if (kappa_[c] >= 0.5)
      for (int v = 0; v < kNumVars; ++v) {
        if constexpr (weighted)
          q[v] = own_weight_[t] * u.var(v)[c];
        else
          q[v] = u.var(v)[c];
      }
    for (std::uint32_t s = holder_start_[t]; s < holder_start_[t + 1]; ++s) {
      const std::size_t n = holder_[s];
      const Vec3 dx = touched_centroid_[t] - hood_centroid_[n];
      for (int v = 0; v < kNumVars; ++v) {
        const double* g = &grad_[(n * kNumVars + v) * 3];
        if constexpr (weighted)
          q[v] +=
              holder_weight_[s] * (qhat_[n * kNumVars + v] + (g[0] * dx[0] + g[1] * dx[1] + g[2] * dx[2]));
        else
          q[v] += qhat_[n * kNumVars + v] + (g[0] * dx[0] + g[1] * dx[1] + g[2] * dx[2]);
      }
    }
    for (int v = 0; v < kNumVars; ++v) u.var(v)[c] = q[v] / overlap_[t];
  };
  if (!part) {
    for (std::size_t n = 0; n < small_.size(); ++n) mean(n);
    for (std::size_t n = 0; slopes && n < small_.size(); ++n) slope(n);
    for (std::size_t t = 0; t < touched_.size(); ++t) value(t);
    return;
  }
  for (const std::uint32_t n : part->means) mean(n);
  for (const std::uint32_t n : part->slopes) slope(n);
  for (const std::uint32_t t : part->cells) value(t);
}

std::size_t CutCellGeometry::memory_bytes() const {
  return (kappa_.size() * 7) * sizeof(double) + row_kappa_.size() * 4 + touched_mask_.size() +
         cut_index_.size() * 4 + cut_.size() * sizeof(CutCell) + edge_.size() * sizeof(EdgeWall) +
         same_side_.size() * 4 + edge_index_.size() * 4 +
         (nb_.size() + touched_.size() + small_.size()) * sizeof(std::size_t) +
         (holder_.size() + holder_start_.size() + nb_start_.size() + row_start_.size()) * 4 +
         (overlap_.size() + qhat_.size() + covered_fraction_.size() + nb_weight_.size() +
          holder_weight_.size() + own_weight_.size()) *
             sizeof(double) +
         (thin_.size() + covered_.size() + refused_.size()) * sizeof(std::size_t);
}

}  // namespace beamride::cfd

// The symmetry plane's pressure on tiles (flow_plane.hpp; docs/coupling.md, "Pictures of the flow").
#include "core/coupling/flow_plane.hpp"

#include <algorithm>
#include <cmath>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::coupling {

namespace {

// Sums of a tile's fluid cells (weights: areas in finest cells).
struct TileSum {
  double w = 0, x = 0, y = 0, p = 0;
  void add(double weight, double xc, double yc, double pc) {
    w += weight, x += weight * xc, y += weight * yc, p += weight * pc;
  }
};

int tile_size(int ni, int nj, int max_tiles) {
  return std::max(1, (std::max(ni, nj) + max_tiles - 1) / max_tiles);
}

std::vector<PlaneTile> nonempty(const std::vector<TileSum>& sums) {
  std::vector<PlaneTile> tiles;
  for (std::size_t t = 0; t < sums.size(); ++t)
    if (const TileSum& s = sums[t]; s.w > 0)
      tiles.push_back({std::int64_t(t), s.x / s.w, s.y / s.w, s.p / s.w});
  return tiles;
}

}  // namespace

std::vector<PlaneTile> plane_tiles(cfd::Solver& solver, int max_tiles) {
  const cfd::Grid& g = solver.grid();
  const cfd::Extent& e = g.extent();
  const cfd::Field& w = solver.primitives();
  int k = 0;
  for (int kk = 1; kk < e.nk; ++kk)
    if (std::abs(g.center(0, 0, kk)[2]) < std::abs(g.center(0, 0, k)[2])) k = kk;
  const int s = tile_size(e.ni, e.nj, max_tiles);
  const int ti = (e.ni + s - 1) / s, tj = (e.nj + s - 1) / s;
  std::vector<TileSum> sums(std::size_t(ti) * tj);
  for (int j = 0; j < e.nj; ++j)
    for (int i = 0; i < e.ni; ++i) {
      const std::size_t c = e.index(i, j, k);
      if (solver.body() && !solver.body()->is_fluid(c)) continue;
      const cfd::Vec3 xc = g.center(i, j, k);
      sums[std::size_t(j / s) * ti + i / s].add(1.0, xc[0], xc[1], w.var(cfd::IPR)[c]);
    }
  return nonempty(sums);
}

std::vector<PlaneTile> plane_tiles(const cfd::AmrSolver& solver, double gamma, int max_tiles) {
  const cfd::AmrOptions& o = solver.amr_options();
  const int fine = o.patch << o.max_level;
  const int ni = o.trees[0] * fine, nj = o.trees[1] * fine;
  const double hx = solver.finest_spacing(0), hy = solver.finest_spacing(1);
  const double x0 = o.box[0][0], y0 = o.box[1][0];
  const double z_plane = std::max(o.box[2][0], 0.0);
  const int s = tile_size(ni, nj, max_tiles);
  const int ti = (ni + s - 1) / s, tj = (nj + s - 1) / s;
  std::vector<TileSum> sums(std::size_t(ti) * tj);
  solver.for_each_cell([&](const cfd::AmrCell& c) {
    if (!(c.kappa > 0.0)) return;
    if (o.dim == 3) {
      const double hz = solver.spacing(2, c.level), z_lo = c.center[2] - 0.5 * hz;
      if (!(z_lo <= z_plane + 1e-9 * hz && z_plane + 1e-9 * hz < z_lo + hz)) return;
    }
    const double rho = c[cfd::IDN];
    double kinetic = 0.0;
    for (int m = 0; m < 3; ++m) kinetic += 0.5 * c[cfd::IM1 + m] * c[cfd::IM1 + m] / rho;
    const double p = (gamma - 1.0) * (c[cfd::IEN] - kinetic);
    // the finest cells it covers, each with its own centre and tile
    const int n = 1 << (o.max_level - c.level);
    const int i0 = int(std::lround((c.center[0] - x0) / hx - 0.5 * n));
    const int j0 = int(std::lround((c.center[1] - y0) / hy - 0.5 * n));
    for (int j = j0; j < j0 + n; ++j)
      for (int i = i0; i < i0 + n; ++i)
        sums[std::size_t(j / s) * ti + i / s].add(1.0, x0 + (i + 0.5) * hx, y0 + (j + 0.5) * hy, p);
  });
  return nonempty(sums);
}

}  // namespace beamride::coupling

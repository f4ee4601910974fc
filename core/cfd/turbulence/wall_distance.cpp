#include "core/cfd/turbulence/wall_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace beamride::cfd {

namespace {
// A wall face: centre, unit normal into the fluid, and its two tangential half-extents (infinite along
// an inactive direction of a 2-D block).
struct WallFace {
  Vec3 x, n, ta, tb;
  double ha, hb;
};
}  // namespace

std::vector<double> wall_distance(const Grid& grid, const Boundaries& b, const SignedDistanceFn& body,
                                  int threads) {
  const Extent& e = grid.extent();
  std::vector<WallFace> faces;
  for (int d = 0; d < 3; ++d) {
    const int d1 = (d + 1) % 3, d2 = (d + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const BoundarySide& bs = b.side[d][side];
      if (!bs.has(BoundaryKind::no_slip_wall)) continue;
      for (int bb = 0; bb < e.n(d2); ++bb)
        for (int a = 0; a < e.n(d1); ++a) {
          if (bs.at(a, bb).kind != BoundaryKind::no_slip_wall) continue;
          int in[3], gh[3], fc[3];
          in[d] = side == 0 ? 0 : e.n(d) - 1, gh[d] = side == 0 ? -1 : e.n(d), fc[d] = side == 0 ? 0 : e.n(d);
          in[d1] = gh[d1] = fc[d1] = a;
          in[d2] = gh[d2] = fc[d2] = bb;
          const Vec3 xi = grid.center(in[0], in[1], in[2]), xg = grid.center(gh[0], gh[1], gh[2]);
          const Vec3 s = grid.face_area(d, fc[0], fc[1], fc[2]);
          Vec3 n = (1.0 / norm(s)) * s;
          if (side == 1) n = -1.0 * n;  // into the fluid
          WallFace f{0.5 * (xi + xg), n, {0, 0, 0}, {0, 0, 0}, 0.0, 0.0};
          // tangential extents from the neighbouring cells' centres along the side
          auto tangent = [&](int dt, Vec3& t, double& h) {
            if (e.n(dt) == 1) {
              h = std::numeric_limits<double>::infinity();
              t = {0, 0, 0};
              t[dt] = 1.0;
              return;
            }
            int lo[3] = {in[0], in[1], in[2]}, hi[3] = {in[0], in[1], in[2]};
            --lo[dt], ++hi[dt];
            Vec3 delta = grid.center(hi[0], hi[1], hi[2]) - grid.center(lo[0], lo[1], lo[2]);
            delta = delta - dot(delta, n) * n;
            h = 0.25 * norm(delta);
            t = (1.0 / norm(delta)) * delta;
          };
          tangent(d1, f.ta, f.ha);
          tangent(d2, f.tb, f.hb);
          faces.push_back(f);
        }
    }
  }
  std::vector<double> dist(e.cells_with_ghosts(), std::numeric_limits<double>::infinity());
  const int nk = e.sk(), nj = e.sj(), ni = e.si();
#pragma omp parallel for collapse(2) schedule(dynamic) num_threads(threads) if (threads > 1)
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const Vec3 x = grid.center(i - e.ng, j - e.ng, k - e.ng);
        double best = std::numeric_limits<double>::infinity();
        for (const WallFace& f : faces) {
          const Vec3 r = x - f.x;
          const double dn = dot(r, f.n);
          const double ea = std::max(0.0, std::fabs(dot(r, f.ta)) - f.ha);
          const double eb = std::max(0.0, std::fabs(dot(r, f.tb)) - f.hb);
          best = std::min(best, std::sqrt(dn * dn + ea * ea + eb * eb));
        }
        if (body) best = std::min(best, std::fabs(body(x)));
        dist[e.index(i - e.ng, j - e.ng, k - e.ng)] = best;
      }
  return dist;
}

}  // namespace beamride::cfd

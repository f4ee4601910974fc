// AUSM-DV's shock fix (docs/models.md#the-flow-solvers-numerics; Wada & Liou, SIAM J. Sci. Comput.
// 18(3), 1997, sec. 4): the row kernels shared by the uniform block's sweep (core/cfd/sweep.cpp,
// Solver::detect_shocks) and the refinement patches' (core/cfd/amr/forest_impl.hpp), so both flag the
// same cells and overwrite the same faces with the same arithmetic.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/cfd/flux/flux.hpp"
#include "core/cfd/row.hpp"

namespace beamride::cfd {

// The shock flags of n cells of a row (unit stride along x): bit d set where one of the cell's two faces
// in direction d carries a compressive sonic point, (u-c)_a > 0 > (u-c)_b or (u+c)_a > 0 > (u+c)_b for
// the pair (a, b) across it (b upper). vx, vy, vz and cs (sound speed) point at the row's first cell;
// sy, sz are the strides of y and z; act the active directions. Reads the cells one away along each
// active direction.
inline void shock_flags_row(const double* vx, const double* vy, const double* vz, const double* cs,
                            std::ptrdiff_t sy, std::ptrdiff_t sz, const bool act[3], int n,
                            std::uint8_t* __restrict fl) {
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    // pair (a, b) in direction with velocity v and stride s
    auto pair = [&](const double* v, std::ptrdiff_t s, int ia) {
      const int ib = ia + int(s);
      return (v[ia] - cs[ia] > 0.0 && v[ib] - cs[ib] < 0.0) || (v[ia] + cs[ia] > 0.0 && v[ib] + cs[ib] < 0.0);
    };
    unsigned f = 0;
    if (act[0]) f |= (pair(vx, 1, i - 1) || pair(vx, 1, i)) ? 1u : 0u;
    if (act[1]) f |= (pair(vy, sy, i - int(sy)) || pair(vy, sy, i)) ? 2u : 0u;
    if (act[2]) f |= (pair(vz, sz, i - int(sz)) || pair(vz, sz, i)) ? 4u : 0u;
    fl[i] = std::uint8_t(f);
  }
}

// Haenel's FVS on the n faces of direction d of a row whose cells on either side carry a shock flag
// transverse to d: the face between the cells of flags fl[i - s] and fl[i] (s the stride of d) takes
// flux_hanel_face of its states wl, wr (face-normal frame) in f.
inline void shock_fix_row(const std::uint8_t* fl, std::ptrdiff_t s, int d, int n, const ConstRow& wl,
                          const ConstRow& wr, double gamma, const Row& f) {
  const std::uint8_t transverse = std::uint8_t(7u & ~(1u << d));
  unsigned flagged = 0;
#pragma omp simd reduction(| : flagged)
  for (int i = 0; i < n; ++i) flagged |= unsigned(fl[i - s] | fl[i]) & transverse;
  for (int i = 0; flagged && i < n; ++i) {
    if (((fl[i - s] | fl[i]) & transverse) == 0) continue;
    double ql[kNumVars], qr[kNumVars], q[kNumVars];
    for (int v = 0; v < kNumVars; ++v) ql[v] = wl.v[v][i], qr[v] = wr.v[v][i];
    flux_hanel_face(ql, qr, gamma, q);
    for (int v = 0; v < kNumVars; ++v) f.v[v][i] = q[v];
  }
}

}  // namespace beamride::cfd

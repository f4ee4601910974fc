// Scratch of one thread's pencil sweeps: rows along i and z-face planes, allocated once per solver.
#pragma once

#include <cstddef>
#include <vector>

#include "core/cfd/row.hpp"
#include "core/cfd/state.hpp"

namespace beamride::cfd {

// kNumVars arrays of n values, contiguous, owned.
struct RowBuffer {
  std::vector<double> data;
  int n = 0;
  void resize(int len) {
    n = len;
    data.assign(std::size_t(len) * kNumVars, 0.0);
  }
  Row row(std::ptrdiff_t offset = 0) {
    double* b = data.data() + offset;
    return {{b, b + n, b + 2 * n, b + 3 * n, b + 4 * n}};
  }
};

// The correction of a wall face's upper cell (flux F+ - F-, conserved order, global frame; Cartesian:
// per unit area, curvilinear: times the area), applied after the sweep.
struct WallCorrection {
  std::size_t cell;
  int dir;
  double flux[kNumVars];
};

// The flux through one boundary face of the block, recorded by Solver::boundary_faces: global frame,
// along +index, integrated over the face (N for momentum, W for energy, kg/s for mass).
struct BoundaryFaceFlux {
  Vec3 center;               // face centre
  Vec3 area;                 // area vector along +index, m^2
  double total[kNumVars];    // inviscid minus viscous: what crosses the face
  double viscous[kNumVars];  // the viscous part F_v (subtracted in total)
};

struct SweepScratch {
  std::vector<WallCorrection> corrections;
  std::vector<BoundaryFaceFlux> record;  // residual mode: one side's boundary-face fluxes
  RowBuffer xlo, xhi, xflux, ylo, yhi, yhi_prev, yflux, yflux_prev, zlo, du;
  RowBuffer zhi_prev, zhi_cur, zflux_prev, zflux_cur;  // planes of nj rows of ni
  // curvilinear: stencil velocities rotated into the cell's basis, and the bases
  RowBuffer rot_m, rot_0, rot_p, basis_n, basis_t1, basis_t2;
  RowBuffer vflux;  // viscous flux row (global frame)
  std::size_t bytes() const {
    std::size_t b = 0;
    for (const RowBuffer* r : {&xlo,        &xhi,   &xflux, &ylo,      &yhi,      &yhi_prev,   &yflux,
                               &yflux_prev, &zlo,   &du,    &zhi_prev, &zhi_cur,  &zflux_prev, &zflux_cur,
                               &rot_m,      &rot_0, &rot_p, &basis_n,  &basis_t1, &basis_t2,   &vflux})
      b += r->data.size() * sizeof(double);
    return b;
  }
};

}  // namespace beamride::cfd

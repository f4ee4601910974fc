// The fixed pencil-level signatures shared by every reconstruction and every flux (STYLE: Athena++'s
// Riemann-solver signature). A row holds kNumVars arrays of n values in the face-normal frame:
// (rho, u_n, u_t1, u_t2, p) for states and (mass, normal momentum, t1 momentum, t2 momentum, energy)
// for fluxes. The scheme is chosen once per row through a function pointer, never per face.
#pragma once

#include <cstdint>

#include "core/cfd/state.hpp"

namespace beamride::cfd {

struct ConstRow {
  const double* v[kNumVars];
  ConstRow shifted(std::ptrdiff_t s) const { return {{v[0] + s, v[1] + s, v[2] + s, v[3] + s, v[4] + s}}; }
};
struct Row {
  double* v[kNumVars];
  operator ConstRow() const { return {{v[0], v[1], v[2], v[3], v[4]}}; }
  Row shifted(std::ptrdiff_t s) const { return {{v[0] + s, v[1] + s, v[2] + s, v[3] + s, v[4] + s}}; }
};

// The five component pointers of a row (Row or ConstRow) as restrict-qualified locals, so that the
// row kernels' `#pragma omp simd` loops vectorise without alias checks: the rows a kernel reads and
// writes never overlap. A macro because the qualifier must sit on the kernel's own locals.
#define BEAMRIDE_RESTRICT_ROW(row, c0, c1, c2, c3, c4) \
  auto* __restrict c0 = (row).v[0];                    \
  auto* __restrict c1 = (row).v[1];                    \
  auto* __restrict c2 = (row).v[2];                    \
  auto* __restrict c3 = (row).v[3];                    \
  auto* __restrict c4 = (row).v[4]

// Reconstruction of n cells from their neighbours along the sweep: wm (cell - 1), w0, wp (cell + 1).
// Writes the cell's face values: lo (towards the lower face) and hi (towards the upper face).
using ReconstructRowFn = void (*)(const ConstRow& wm, const ConstRow& w0, const ConstRow& wp, int n,
                                  double gamma, const Row& lo, const Row& hi);

// Numerical flux of n faces from left and right states (face-normal frame), per unit area.
using FluxRowFn = void (*)(const ConstRow& wl, const ConstRow& wr, int n, double gamma, const Row& flux);

// Single-face flux used to overwrite individual faces (the shock fix).
using FluxFaceFn = void (*)(const double wl[kNumVars], const double wr[kNumVars], double gamma,
                            double flux[kNumVars]);

}  // namespace beamride::cfd

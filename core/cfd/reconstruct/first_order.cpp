// First-order (Godunov) reconstruction: piecewise-constant states.
#include "core/cfd/reconstruct/reconstruct.hpp"

namespace beamride::cfd {

void reconstruct_first_order(const ConstRow&, const ConstRow& w0, const ConstRow&, int n, double,
                             const Row& lo, const Row& hi) {
  for (int v = 0; v < kNumVars; ++v) {
    const double* __restrict c = w0.v[v];
    double* __restrict l = lo.v[v];
    double* __restrict h = hi.v[v];
#pragma omp simd
    for (int i = 0; i < n; ++i) {
      l[i] = c[i];
      h[i] = c[i];
    }
  }
}

}  // namespace beamride::cfd

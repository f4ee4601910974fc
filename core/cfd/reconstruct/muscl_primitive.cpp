// MUSCL on primitive variables (van Leer, J. Comput. Phys. 32:101-136, 1979) with the minmod limiter:
// W_{lo,hi} = W_i -/+ 0.5 minmod(W_i - W_{i-1}, W_{i+1} - W_i), componentwise.
#include "core/cfd/reconstruct/limiters.hpp"
#include "core/cfd/reconstruct/reconstruct.hpp"

namespace beamride::cfd {

void reconstruct_muscl_primitive(const ConstRow& wm, const ConstRow& w0, const ConstRow& wp, int n, double,
                                 const Row& lo, const Row& hi) {
  for (int v = 0; v < kNumVars; ++v) {
    const double* __restrict a = wm.v[v];
    const double* __restrict c = w0.v[v];
    const double* __restrict b = wp.v[v];
    double* __restrict l = lo.v[v];
    double* __restrict h = hi.v[v];
#pragma omp simd
    for (int i = 0; i < n; ++i) {
      const double s = 0.5 * minmod(c[i] - a[i], b[i] - c[i]);
      l[i] = c[i] - s;
      h[i] = c[i] + s;
    }
  }
}

}  // namespace beamride::cfd

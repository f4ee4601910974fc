// Slope limiters.
#pragma once

#include <cmath>

namespace beamride::cfd {

// min and max that compile to single vector instructions (std::fmin/fmax are library calls because of
// their NaN rules; NaN states are caught by the solver's checks instead).
inline double min2(double a, double b) {
  return a < b ? a : b;
}
inline double max2(double a, double b) {
  return a > b ? a : b;
}

// minmod(a, b) = sign(a) max(0, min(|a|, sign(a) b)) (Roe 1986), written branch-free so that the
// row loops vectorize.
inline double minmod(double a, double b) {
  return 0.5 * (std::copysign(1.0, a) + std::copysign(1.0, b)) * min2(std::fabs(a), std::fabs(b));
}

}  // namespace beamride::cfd

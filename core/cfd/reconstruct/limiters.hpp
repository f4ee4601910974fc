// Slope limiters.
#pragma once

#include <cmath>

namespace beamride::cfd {

// minmod(a, b) = sign(a) max(0, min(|a|, sign(a) b)) (Roe 1986), written branch-free so that the
// row loops vectorize.
inline double minmod(double a, double b) {
  return 0.5 * (std::copysign(1.0, a) + std::copysign(1.0, b)) * std::fmin(std::fabs(a), std::fabs(b));
}

}  // namespace beamride::cfd

#include "core/dynamics/gravity.hpp"

#include <cmath>

namespace beamride::dynamics {

double gravity_mps2(const Earth& e, double h) {
  const double ratio = e.radius_m / (e.radius_m + h);
  return e.g0_mps2 * ratio * ratio;
}

Eigen::Vector3d gravity_gradient_torque(const Earth& e, const Eigen::Vector3d& r_b,
                                        const Eigen::Vector3d& inertia) {
  const double r2 = r_b.squaredNorm();
  const double r5 = r2 * r2 * std::sqrt(r2);
  return (3.0 * e.mu_m3ps2 / r5) * r_b.cross(inertia.cwiseProduct(r_b));
}

}  // namespace beamride::dynamics

#include "core/dynamics/aerodynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace beamride::dynamics {

double CoefficientTable::operator()(double a) const {
  if (alpha_rad.empty()) return 0.0;
  if (alpha_rad.size() == 1 || a <= alpha_rad.front()) return value.front();
  if (a >= alpha_rad.back()) return value.back();
  const auto it = std::upper_bound(alpha_rad.begin(), alpha_rad.end(), a);
  const std::size_t i1 = static_cast<std::size_t>(it - alpha_rad.begin()), i0 = i1 - 1;
  const double w = (a - alpha_rad[i0]) / (alpha_rad[i1] - alpha_rad[i0]);
  return (1.0 - w) * value[i0] + w * value[i1];
}

namespace {
void check_table(const CoefficientTable& t, const char* name) {
  if (t.alpha_rad.size() != t.value.size())
    throw std::invalid_argument(std::string("aerodynamics: table ") + name + " has " +
                                std::to_string(t.alpha_rad.size()) + " angles but " +
                                std::to_string(t.value.size()) + " values");
  for (std::size_t i = 0; i < t.alpha_rad.size(); ++i) {
    if (!std::isfinite(t.alpha_rad[i]) || !std::isfinite(t.value[i]))
      throw std::invalid_argument(std::string("aerodynamics: table ") + name + " has a non-finite entry");
    if (i > 0 && !(t.alpha_rad[i] > t.alpha_rad[i - 1]))
      throw std::invalid_argument(std::string("aerodynamics: table ") + name + " angles must be increasing");
  }
}
}  // namespace

void Aerodynamics::validate() const {
  if (!(reference_area_m2 >= 0) || !(reference_length_m >= 0) || !(drag_coefficient >= 0))
    throw std::invalid_argument("aerodynamics: area, length and C_D must be >= 0");
  check_table(normal_force, "C_N");
  check_table(pitching_moment, "C_m");
  check_table(pitch_damping, "C_mq");
}

AeroLoads aero_loads(const Aerodynamics& aero, double rho, const Eigen::Vector3d& v,
                     const Eigen::Vector3d& omega) {
  AeroLoads loads;
  const double speed = v.norm();
  if (!(speed > 0.0) || !(rho > 0.0)) return loads;
  const double qs = 0.5 * rho * speed * speed * aero.reference_area_m2;
  loads.force_N = (-qs * aero.drag_coefficient / speed) * v;
  const double lateral = std::hypot(v.y(), v.z());
  if (lateral > 0.0 && (!aero.normal_force.empty() || !aero.pitching_moment.empty())) {
    const double alpha = std::atan2(lateral, v.x());
    const Eigen::Vector3d n(0.0, v.y() / lateral, v.z() / lateral);  // lateral direction of the velocity
    loads.force_N -= qs * aero.normal_force(alpha) * n;
    const Eigen::Vector3d axis = Eigen::Vector3d::UnitX().cross(n);  // turns the nose towards n
    loads.moment_Nm -= qs * aero.reference_length_m * aero.pitching_moment(alpha) * axis;
  }
  if (!aero.pitch_damping.empty()) {
    const double alpha = std::atan2(lateral, v.x());
    const double l = aero.reference_length_m;
    const Eigen::Vector3d transverse(0.0, omega.y(), omega.z());
    loads.moment_Nm += qs * l * aero.pitch_damping(alpha) * (l / (2.0 * speed)) * transverse;
  }
  return loads;
}

}  // namespace beamride::dynamics

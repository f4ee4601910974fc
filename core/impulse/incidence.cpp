#include "core/impulse/incidence.hpp"

#include <cmath>

namespace beamride::impulse {

namespace {
// Rotates the y–z components of v by angle a about x.
Vec3 rotate_x(const Vec3& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]};
}
}  // namespace

Incidence incidence_from_body(const Vec3& d, double offset_y_m, double offset_z_m) {
  Incidence inc;
  const double lateral = std::hypot(d[1], d[2]);
  inc.tilt_rad = std::atan2(lateral, d[0]);
  inc.roll_rad = lateral > 0 ? std::atan2(d[2], d[1]) : 0.0;
  const double c = std::cos(inc.roll_rad), s = std::sin(inc.roll_rad);
  inc.y_m = c * offset_y_m + s * offset_z_m;
  inc.z_m = -s * offset_y_m + c * offset_z_m;
  return inc;
}

Increment to_body(const Increment& t, double roll_rad) {
  return {rotate_x(t.dU_mps, roll_rad), rotate_x(t.dOmega_radps, roll_rad)};
}

Increment to_tilt_aligned(const Increment& b, double roll_rad) {
  return {rotate_x(b.dU_mps, -roll_rad), rotate_x(b.dOmega_radps, -roll_rad)};
}

}  // namespace beamride::impulse

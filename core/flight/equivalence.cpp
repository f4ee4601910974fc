#include "core/flight/equivalence.hpp"

#include <algorithm>
#include <stdexcept>

namespace beamride::flight {

void EquivalentHistory::add(const PulseRecord& r, double radius_m) {
  t_s.push_back(r.t_s);
  altitude_m.push_back(r.state.position_m.x());
  vertical_velocity_mps.push_back(r.state.velocity_E_mps().x());
  lateral_per_radius.push_back(r.lateral_offset_m / radius_m);
  angular_offset_rad.push_back(r.angular_offset_rad);
}

Mismatch mismatch(const EquivalentHistory& a, const EquivalentHistory& ref, const EquivalenceScales& s) {
  if (ref.size() == 0) throw std::invalid_argument("equivalence: the reference history is empty");
  Mismatch m;
  const std::size_t n = std::min(a.size(), ref.size());
  auto sq = [](double d, double scale) { return (d / scale) * (d / scale); };
  for (std::size_t k = 0; k < n; ++k) {
    m.altitude += sq(a.altitude_m[k] - ref.altitude_m[k], s.altitude_m);
    m.velocity += sq(a.vertical_velocity_mps[k] - ref.vertical_velocity_mps[k], s.velocity_mps);
    m.lateral += sq(a.lateral_per_radius[k] - ref.lateral_per_radius[k], s.lateral_per_radius);
    m.angle += sq(a.angular_offset_rad[k] - ref.angular_offset_rad[k], s.angle_rad);
  }
  m.missing = s.missing_pulse * static_cast<double>(std::max(a.size(), ref.size()) - n);
  const double norm = 1.0 / static_cast<double>(ref.size());
  m.altitude *= norm;
  m.velocity *= norm;
  m.lateral *= norm;
  m.angle *= norm;
  m.missing *= norm;
  m.total = m.altitude + m.velocity + m.lateral + m.angle + m.missing;
  return m;
}

}  // namespace beamride::flight

#include "core/optics/beam.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace beamride::optics {

namespace {
constexpr double kMaxTiltRad = 80.0 * std::numbers::pi / 180.0;
}

BeamSpec BeamSpec::from_vehicle(const vehicle::Vehicle& v) {
  return BeamSpec{v.beam.profile, v.beam.radius_m, v.beam.wavelength_m, v.pulse.energy_J};
}

BeamSpec BeamSpec::propagated(double distance_m) const {
  BeamSpec b = *this;
  if (profile == vehicle::BeamProfile::gaussian) {
    const double zr = std::numbers::pi * radius_m * radius_m / wavelength_m;
    b.radius_m = radius_m * std::sqrt(1.0 + (distance_m / zr) * (distance_m / zr));
  }
  return b;
}

double BeamSpec::power_fraction_within(double a_m) const {
  if (a_m <= 0) return 0.0;
  if (profile == vehicle::BeamProfile::uniform)
    return a_m >= radius_m ? 1.0 : (a_m / radius_m) * (a_m / radius_m);
  return 1.0 - std::exp(-2.0 * a_m * a_m / (radius_m * radius_m));
}

Eigen::Vector3d BeamPlacement::direction() const {
  return {std::cos(tilt_rad), std::sin(tilt_rad), 0.0};
}

double fluence_Jm2(const BeamSpec& beam, double distance_m, double edge_m) {
  const double R = beam.radius_m;
  if (beam.profile == vehicle::BeamProfile::gaussian)
    return beam.energy_J * 2.0 / (std::numbers::pi * R * R) *
           std::exp(-2.0 * distance_m * distance_m / (R * R));
  const double peak = beam.energy_J / (std::numbers::pi * R * R);
  if (edge_m <= 0) return distance_m <= R ? peak : 0.0;
  return peak * std::clamp(0.5 + (R - distance_m) / edge_m, 0.0, 1.0);
}

std::vector<Ray> make_rays(const BeamSpec& beam, const BeamPlacement& placement, const RayPattern& pattern,
                           double aperture_radius_m, double start_x_m) {
  if (!(beam.radius_m > 0) || !std::isfinite(beam.radius_m))
    throw std::invalid_argument("beam radius must be > 0, got " + std::to_string(beam.radius_m));
  if (!(beam.energy_J > 0) || !std::isfinite(beam.energy_J))
    throw std::invalid_argument("beam energy must be > 0, got " + std::to_string(beam.energy_J));
  if (pattern.rings < 1 || pattern.azimuths < 2 || pattern.azimuths % 2 != 0)
    throw std::invalid_argument("ray pattern needs >= 1 ring and an even number (>= 2) of azimuths");
  if (!(aperture_radius_m > 0)) throw std::invalid_argument("aperture radius must be > 0");
  if (!(placement.tilt_rad >= 0 && placement.tilt_rad <= kMaxTiltRad))
    throw std::invalid_argument("beam tilt must lie in [0, 80 deg], got " +
                                std::to_string(placement.tilt_rad) + " rad");
  if (!std::isfinite(placement.offset_y_m) || !std::isfinite(placement.offset_z_m))
    throw std::invalid_argument("beam offsets must be finite");

  const Eigen::Vector3d d = placement.direction();
  // Cross-section axes: body y and z carried by the tilt rotation about z.
  const Eigen::Vector3d e1(-std::sin(placement.tilt_rad), std::cos(placement.tilt_rad), 0.0), e2(0, 0, 1);
  const Eigen::Vector3d beam_point(0.0, placement.offset_y_m, placement.offset_z_m);
  const double area = std::numbers::pi * aperture_radius_m * aperture_radius_m / pattern.ray_count();
  const double edge = std::sqrt(area);  // one pattern cell
  std::vector<Ray> rays;
  rays.reserve(static_cast<std::size_t>(pattern.ray_count()));
  double total = 0;
  for (int i = 0; i < pattern.rings; ++i) {
    const double rho = aperture_radius_m * std::sqrt((i + 0.5) / pattern.rings);  // mid-area radius
    for (int j = 0; j < pattern.azimuths; ++j) {
      const double phi = 2.0 * std::numbers::pi * (j + 0.5) / pattern.azimuths;
      const Eigen::Vector3d q = rho * (std::cos(phi) * e1 + std::sin(phi) * e2);
      const double distance = (q - beam_point).cross(d).norm();  // from the beam axis
      const double energy = fluence_Jm2(beam, distance, edge) * area;
      if (energy <= 0) continue;
      total += energy;
      const double back = (q.x() - start_x_m) / d.x();
      rays.push_back({q - back * d, d, energy, i, j});
    }
  }
  if (total > beam.energy_J)
    for (Ray& r : rays) r.energy_J *= beam.energy_J / total;
  return rays;
}

}  // namespace beamride::optics

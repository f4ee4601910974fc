// The laser beam as rays (docs/models.md#beam-optics-and-thrust-decay, paper Section II.D: ~3,000 rays over a
// uniform circular cross-section of 7.2 cm radius). The rays sample the vehicle's aperture, not the beam: a
// disc in the beam's cross-section plane, centred on the line through the centre of mass along the beam, just
// wide enough to cover the vehicle's silhouette. The disc carries a deterministic polar pattern of `rings`
// equal-area rings (each ray at its ring's mid-area radius) and `azimuths` rays per ring at φ_j = (j + ½) 2π
// / azimuths (φ from +y towards +z). Each ray's energy is the beam fluence at its position times its area
// element: fixed positions with smoothly varying weights, so the deposition varies smoothly with the offset
// (a pattern that moved with the beam would re-sample the mirror at every offset). The uniform beam's edge is
// anti-aliased over one pattern cell. The beam energy falling outside the aperture disc cannot reach the
// vehicle and is counted as missed. An even azimuth count keeps the pattern symmetric under y → −y and z →
// −z, which makes those symmetries of the traced deposition exact to round-off.
#pragma once

#include <Eigen/Dense>

#include <vector>

#include "core/vehicle/vehicle.hpp"

namespace beamride::optics {

struct BeamSpec {
  vehicle::BeamProfile profile = vehicle::BeamProfile::uniform;
  double radius_m = 0.072;  // uniform: disc radius; gaussian: 1/e² intensity radius w at the vehicle
  double wavelength_m = 1.0e-6;
  double energy_J = 420.0;

  // From a vehicle file's beam and pulse.
  static BeamSpec from_vehicle(const vehicle::Vehicle& v);
  // The same beam after propagating distance_m from its waist: a Gaussian beam's radius grows as
  // w0 sqrt(1 + (z/z_R)²), z_R = π w0²/λ (docs/models.md#beam-optics-and-thrust-decay); a uniform beam is
  // left unchanged.
  BeamSpec propagated(double distance_m) const;
  // Fraction of the beam power inside radius a of the beam axis.
  double power_fraction_within(double a_m) const;
};

// Where the beam meets the vehicle, in the data-map's tilt-aligned body frame (docs/datamap.md):
// the beam travels along d = (cos tilt, sin tilt, 0) and its axis crosses the body y–z plane through
// the centre of mass at (0, offset_y_m, offset_z_m).
struct BeamPlacement {
  double offset_y_m = 0.0;
  double offset_z_m = 0.0;
  double tilt_rad = 0.0;  // in [0, 80°]: beyond that the beam no longer comes from below
  Eigen::Vector3d direction() const;
};

struct RayPattern {
  int rings = 48;
  int azimuths = 64;  // even
  int ray_count() const { return rings * azimuths; }
};

struct Ray {
  Eigen::Vector3d origin;     // body frame, m
  Eigen::Vector3d direction;  // unit
  double energy_J = 0;
  int ring = 0, azimuth = 0;  // position in the pattern
};

// Beam fluence (J/m²) at perpendicular distance from the beam axis; `edge_m` anti-aliases the
// uniform beam's rim (fluence ramps linearly over ±edge/2), 0 for a sharp rim.
double fluence_Jm2(const BeamSpec& beam, double distance_m, double edge_m = 0.0);

// Rays over the aperture disc of radius aperture_radius_m; each starts on the plane x = start_x_m
// (below the vehicle). Rays of zero energy are left out. When the weights add up to more than the
// beam energy (anti-aliasing of a beam that lies wholly inside the aperture) they are scaled down
// to it. Throws std::invalid_argument for an invalid beam, pattern or placement.
std::vector<Ray> make_rays(const BeamSpec& beam, const BeamPlacement& placement, const RayPattern& pattern,
                           double aperture_radius_m, double start_x_m);

}  // namespace beamride::optics

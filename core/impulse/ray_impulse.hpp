// The `ray-impulse` data-map builder (docs/datamap.md): a reduced-order impulse model driven by the
// ray-traced deposition (core/optics/ray_tracer.hpp), fast enough to fill a map in seconds.
//
// Model (docs/optics.md, "The ray-impulse model"). The deposition is lumped into one blast source per
// azimuth bin of the focal grid: the bin's densest cell s_j carrying the bin's absorbed energy E_j.
// Each source loads every surface panel k it sees (line of sight not blocked by the vehicle, panel
// facing it) with the specific impulse of a strong spherical blast, whose Sedov scaling at distance R
// is i ∝ (ρ E)^{1/2} R^{-1/2} (docs/models.md#blast-waves), shared among the sources in proportion to E_j and
// projected on the panel by the obliquity cos θ_jk:
//
//   i_jk = K E_j R_jk^{-n} cos θ_jk,    J = -Σ_jk i_jk A_k n_k,    L = Σ_jk p_k × (-i_jk A_k n_k)
//
// (n_k the panel's outward normal, A_k its area, p_k its centroid about the centre of mass, n = 1/2).
// K is the one calibration constant: the on-axis axial impulse equals k_b E (Eq. 30). The increments
// are ΔU = J/m and ΔΩ = (L_y/I_yy, L_z/I_zz) with ΔΩ_x = 0 (pulses never change the axial spin,
// Section II.E). Limits: no gas dynamics (confinement, reflections, venting through the inlet gap),
// the (ρE)^{1/2} factor is frozen at the calibration energy, and the strong-blast regime is assumed
// on all surfaces.
#pragma once

#include <Eigen/Dense>

#include <vector>

#include "core/impulse/datamap.hpp"
#include "core/optics/ray_tracer.hpp"
#include "core/vehicle/geometry.hpp"
#include "core/vehicle/vehicle.hpp"

namespace beamride::impulse {

struct RayImpulseOptions {
  optics::TraceOptions trace;  // rays and focal grid; trace.absorption is set from the vehicle's μ
  // Panels that receive the blast: azimuthal segments, and the longest meridional edge as a fraction
  // of the shroud's outer radius (so that a scaled vehicle gets the same panels, scaled).
  int surface_azimuths = 32;
  double surface_edge_per_radius = 0.065;
  double distance_exponent = 0.5;  // n in i ∝ R^{-n}
};

struct BlastImpulse {
  Eigen::Vector3d impulse_Ns = Eigen::Vector3d::Zero();           // J, body frame
  Eigen::Vector3d angular_impulse_Nms = Eigen::Vector3d::Zero();  // L about the centre of mass
};

class RayImpulseModel {
 public:
  // Traces the on-axis beam once to fix K. Throws std::invalid_argument for an invalid vehicle,
  // geometry or options, or when the on-axis beam produces no axial impulse.
  RayImpulseModel(const vehicle::Vehicle& vehicle, const vehicle::LightcraftGeometry& geometry,
                  RayImpulseOptions options = {});

  // Impulse of a traced deposition with K = 1 (units N·s per J·m^{-n}).
  BlastImpulse uncalibrated(const optics::TraceResult& trace) const;
  BlastImpulse impulse(const optics::TraceResult& trace) const;
  BlastImpulse impulse(const optics::BeamPlacement& placement) const;
  // The data-map value at one node (tilt-aligned frame).
  Increment increment(double y_m, double z_m, double tilt_rad) const;

  double calibration() const { return calibration_; }  // K
  const vehicle::SurfaceMesh& surface() const { return mesh_; }
  const optics::BeamSpec& beam() const { return beam_; }
  const RayImpulseOptions& options() const { return options_; }

 private:
  vehicle::Vehicle vehicle_;
  vehicle::LightcraftGeometry geometry_;
  RayImpulseOptions options_;
  optics::BeamSpec beam_;
  vehicle::SurfaceMesh mesh_;
  std::vector<Eigen::Vector3d> centroid_, area_normal_;
  double visibility_slack_m_ = 0;
  double calibration_ = 0;
};

// Default axes of the shipped map: offsets ±(beam radius + r_f - 0.5 cm) on 25 nodes (1 cm apart
// for the type 200), so that the map reaches where the capture falls off and beyond it the beam
// counts as lost, and tilt 0…10° on 6 nodes.
Axes ray_impulse_axes(const vehicle::Vehicle& vehicle, const vehicle::LightcraftGeometry& geometry);

// The map on the given axes (nodes evaluated in parallel with OpenMP; the result does not depend on
// the thread count). builder = "ray-impulse"; resolution and provenance record the model.
DataMap build_ray_impulse_map(const vehicle::Vehicle& vehicle, const vehicle::LightcraftGeometry& geometry,
                              const Axes& axes, const RayImpulseOptions& options = {});

}  // namespace beamride::impulse

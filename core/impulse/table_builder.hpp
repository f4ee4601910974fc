// The `table` data-map builder: a map filled from a linear-response model of one pulse (docs/datamap.md,
// docs/models.md#the-reference-vehicle: an assumed linear restoring impulse). In the tilt-aligned frame, with
// the beam centre at offset o = (0, y, z) from the vehicle axis and the beam tilted by θ towards +y:
//
//   ΔU = ( k_b E / m,  c_uo y + c_ut θ,  c_uo z )              (axial impulse k_b E, Eq. 30)
//   ΔΩ = c_wo (e_x × o) + c_wt θ e_z = ( 0,  −c_wo z,  c_wo y + c_wt θ )
//
// c_uo > 0 pushes the vehicle towards the beam centre; c_wt > 0 turns the nose towards the beam
// direction; c_wo < 0 tips the nose away from the beam centre (the stronger blast on the beam side).
// Every coefficient is an assumption with no published source; they live in the vehicle file's
// `linear_impulse_model` section with a `basis` entry each. The model is linear in (y, z, θ), so the
// trilinear interpolation of the map reproduces it exactly inside the axes.
#pragma once

#include <cstddef>

#include "core/impulse/datamap.hpp"
#include "core/vehicle/vehicle.hpp"

namespace beamride::impulse {

struct LinearImpulseModel {
  double lateral_per_offset_mps_per_m = 3.0;       // c_uo
  double lateral_per_tilt_mps_per_rad = 0.0;       // c_ut
  double angular_per_offset_radps_per_m = -200.0;  // c_wo
  double angular_per_tilt_radps_per_rad = 20.0;    // c_wt
  // Default axes of the map.
  double offset_max_m = 0.03;
  std::size_t offset_nodes = 13;
  double tilt_max_rad = 0.0872664626;  // 5°
  std::size_t tilt_nodes = 6;
  Outside outside = Outside::beam_lost;
};

// The increment of the model at one incidence (tilt-aligned frame), for the vehicle's mass, energy
// and impulse coupling k_b.
Increment linear_increment(const LinearImpulseModel& model, const vehicle::Vehicle& v, double y_m, double z_m,
                           double tilt_rad);

// Axes from the model's defaults: offsets uniform on [-offset_max, offset_max], tilt on [0, tilt_max].
Axes linear_model_axes(const LinearImpulseModel& model);

// The map on the given axes. builder = "table"; provenance lists the coefficients. Throws
// std::invalid_argument for invalid axes or a vehicle with non-positive mass.
DataMap build_table_map(const LinearImpulseModel& model, const vehicle::Vehicle& v, const Axes& axes);

}  // namespace beamride::impulse

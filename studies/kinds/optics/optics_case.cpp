#include "studies/kinds/optics/optics_case.hpp"

#include <chrono>
#include <numbers>

#include "core/impulse/ray_impulse.hpp"
#include "core/vehicle/scaling.hpp"
#include "studies/contract/kind.hpp"
#include "studies/contract/params.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"
#include "studies/files/vehicle_file.hpp"
#include "studies/files/vehicle_geometry.hpp"

namespace beamride::studies {

OpticsParams OpticsParams::from_json(const nlohmann::json& p) {
  OpticsParams r;
  read(p, "mass_kg", r.mass_kg);
  read(p, "offset_y_m", r.offset_y_m);
  read(p, "offset_z_m", r.offset_z_m);
  read(p, "tilt_deg", r.tilt_deg);
  read(p, "beam_profile", r.beam_profile);
  read(p, "beam_radius_m", r.beam_radius_m);
  read(p, "rings", r.rings);
  read(p, "azimuths", r.azimuths);
  read(p, "impulse", r.impulse);
  read(p, "distance_exponent", r.distance_exponent);
  return r;
}

OpticsCase optics_case_from_params(const nlohmann::json& params, const std::string& source) {
  const OpticsParams p = OpticsParams::from_json(params);
  const auto shared = shared_vehicle_parameter(params);
  const VehicleFile& file = *shared;
  OpticsCase c;
  c.vehicle = file.vehicle;
  c.geometry = load_geometry(file);
  if (p.mass_kg) {
    c.vehicle = vehicle::scaled_vehicle(file.vehicle, *p.mass_kg, file.vehicle.scaling);
    c.geometry = load_geometry(file, c.vehicle.reference_radius_m);
  }
  if (p.beam_profile)
    c.vehicle.beam.profile =
        *p.beam_profile == "gaussian" ? vehicle::BeamProfile::gaussian : vehicle::BeamProfile::uniform;
  if (p.beam_radius_m) c.vehicle.beam.radius_m = *p.beam_radius_m;
  c.placement = {p.offset_y_m, p.offset_z_m, p.tilt_deg * std::numbers::pi / 180.0};
  c.trace.pattern = {p.rings, p.azimuths};
  if (c.trace.pattern.azimuths % 2 != 0)
    throw InputError(source, InputIssue{"/azimuths", "an even number of rays per ring",
                                        std::to_string(c.trace.pattern.azimuths)});
  c.trace.absorption = c.vehicle.pulse.absorption;
  c.impulse = p.impulse;
  c.distance_exponent = p.distance_exponent;
  return c;
}

OpticsCase parse_optics_case(nlohmann::json doc, const std::string& source) {
  if (doc.is_object()) doc.erase("description");
  validate_or_throw(embedded_schema("optics.schema.json"), doc, source);
  return optics_case_from_params(doc, source);
}

OpticsOutcome run_optics_case(const OpticsCase& c) {
  OpticsOutcome out;
  const auto t0 = std::chrono::steady_clock::now();
  out.trace = optics::trace(c.geometry, optics::BeamSpec::from_vehicle(c.vehicle), c.placement, c.trace);
  out.trace_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (c.impulse) {
    impulse::RayImpulseOptions ro;
    ro.trace = c.trace;
    ro.distance_exponent = c.distance_exponent;
    const impulse::RayImpulseModel model(c.vehicle, c.geometry, ro);
    out.increment = model.increment(c.placement.offset_y_m, c.placement.offset_z_m, c.placement.tilt_rad);
    out.calibration_K = model.calibration();
  }
  return out;
}

}  // namespace beamride::studies

#include "studies/kinds/optics/optics_case.hpp"

#include <chrono>
#include <numbers>

#include "core/impulse/ray_impulse.hpp"
#include "core/vehicle/scaling.hpp"
#include "studies/contract/kind.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"
#include "studies/files/vehicle_file.hpp"
#include "studies/files/vehicle_geometry.hpp"

namespace beamride::studies {

OpticsCase optics_case_from_params(const nlohmann::json& p, const std::string& source) {
  const auto shared = shared_vehicle_parameter(p);
  const VehicleFile& file = *shared;
  OpticsCase c;
  c.vehicle = file.vehicle;
  c.geometry = load_geometry(file);
  if (p.contains("mass_kg")) {
    c.vehicle = vehicle::scaled_vehicle(file.vehicle, p.at("mass_kg").get<double>(), file.vehicle.scaling);
    c.geometry = load_geometry(file, c.vehicle.reference_radius_m);
  }
  if (p.contains("beam_profile"))
    c.vehicle.beam.profile =
        p.at("beam_profile") == "gaussian" ? vehicle::BeamProfile::gaussian : vehicle::BeamProfile::uniform;
  if (p.contains("beam_radius_m")) c.vehicle.beam.radius_m = p.at("beam_radius_m").get<double>();
  c.placement = {p.value("offset_y_m", 0.0), p.value("offset_z_m", 0.0),
                 p.value("tilt_deg", 0.0) * std::numbers::pi / 180.0};
  c.trace.pattern = {p.value("rings", 48), p.value("azimuths", 64)};
  if (c.trace.pattern.azimuths % 2 != 0)
    throw InputError(source, InputIssue{"/azimuths", "an even number of rays per ring",
                                        std::to_string(c.trace.pattern.azimuths)});
  c.trace.absorption = c.vehicle.pulse.absorption;
  c.impulse = p.value("impulse", true);
  c.distance_exponent = p.value("distance_exponent", 0.5);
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

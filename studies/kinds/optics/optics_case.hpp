// One optics case: the parameters of studies/kinds/optics/optics.schema.json (a study kind's params or a
// case file for `beamride optics CASE.json`) resolved into a vehicle, its geometry and a beam
// placement, and the result of tracing it (and of the ray-impulse model there).
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "core/impulse/datamap.hpp"
#include "core/optics/ray_tracer.hpp"
#include "core/vehicle/geometry.hpp"
#include "core/vehicle/vehicle.hpp"

namespace beamride::studies {

// The parameters of optics.schema.json, each default the schema's (the vehicle is read by
// shared_vehicle_parameter).
struct OpticsParams {
  std::optional<double> mass_kg;  // scale the vehicle to this mass
  double offset_y_m = 0, offset_z_m = 0, tilt_deg = 0;
  std::optional<std::string> beam_profile;  // overrides the vehicle file's
  std::optional<double> beam_radius_m;
  int rings = 48, azimuths = 64;
  bool impulse = true;
  double distance_exponent = 0.5;
  static OpticsParams from_json(const nlohmann::json& params);
};

struct OpticsCase {
  vehicle::Vehicle vehicle;
  vehicle::LightcraftGeometry geometry;
  optics::BeamPlacement placement;
  optics::TraceOptions trace;
  bool impulse = true;
  double distance_exponent = 0.5;
};

struct OpticsOutcome {
  optics::TraceResult trace;
  double trace_wall_s = 0;
  std::optional<impulse::Increment> increment;  // when the case asks for the impulse
  double calibration_K = 0;
};

// params must already satisfy optics.schema.json; throws InputError (source) for what the schema
// cannot check (odd azimuth count, a vehicle file that does not load).
OpticsCase optics_case_from_params(const nlohmann::json& params, const std::string& source);
// A case file's document (`beamride optics CASE.json`): its "description" is dropped, the rest
// validated against optics.schema.json and converted. Throws InputError(source).
OpticsCase parse_optics_case(nlohmann::json document, const std::string& source);
OpticsOutcome run_optics_case(const OpticsCase& c);

}  // namespace beamride::studies

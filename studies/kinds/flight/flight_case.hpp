// A flight as the studies see it (studies/kinds/flight/flight.cpp and the reference_area_scaling kind):
// the study parameters of studies/kinds/flight/flight.schema.json turned into the core's FlightSetup,
// initial state and controller. Vehicles of other masses follow the scaling theory
// (vehicle::scaled_vehicle) with the study's exponents.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/flight/flight.hpp"
#include "optimizers/optimizer.hpp"
#include "studies/files/vehicle_file.hpp"

namespace beamride::studies {

// The parameters of flight.schema.json that make the flight, each default the schema's (or, where
// the schema says none, the core struct's: an empty optional). The controller stays its JSON spec
// (make_controller); the objective's settings in it are read here.
struct FlightParams {
  std::optional<std::string> map;
  std::optional<double> length_exponent, area_exponent, inertia_exponent, energy_exponent;  // "scaling"
  std::optional<double> mass_kg, spin_rpm;
  bool aerodynamic_tables = true;
  std::optional<std::string> integrator_method;  // "integrator"
  std::optional<double> integrator_max_step_s;
  std::string decay = "paper";           // "decay" as a name, or its "model"
  std::string decay_altitude = "paper";  // "decay"/"altitude"
  std::optional<std::string> decay_altitude_table;
  std::optional<double> wavelength_m;
  std::string spin_decay = "off";
  std::optional<double> stop_duration_s, stop_altitude_m;  // "stop"
  std::optional<std::int64_t> stop_max_pulses;
  bool scale_thresholds = true, scale_offsets = true;
  std::optional<std::vector<double>> initial_offset_m;
  double initial_tilt_deg = 0;
  nlohmann::json controller;
  // the objective's settings of the controller
  std::string objective = "paper", alpha_unit = "deg";
  std::optional<double> threshold_base_m, threshold_step, lateral_weight, thrust_weight;
  std::optional<int> threshold_count;
  static FlightParams from_json(const nlohmann::json& params);
};

struct FlightCase {
  VehicleFile file;           // the reference vehicle
  vehicle::Vehicle flown;     // scaled to mass_kg
  double length_ratio = 1.0;  // r/r0
  flight::FlightSetup setup;  // map scaled to the flown vehicle
  dynamics::State initial;
  // How the map holds for the flown vehicle (impulse::map_similarity, docs/datamap.md).
  impulse::MapSimilarity map_similarity = impulse::MapSimilarity::same;
};

// Throws InputError with the JSON path for bad parameters (missing map, bad tables, …).
FlightCase make_flight_case(const nlohmann::json& params);
// The same with the vehicle file and the map already loaded (params' "vehicle" and "map" ignored).
FlightCase make_flight_case(const nlohmann::json& params, const VehicleFile& file,
                            const impulse::DataMap& map);

// The vehicle file's `aerodynamics` section (tables against the angle of attack), if any.
void read_aerodynamic_tables(const VehicleFile& file, dynamics::Aerodynamics& aero);

// What the optimised controller's per-pulse searches report, evaluation by evaluation.
using PulseEvaluationSink = std::function<void(std::int64_t pulse, const opt::EvaluationRecord&)>;

// controller: the "controller" object of the schema. rng: one generator for the whole flight.
// Throws InputError for a bad optimizer spec (path /controller/optimizer/...).
std::unique_ptr<flight::Controller> make_controller(const nlohmann::json& controller, const FlightCase& c,
                                                    opt::Rng& rng, PulseEvaluationSink sink = {});

// Checks the controller object (optimizer spec included) without building anything.
void check_controller(const nlohmann::json& controller);

}  // namespace beamride::studies

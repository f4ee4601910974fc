// A flight as the studies see it (studies/kinds/flight/flight.cpp and the reference_area_scaling kind):
// the study parameters of studies/kinds/flight/flight.schema.json turned into the core's FlightSetup,
// initial state and controller. Vehicles of other masses follow the scaling theory
// (vehicle::scaled_vehicle) with the study's exponents.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>

#include "core/flight/flight.hpp"
#include "optimizers/optimizer.hpp"
#include "studies/files/vehicle_file.hpp"

namespace beamride::studies {

struct FlightCase {
  VehicleFile file;           // the reference vehicle
  vehicle::Vehicle flown;     // scaled to mass_kg
  double length_ratio = 1.0;  // r/r0
  flight::FlightSetup setup;  // map scaled to the flown vehicle
  dynamics::State initial;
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

// The aerodynamic coefficients as a case: the parameters of aero.schema.json (a study's run parameters
// or a case file of `beamride aero CASE.json`) resolved into core/coupling AeroSetups, one per
// (mach, alpha_deg) point; a point's results as the summary JSON (the kind's metrics); and the
// flight's tables (the vehicle file's drag_coefficient and aerodynamics section, docs/flight.md)
// assembled from the points' coefficients.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>

#include <string>
#include <vector>

#include "core/coupling/aero.hpp"
#include "studies/files/vehicle_file.hpp"

namespace beamride::studies {

// The parameters of aero.schema.json, each default the schema's (or, where the schema says none,
// the core struct's: an empty optional).
struct AeroParams {
  std::string vehicle;
  std::optional<double> mass_kg, table_mach;  // table_mach: default the smallest Mach number
  nlohmann::json mach, alpha_deg;             // a number or a list
  nlohmann::json resolution = 8;              // a preset's name or the cells per radius
  double altitude_m = 0;
  std::optional<double> domain_lateral, domain_upstream, domain_downstream;  // "domain"
  bool symmetry_plane = true, viscous = false;
  std::string mode = "auto", turbulence = "none", flux = "ausmdv", reconstruction = "muscl-characteristic",
              method = "time-accurate", walls = "staircase";
  int threads = 0;
  std::optional<double> duration_lengths, average_lengths, cfl, steady_tolerance;
  std::optional<long> steady_max_iterations, average_iterations;
  std::optional<double> max_memory_GB;  // default: the smaller of 8 GB and the machine's memory
  std::optional<long> max_steps;
  int history_every = 10;
  static AeroParams from_json(const nlohmann::json& params);
};

struct AeroCase {
  coupling::AeroSetup base;  // every field but mach and alpha_rad
  VehicleFile file;
  std::string vehicle_name;
  std::string resolution;               // the preset's name, or the number of cells per radius
  std::vector<double> mach, alpha_deg;  // the points are their product
  double table_mach = 0;                // the Mach number of the flight's tables
  int history_every = 10;
  coupling::AeroSetup point(double mach, double alpha_deg) const;
};

// params must satisfy aero.schema.json; throws InputError (source) for what the schema cannot check:
// a vehicle file that does not load, turbulence without viscous flow, a table_mach not among mach, a
// flow block over the memory limit.
AeroCase aero_case_from_params(const nlohmann::json& params, const std::string& source);
// The physics of an aero point's case without its grid (docs/convergence.md#grid-uncertainty-in-the-reports):
// every parameter of aero.schema.json with its default filled in (the domain's margins too), a list
// of one Mach number or angle as that number, without the run controls (resolution, threads,
// max_steps, max_memory_GB, history_every) and table_mach (the study's tables, not a point's flow).
nlohmann::json aero_physics_key(const nlohmann::json& params);
AeroCase load_aero_case(const std::string& path);

// One point's summary: its Mach number and angle, the coefficients (mean, band, last iterate), the
// free stream, the march and its cost. Numbers are the kind's metrics; strings its text metrics.
nlohmann::json aero_summary(const AeroCase& c, double mach, double alpha_deg, const coupling::AeroResult& r);

// The coefficients of one point as the tables need them (from a summary or a study's metrics).
struct AeroPoint {
  double mach = 0, alpha_deg = 0;
  double drag = 0, lift = 0, axial = 0, normal = 0, pitching_moment = 0;
  double drag_band = 0, pitching_moment_band = 0;
  bool converged = false;
};
AeroPoint aero_point(const nlohmann::json& summary);

// The flight's tables at table_mach from the points: {"drag_coefficient": C_D at the smallest angle,
// "aerodynamics": {"alpha_deg", "normal_force", "pitching_moment"}}. The flight's force is
// -q S (C_D v̂ + C_N,table n) with a constant C_D, so normal_force = C_N(α) − C_D sin α makes its
// component normal to the axis the computed one (docs/aero.md). Throws InputError when
// table_mach has no points.
nlohmann::json aero_tables(const std::vector<AeroPoint>& points, double table_mach);

// The vehicle file with the tables in it (drag_coefficient and aerodynamics replaced, their basis
// saying where they came from): loadable by the flight kinds as "vehicle": "<path>".
nlohmann::json vehicle_with_tables(const VehicleFile& file, const nlohmann::json& tables,
                                   const std::string& basis);

// coefficients.csv: one row per point.
std::string aero_points_csv(const std::vector<AeroPoint>& points);

}  // namespace beamride::studies

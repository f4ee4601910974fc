// One coupled pulse as a case: the parameters of single_pulse.schema.json (a study's run parameters
// or a case file of `beamride pulse CASE.json`) resolved into a core/coupling PulseSetup, and the
// pulse's results as the summary JSON and the history CSV of docs/coupling.md.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>

#include "core/coupling/pulse.hpp"
#include "core/coupling/pulse_forest.hpp"
#include "core/coupling/wall_profile.hpp"
#include "core/impulse/datamap.hpp"
#include "db/quantities.hpp"

namespace beamride::studies {

// The strongest blast a pulse case may have, absorbed energy over p0 r^3 (README, "Limits"): the
// paper's pulse has 10.9; the first flow step failed (a negative pressure) at about 100 on the
// 8-cell lattice and at 1,000 on the 4-cell one, while 50 ran at 4 to 24 cells per radius.
inline constexpr double kMaxBlastStrength = 50;

// The parameters of single_pulse.schema.json, each default the schema's (or, where the schema says
// none, the core struct's: an empty optional).
struct PulseParams {
  std::string vehicle;
  std::optional<double> mass_kg, energy_J, beam_radius_m;
  std::optional<double> inertia_exponent;  // ξ of I = I0 (m/m0)^ξ; default: the vehicle file's
  std::optional<nlohmann::json> geometry;  // overrides of the vehicle file's geometry
  std::optional<std::string> beam_profile, compare_map;
  double offset_y_m = 0, offset_z_m = 0, tilt_deg = 0;
  nlohmann::json resolution = "coarse";  // a preset's name or the cells per radius
  std::string source = "rays", mode = "auto";
  std::optional<double> source_width_m;  // default: the focal cavity's gap (PulseSetup)
  bool symmetry_plane = true, gravity = true, spin_coupling = false, rotation_feedback = true;
  double altitude_m = 0;
  std::optional<double> domain_lateral, domain_aft, domain_fore;  // "domain"
  std::string flux = "ausmdv", reconstruction = "muscl-characteristic", time = "ssp-rk2";
  std::string walls = "staircase";
  std::string redistribution = "linear";  // cut-cell walls (docs/cfd.md, "Cut-cell walls")
  double cfl = 0.5;
  int threads = 0;
  bool viscous = false, steady_initial = false;
  std::string turbulence = "none";
  std::optional<double> steady_tolerance;
  std::optional<long> steady_max_iterations;
  int rings = 48, azimuths = 64;
  double end_force_fraction = 1e-3, end_quiet_tstar = 2.0, max_tstar = 40.0;
  std::optional<double> max_memory_GB;  // default: the smaller of 8 GB and the machine's memory
  std::optional<long> max_steps;
  int history_every = 1;
  int wall_bins = 0;                         // the impulse along the wall (core/coupling/wall_profile.hpp)
  std::optional<nlohmann::json> refinement;  // the forest (pulse_forest.hpp); absent: the uniform block
  static PulseParams from_json(const nlohmann::json& params);
};

struct PulseCase {
  coupling::PulseSetup setup;
  std::string vehicle_name;
  std::string resolution;  // the preset's name, or the number of cells per radius
  int history_every = 1;
  double reference_energy_J = 0;  // the vehicle file's E0 (the energy of Eqs. 30-32 at the reference mass)
  double radius_ratio = 1;        // r/r0 of this vehicle (Eq. 14)
  // compare_map: the map's increments at this placement (the map scaled to this vehicle), when it
  // covers the placement
  std::string compare_map;
  std::string map_similarity;  // exact | extrapolated (impulse::map_similarity)
  std::optional<impulse::Increment> map_increment;
  std::string source;  // the case's file or study, for the problems found when the pulse starts
  // `refinement`: the pulse on the forest, the resolution its finest level's (docs/coupling.md, "The
  // pulse on the forest")
  std::optional<coupling::PulseRefinement> refinement;
};

// The physics of a case without its grid (docs/convergence.md#grid-uncertainty-in-the-reports): every
// parameter of PulseParams with its default filled in (an optional the vehicle file fills, such as mass_kg,
// is null when absent), less the resolution and the refinement (the grid the convergence study varies: a
// pulse on the forest is the same pulse on another grid) and the parameters that
// change how a pulse is run or recorded but not its answer: threads, history_every, wall_bins, max_memory_GB,
// max_steps and compare_map. Two cases with equal keys are the same pulse on different grids. params must
// satisfy single_pulse.schema.json.
nlohmann::json pulse_physics_key(const nlohmann::json& params);

// params must already satisfy single_pulse.schema.json; throws InputError (source) for what the
// schema cannot check: an odd azimuth count, a vehicle file that does not load, a flow block whose
// memory estimate is over the limit, a placement whose beam misses the mirror.
PulseCase pulse_case_from_params(const nlohmann::json& params, const std::string& source);
// Reads and validates a case file.
PulseCase load_pulse_case(const std::string& path);

// Several ranks (comm world) run a pulse on the forest only: InputError naming /refinement for a case
// without it.
void refuse_uniform_over_ranks(const PulseCase& c, cfd::AmrComm comm);

// The pulse of a case; a pulse stopped by max_steps before it ended is an error (std::runtime_error
// naming max_steps), not a result. comm world: a case with `refinement` runs as one pulse over every
// rank of MPI_COMM_WORLD (run_pulse_forest); a case without it is then refused (InputError naming
// /refinement: the uniform block runs on one process).
coupling::PulseResult run_pulse_case(const PulseCase& c, const std::function<bool()>& should_stop = {},
                                     const coupling::FlowSnapshots& snapshots = {},
                                     cfd::AmrComm comm = cfd::AmrComm::self);

nlohmann::json pulse_summary(const PulseCase& c, const coupling::PulseResult& r);
// The summary's impulse_by_part: per part present on g (vehicle::has_part), by its name, the
// impulse vector (N s, the summary's frame).
nlohmann::json impulse_by_part(const vehicle::LightcraftGeometry& g, const coupling::PulseResult& r);
// The summary's numbers in its order, as metrics name them: scalars by their key, 3-vectors by
// component (dU_mps -> dU_x_mps, dU_y_mps, dU_z_mps), impulse_by_part by axis and part
// (impulse_x_mirror_Ns, ...); strings and other arrays are left out.
void for_each_pulse_number(const nlohmann::json& summary,
                           const std::function<void(const std::string&, double)>& fn);
// What a pulse records, declared once for the kinds that record it (single_pulse, datamap,
// pulse_design): pulse_summary's numbers (as for_each_pulse_number names them) and texts, and the
// histories' series (pulse_series_quantities, t: the flow time).
const std::vector<db::Quantity>& pulse_summary_quantities();
const std::vector<db::Quantity>& pulse_series_quantities();
// history.csv (docs/coupling.md, "Results"): one row per flow step, the loads, the velocity and rate
// changes and the running axial impulse of each part the vehicle has (Jx_<part>_Ns); the same
// columns as pulse_history_columns names, with pulse_history_row's values (Python's PulseResult).
std::vector<std::string> pulse_history_columns(const vehicle::LightcraftGeometry& g);
void pulse_history_row(const vehicle::LightcraftGeometry& g, const coupling::PulseResult& r, std::size_t i,
                       std::vector<double>& values);
void write_pulse_history(std::ostream& out, const vehicle::LightcraftGeometry& g,
                         const coupling::PulseResult& r);
// The impulse along the wall (docs/coupling.md, "The impulse along the wall") of a pulse run with
// wall_bins: one row per bin of each part the vehicle has, the bin, its impulse (N s, the summary's
// frame) and the axial impulse per unit area (N s/m^2: the mean over the bin of the impulse of the
// pressure less the ambient's). Empty without a profile.
struct WallImpulseRow {
  coupling::WallBin bin;
  Eigen::Vector3d impulse_Ns = Eigen::Vector3d::Zero();
  double impulse_x_per_area_Nsm2 = 0;
};
std::vector<WallImpulseRow> wall_impulse_rows(const vehicle::LightcraftGeometry& g,
                                              const coupling::PulseResult& r, int bins);
// wall_impulse.csv: those rows (the header alone without a profile).
void write_wall_impulse(std::ostream& out, const vehicle::LightcraftGeometry& g,
                        const coupling::PulseResult& r, int bins);

}  // namespace beamride::studies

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
#include "core/impulse/datamap.hpp"

namespace beamride::studies {

// The strongest blast a pulse case may have, absorbed energy over p0 r^3 (README, "Limits"): the
// paper's pulse has 10.9; the first flow step failed (a negative pressure) at about 100 on the
// 8-cell lattice and at 1,000 on the 4-cell one, while 50 ran at 4 to 24 cells per radius.
inline constexpr double kMaxBlastStrength = 50;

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
  std::optional<impulse::Increment> map_increment;
};

// params must already satisfy single_pulse.schema.json; throws InputError (source) for what the
// schema cannot check: an odd azimuth count, a vehicle file that does not load, a flow block whose
// memory estimate is over the limit, a placement whose beam misses the mirror.
PulseCase pulse_case_from_params(const nlohmann::json& params, const std::string& source);
// Reads and validates a case file.
PulseCase load_pulse_case(const std::string& path);

// The pulse of a case; a pulse stopped by max_steps before it ended is an error (std::runtime_error
// naming max_steps), not a result.
coupling::PulseResult run_pulse_case(const PulseCase& c, const std::function<bool()>& should_stop = {});

nlohmann::json pulse_summary(const PulseCase& c, const coupling::PulseResult& r);
// The summary's numbers in its order, as metrics name them: scalars by their key, 3-vectors by
// component (dU_mps -> dU_x_mps, dU_y_mps, dU_z_mps); strings and other arrays are left out.
void for_each_pulse_number(const nlohmann::json& summary,
                           const std::function<void(const std::string&, double)>& fn);
void write_pulse_history(std::ostream& out, const coupling::PulseResult& r);

}  // namespace beamride::studies

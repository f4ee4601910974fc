// k_b and Δt_b0 of a single_pulse study in a results database (Eqs. 30-32): what `beamride scaling
// --from-study NAME` uses instead of the vehicle file's typed-in values.
//   k_b:    least squares through the origin of the axial impulse against the beam energy, Σ I E / Σ E²
//           over the study's complete runs (Eq. 30: ∫F_b dt = k_b E);
//   Δt_b0:  least squares of Δt_b = Δt_b0 (r/r0)^(5/2) (E0/E)^(1/2) (Eq. 31; Eq. 32 for vehicles
//           scaled by Eqs. 14 and 22), r/r0 and E0 from each run.
#pragma once

#include <string>
#include <vector>

#include "db/query.hpp"

namespace beamride::studies {

struct PulseConstants {
  double kb_NsJ = 0;
  double kb_min = 0, kb_max = 0;  // the runs' I/E
  double interaction_time_s = 0;  // Δt_b0 at E0
  double reference_energy_J = 0;  // E0
  int runs = 0;
};

// Throws InputError naming --from-study when the study is absent or is not a single_pulse study.
void require_single_pulse_study(const db::ReadOnlyDatabase& db, const std::string& study);
// The columns of the named metrics of a single_pulse study's runs (db::metric_columns), after
// require_single_pulse_study; a name single_pulse does not declare is a program error.
db::QueryResult single_pulse_metric_columns(const db::ReadOnlyDatabase& db, const std::string& study,
                                            const std::vector<std::string>& names);

// Throws InputError (naming --from-study) when the study is absent, is not a single_pulse study, or has
// no complete run.
PulseConstants pulse_constants(const db::ReadOnlyDatabase& db, const std::string& study);

}  // namespace beamride::studies

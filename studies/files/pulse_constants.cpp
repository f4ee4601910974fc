#include "studies/files/pulse_constants.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "studies/contract/kind.hpp"
#include "studies/files/input_error.hpp"

namespace beamride::studies {

void require_single_pulse_study(const db::ReadOnlyDatabase& db, const std::string& study) {
  const auto kind = db.query("SELECT kind FROM studies WHERE name = ?1", {study});
  if (kind.rows.empty())
    throw InputError("command line",
                     InputIssue{"--from-study", "the name of a study in the database", "'" + study + "'"});
  if (db::to_text(kind.rows[0][0]) != "single_pulse")
    throw InputError("command line", InputIssue{"--from-study", "a single_pulse study",
                                                "'" + study + "' of kind " + db::to_text(kind.rows[0][0])});
}

db::QueryResult single_pulse_metric_columns(const db::ReadOnlyDatabase& db, const std::string& study,
                                            const std::vector<std::string>& names) {
  require_single_pulse_study(db, study);
  const db::Quantities& declared = find_kind("single_pulse")->quantities();
  for (const auto& n : names)
    if (!declared.find(db::Quantity::Type::number, n))
      throw std::logic_error("single_pulse declares no metric '" + n + "'");
  return db::metric_columns(db, study, names);
}

PulseConstants pulse_constants(const db::ReadOnlyDatabase& db, const std::string& study) {
  // run_id, variant, seed, then these metrics (as single_pulse declares them)
  const std::vector<std::string> names = {"energy_J", "impulse_x_Ns", "interaction_time_s", "radius_ratio",
                                          "reference_energy_J"};
  const auto rows = single_pulse_metric_columns(db, study, names);
  std::map<std::int64_t, std::map<std::string, double>> runs;
  for (const auto& r : rows.rows)
    for (std::size_t k = 0; k < names.size(); ++k)
      if (!std::holds_alternative<std::nullptr_t>(r[3 + k]))
        runs[std::get<std::int64_t>(r[0])][names[k]] = db::to_double(r[3 + k]);
  PulseConstants c;
  double sie = 0, see = 0, st = 0, ss = 0;
  c.kb_min = INFINITY, c.kb_max = -INFINITY;
  for (const auto& [id, m] : runs) {
    if (m.size() < 5) continue;
    const double e = m.at("energy_J"), i = m.at("impulse_x_Ns"), e0 = m.at("reference_energy_J");
    sie += i * e, see += e * e;
    c.kb_min = std::min(c.kb_min, i / e), c.kb_max = std::max(c.kb_max, i / e);
    const double shape = std::pow(m.at("radius_ratio"), 2.5) * std::sqrt(e0 / e);  // Eq. 31
    st += m.at("interaction_time_s") * shape, ss += shape * shape;
    c.reference_energy_J = e0;
    ++c.runs;
  }
  if (c.runs == 0)
    throw InputError("command line", InputIssue{"--from-study", "a single_pulse study with complete runs",
                                                "'" + study + "' has none"});
  c.kb_NsJ = sie / see;
  c.interaction_time_s = st / ss;
  // The scaling laws take powers and roots of both (Eqs. 30-32): only positive values have them.
  if (!(c.kb_NsJ > 0) || !std::isfinite(c.kb_NsJ))
    throw InputError(
        "command line",
        InputIssue{"--from-study", "a single_pulse study whose fitted k_b is a number > 0",
                   fmt::format("k_b = {} N s/J from the {} complete runs of '{}'", c.kb_NsJ, c.runs, study)});
  if (!(c.interaction_time_s > 0) || !std::isfinite(c.interaction_time_s) || !(c.reference_energy_J > 0))
    throw InputError("command line",
                     InputIssue{"--from-study", "a single_pulse study whose fitted interaction time is > 0",
                                fmt::format("{} s at {} J from the {} complete runs of '{}'",
                                            c.interaction_time_s, c.reference_energy_J, c.runs, study)});
  return c;
}

}  // namespace beamride::studies

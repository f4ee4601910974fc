// beamride convergence --from-study NAME [--db F] [--format table|json|csv]: the grid-convergence
// index (Celik et al., J. Fluids Eng. 130, 078001, 2008) of each quantity of a convergence study,
// from its complete runs: per triplet of consecutive grids (the finest first) the values, h, the
// class, the observed order, the extrapolated value, e_a21, e_ext21, GCI21, GCI32 and the asymptotic
// ratio (docs/convergence.md). Reads the database only; the table is derived from the stored metrics.
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <map>

#include "db/grid_convergence.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/contract/kind.hpp"
#include "studies/files/input_error.hpp"

namespace beamride::cli {

namespace {

using studies::InputError;
using studies::InputIssue;

// The quantities a variant judges: its own list, else the study's.
std::vector<std::string> variant_quantities(const nlohmann::json& definition, const std::string& variant) {
  for (const nlohmann::json& v : definition.value("variants", nlohmann::json::array()))
    if (v.value("name", "") == variant && v.contains("quantities"))
      return v.at("quantities").get<std::vector<std::string>>();
  return definition.value("quantities", std::vector<std::string>{});
}

int convergence_from_study(const std::string& db_path, const std::string& study, Format format) {
  const std::unique_ptr<db::ReadOnlyDatabase> opened = open_results_database(db_path);
  const db::ReadOnlyDatabase& db = *opened;
  const db::QueryResult st = db.query("SELECT kind, definition FROM studies WHERE name = ?1", {study});
  if (st.rows.empty())
    throw InputError("command line", InputIssue{"--from-study", "a study in " + db_path, "'" + study + "'"});
  if (db::to_text(st.rows[0][0]) != "convergence")
    throw InputError("command line", InputIssue{"--from-study", "a study of kind convergence",
                                                "'" + study + "' of kind " + db::to_text(st.rows[0][0])});
  const nlohmann::json definition = nlohmann::json::parse(db::to_text(st.rows[0][1]));
  // every name any variant judges, read once (each declared by the kind: the base kinds' metrics)
  std::vector<std::string> names = {"h_m", "cells_per_radius"};
  std::vector<std::string> variants = {""};
  for (const nlohmann::json& v : definition.value("variants", nlohmann::json::array()))
    variants.push_back(v.value("name", ""));
  for (const std::string& v : variants)
    for (const std::string& q : variant_quantities(definition, v))
      if (std::find(names.begin(), names.end(), q) == names.end()) names.push_back(q);
  const db::Quantities& declared = studies::find_kind("convergence")->quantities();
  for (const std::string& n : names)
    if (!declared.find(db::Quantity::Type::number, n))
      throw InputError(
          "command line",
          InputIssue{"--from-study", "a study whose quantities are numeric metrics of its base kind",
                     "'" + n + "' in study '" + study + "'"});
  const db::QueryResult rows = db::metric_columns(db, study, names);
  // variant -> quantity -> samples
  std::map<std::string, std::map<std::string, std::vector<db::GridSample>>> samples;
  std::size_t complete = 0;
  for (const auto& r : rows.rows) {
    const double h = db::to_double(r[3]), cells = db::to_double(r[4]);
    if (!(h > 0)) continue;
    ++complete;
    const std::string variant = db::to_text(r[1]);
    for (const std::string& q : variant_quantities(definition, variant)) {
      const auto k = std::find(names.begin(), names.end(), q) - names.begin();
      const db::Value& v = r[3 + k];
      if (std::holds_alternative<double>(v) || std::holds_alternative<std::int64_t>(v))
        samples[variant][q].push_back({h, cells, db::to_double(v)});
    }
  }
  std::vector<db::ConvergenceAnalysis> analyses;
  std::size_t grids = SIZE_MAX;
  for (const auto& [variant, by_quantity] : samples)
    for (const std::string& q : variant_quantities(definition, variant)) {
      const auto it = by_quantity.find(q);
      if (it == by_quantity.end()) continue;
      analyses.push_back(db::analyse_convergence(variant, q, it->second));
      grids = std::min(grids, analyses.back().levels.size());
    }
  if (analyses.empty() || grids < 3)
    throw InputError(
        "command line",
        InputIssue{"--from-study", "a convergence study with complete runs on at least three grids",
                   fmt::format("'{}' has {} complete runs on {} grids", study, complete,
                               analyses.empty() ? 0 : grids)});
  const db::Value runs = db.query(
                               "SELECT count(*) FROM runs r JOIN studies s ON s.id = r.study_id WHERE "
                               "s.name = ?1",
                               {study})
                             .rows[0][0];
  fmt::print(stderr, "study {}: {} complete runs of {}\n", study, complete, db::to_text(runs));
  fmt::print("{}", format_result(db::convergence_table(analyses), format));
  return 0;
}

}  // namespace

void add_convergence_command(CLI::App& app, Action& action) {
  struct Options {
    std::string from_study, db = "results.db", format = "table";
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "convergence", "Grid-convergence index (Celik et al. 2008) of the quantities of a convergence study");
  cmd->add_option("--from-study", o->from_study, "the convergence study")->required();
  cmd->add_option("--db", o->db, "results database")->capture_default_str();
  cmd->add_option("--format", o->format, "table, csv or json")->capture_default_str();
  cmd->callback([o, &action] {
    action = [o] { return convergence_from_study(o->db, o->from_study, parse_format(o->format)); };
  });
}

}  // namespace beamride::cli

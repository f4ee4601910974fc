// beamride convergence --from-study NAME [--db F] [--format table|json|csv]: the grid-convergence
// index (Celik et al., J. Fluids Eng. 130, 078001, 2008) of each quantity of a convergence study,
// from its complete runs: per triplet of consecutive grids (the finest first) the values, h, the
// class, the observed order, the extrapolated value, e_a21, e_ext21, GCI21, GCI32 and the asymptotic
// ratio (docs/convergence.md). Reads the database only; the table is derived from the stored metrics.
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "db/grid_convergence.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/contract/kind.hpp"
#include "studies/files/input_error.hpp"

namespace beamride::cli {

namespace {

using studies::InputError;
using studies::InputIssue;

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
  const std::vector<std::string> names = db::convergence_metric_names(definition);
  const db::Quantities& declared = studies::find_kind("convergence")->quantities();
  for (const std::string& n : names)
    if (!declared.find(db::Quantity::Type::number, n))
      throw InputError(
          "command line",
          InputIssue{"--from-study", "a study whose quantities are numeric metrics of its base kind",
                     "'" + n + "' in study '" + study + "'"});
  const db::ConvergenceStudy analysed =
      db::analyse_convergence_study(definition, db::metric_columns(db, study, names));
  const std::size_t complete = analysed.complete_runs, grids = analysed.grids();
  if (grids < 3)
    throw InputError(
        "command line",
        InputIssue{"--from-study", "a convergence study with complete runs on at least three grids",
                   fmt::format("'{}' has {} complete runs on {} grids", study, complete, grids)});
  const db::Value runs = db.query(
                               "SELECT count(*) FROM runs r JOIN studies s ON s.id = r.study_id WHERE "
                               "s.name = ?1",
                               {study})
                             .rows[0][0];
  fmt::print(stderr, "study {}: {} complete runs of {}\n", study, complete, db::to_text(runs));
  fmt::print("{}", format_result(db::convergence_table(analysed.analyses), format));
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

// beamride convergence --from-study NAME [--also-study NAME ...] [--min-cells N] [--db F]
// [--format table|json|csv] [--table celik|least_squares|both]: the grid-convergence index (Celik et al., J.
// Fluids Eng. 130, 078001, 2008) of each quantity of a convergence study, from its complete runs: per triplet
// of consecutive grids (the finest first) the values, h, the class, the observed order, the extrapolated
// value, e_a21, e_ext21, GCI21, GCI32 and the asymptotic ratio; then per variant and quantity the
// least-squares procedure of Eça & Hoekstra (J. Comput. Phys. 262, 104-130, 2014) over all the grids
// (docs/convergence.md). Reads the database only; the tables are derived from the stored metrics.
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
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

// A study's definition, checked to be a convergence study of the database (option: the option that
// named it).
nlohmann::json convergence_definition(const db::ReadOnlyDatabase& db, const std::string& db_path,
                                      const std::string& study, const std::string& option) {
  const db::QueryResult st = db.query("SELECT kind, definition FROM studies WHERE name = ?1", {study});
  if (st.rows.empty())
    throw InputError("command line", InputIssue{option, "a study in " + db_path, "'" + study + "'"});
  if (db::to_text(st.rows[0][0]) != "convergence")
    throw InputError("command line", InputIssue{option, "a study of kind convergence",
                                                "'" + study + "' of kind " + db::to_text(st.rows[0][0])});
  return nlohmann::json::parse(db::to_text(st.rows[0][1]));
}

// The runs' parameters by run id, for the study.
std::map<std::int64_t, nlohmann::json> run_params(const db::ReadOnlyDatabase& db, const std::string& study) {
  std::map<std::int64_t, nlohmann::json> out;
  for (const auto& r :
       db.query("SELECT r.id, r.params FROM runs r JOIN studies s ON s.id = r.study_id WHERE s.name = ?1",
                {study})
           .rows)
    out[std::get<std::int64_t>(r[0])] = nlohmann::json::parse(db::to_text(r[1]), nullptr, false);
  return out;
}

// The study's metric columns with the complete runs of the --also-study studies appended: each must
// be a convergence study of the same base kind, case and variants (the same physics at other grids),
// and a run whose parameters equal those of a run already read (the same pulse: the flow is
// deterministic) is taken once; `added` counts the runs appended.
db::QueryResult combined_columns(const db::ReadOnlyDatabase& db, const std::string& db_path,
                                 const std::string& study, const nlohmann::json& definition,
                                 const std::vector<std::string>& also, const std::vector<std::string>& names,
                                 std::size_t& added) {
  db::QueryResult columns = db::metric_columns(db, study, names);
  added = 0;
  if (also.empty()) return columns;
  std::vector<nlohmann::json> seen;
  const auto params = run_params(db, study);
  for (const auto& r : columns.rows) seen.push_back(params.at(std::get<std::int64_t>(r[0])));
  const auto same_physics = [&](const nlohmann::json& other) {
    for (const char* key : {"base_kind", "case", "variants"})
      if (definition.value(key, nlohmann::json()) != other.value(key, nlohmann::json())) return false;
    return true;
  };
  for (const std::string& other : also) {
    const nlohmann::json d = convergence_definition(db, db_path, other, "--also-study");
    if (other == study || !same_physics(d))
      throw InputError(
          "command line",
          InputIssue{"--also-study",
                     "another convergence study of the same base_kind, case and variants as '" + study + "'",
                     "'" + other + "'"});
    const auto other_params = run_params(db, other);
    for (auto& r : db::metric_columns(db, other, names).rows) {
      const nlohmann::json& p = other_params.at(std::get<std::int64_t>(r[0]));
      if (std::find(seen.begin(), seen.end(), p) != seen.end()) continue;
      seen.push_back(p);
      columns.rows.push_back(std::move(r));
      ++added;
    }
  }
  return columns;
}

int convergence_from_study(const std::string& db_path, const std::string& study,
                           const std::vector<std::string>& also, double min_cells, Format format,
                           const std::string& table) {
  const std::unique_ptr<db::ReadOnlyDatabase> opened = open_results_database(db_path);
  const db::ReadOnlyDatabase& db = *opened;
  const nlohmann::json definition = convergence_definition(db, db_path, study, "--from-study");
  // every name any variant judges, read once (each declared by the kind: the base kinds' metrics)
  const std::vector<std::string> names = db::convergence_metric_names(definition);
  const db::Quantities& declared = studies::find_kind("convergence")->quantities();
  for (const std::string& n : names)
    if (!declared.find(db::Quantity::Type::number, n))
      throw InputError(
          "command line",
          InputIssue{"--from-study", "a study whose quantities are numeric metrics of its base kind",
                     "'" + n + "' in study '" + study + "'"});
  std::size_t added = 0;
  db::QueryResult columns = combined_columns(db, db_path, study, definition, also, names, added);
  const std::size_t read = columns.rows.size();
  if (min_cells > 0) {
    const std::size_t cells = columns.column("cells_per_radius");
    std::erase_if(columns.rows,
                  [&](const std::vector<db::Value>& r) { return !(db::to_double(r[cells]) >= min_cells); });
  }
  const db::ConvergenceStudy analysed = db::analyse_convergence_study(definition, columns);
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
  fmt::print(stderr, "study {}: {} complete runs of {}{}{}\n", study, read - added, db::to_text(runs),
             also.empty() ? "" : fmt::format(", {} more of the --also-study studies", added),
             min_cells > 0 ? fmt::format(", {} on grids of fewer than {} cells per radius left out",
                                         read - columns.rows.size(), min_cells)
                           : "");
  // a quantity no complete run recorded (a horizon after every pulse's end) has no row: say so
  for (std::size_t k = 2; k < names.size(); ++k)
    if (std::none_of(analysed.analyses.begin(), analysed.analyses.end(),
                     [&](const db::ConvergenceAnalysis& a) { return a.quantity == names[k]; }))
      fmt::print(stderr,
                 "quantity {}: no complete run recorded it (a horizon after the pulses' end is not "
                 "recorded; docs/convergence.md, \"Horizons\")\n",
                 names[k]);
  if (table != "least_squares")
    fmt::print("{}", format_result(db::convergence_table(analysed.analyses), format));
  if (table == "both") fmt::print("\nLeast squares (Eca & Hoekstra 2014), every grid:\n");
  if (table != "celik") fmt::print("{}", format_result(db::least_squares_table(analysed.analyses), format));
  return 0;
}

}  // namespace

void add_convergence_command(CLI::App& app, Action& action) {
  struct Options {
    std::string from_study, db = "results.db", format = "table", table;
    std::vector<std::string> also;
    double min_cells = 0;
  };
  auto o = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("convergence",
                         "Grid-convergence index (Celik et al. 2008) and least-squares uncertainty (Eca "
                         "& Hoekstra 2014) of the quantities of a convergence study");
  cmd->add_option("--from-study", o->from_study, "the convergence study")->required();
  cmd->add_option("--also-study", o->also,
                  "another convergence study of the same case whose runs (other grids) join the analysis; "
                  "repeatable");
  cmd->add_option(
      "--min-cells", o->min_cells,
      "leave out the runs on grids of fewer cells per radius (are the coarse grids in the asymptotic "
      "range?)");
  cmd->add_option("--db", o->db, "results database")->capture_default_str();
  cmd->add_option("--format", o->format, "table, csv or json")->capture_default_str();
  cmd->add_option("--table", o->table,
                  "celik, least_squares or both (the default with --format table; celik with csv and json, "
                  "one table a document)");
  cmd->callback([o, &action] {
    action = [o] {
      const Format format = parse_format(o->format);
      const std::string table = o->table.empty() ? (format == Format::table ? "both" : "celik") : o->table;
      if (table != "celik" && table != "least_squares" && (table != "both" || format != Format::table))
        throw InputError("command line", InputIssue{"--table",
                                                    format == Format::table
                                                        ? "celik, least_squares or both"
                                                        : "celik or least_squares (one table with --format " +
                                                              o->format + ")",
                                                    "'" + o->table + "'"});
      return convergence_from_study(o->db, o->from_study, o->also, o->min_cells, format, table);
    };
  });
}

}  // namespace beamride::cli

// beamride studies | runs --study NAME | metrics --study NAME | query "SQL"   [--db F] [--format
// table|csv|json]
#include <fmt/core.h>

#include <filesystem>

#include "db/database.hpp"
#include "db/query.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/contract/kind.hpp"
#include "studies/files/input_error.hpp"

namespace beamride::cli {

namespace {

struct QueryOptions {
  std::string db = "results.db", format = "table", study, sql, describe;
  bool summary = false;
};

void add_common(CLI::App* cmd, QueryOptions& o) {
  cmd->add_option("--db", o.db, "results database")->capture_default_str();
  cmd->add_option("--format", o.format, "table, csv or json")->capture_default_str();
}

// Runs f with the database and a printer on stdout: rows go out as SQLite produces them.
std::function<int()> printing(std::shared_ptr<QueryOptions> o,
                              std::function<void(const db::ReadOnlyDatabase&, RowPrinter&)> f) {
  return [o, f] {
    const Format format = parse_format(o->format);
    const auto database = open_results_database(o->db);
    RowPrinter printer(format, stdout_sink());
    try {
      f(*database, printer);
    } catch (const std::invalid_argument& e) {
      throw studies::InputError(
          o->db, studies::InputIssue{"--study", "the name of a study in the database", e.what()});
    }
    printer.finish();
    return 0;
  };
}

void stream_into(const db::ReadOnlyDatabase& d, RowPrinter& p, const std::string& sql,
                 const std::vector<db::Value>& params = {}) {
  d.stream(
      sql, params, [&](const std::vector<std::string>& columns) { p.columns(columns); },
      [&](std::vector<db::Value>& row) { p.row(row); });
}

// `metrics --describe KIND`: the metrics and series the kind declares, in its order.
int describe_kind(const QueryOptions& o) {
  const Format format = parse_format(o.format);
  const studies::StudyKind* kind = studies::find_kind(o.describe);
  if (!kind) {
    std::string known;
    for (const auto& n : studies::kind_names()) known += (known.empty() ? "" : ", ") + n;
    throw studies::InputError(
        "command line",
        studies::InputIssue{"--describe", "a study kind (" + known + ")", "'" + o.describe + "'"});
  }
  RowPrinter printer(format, stdout_sink());
  printer.columns({"name", "type", "unit", "description"});
  for (const db::Quantity& q : kind->quantities().list())
    printer.row({q.name, db::to_string(q.type), q.unit, q.description});
  printer.finish();
  return 0;
}

// A result already in memory (summaries: one row per variant).
void print_result(RowPrinter& p, const db::QueryResult& r) {
  p.columns(r.columns);
  for (const auto& row : r.rows) p.row(row);
}

}  // namespace

void add_query_commands(CLI::App& app, Action& action) {
  {
    auto o = std::make_shared<QueryOptions>();
    auto* cmd = app.add_subcommand("studies", "List the studies in the results database");
    add_common(cmd, *o);
    cmd->callback([o, &action] {
      action = printing(
          o, [](const db::ReadOnlyDatabase& d, RowPrinter& p) { stream_into(d, p, db::kStudiesSql); });
    });
  }
  {
    auto o = std::make_shared<QueryOptions>();
    auto* cmd = app.add_subcommand("runs", "List the runs of a study");
    add_common(cmd, *o);
    cmd->add_option("--study", o->study, "study name")->required();
    cmd->add_flag("--summary", o->summary, "one row per variant and status instead of one per run");
    cmd->callback([o, &action] {
      action = printing(o, [o](const db::ReadOnlyDatabase& d, RowPrinter& p) {
        if (o->summary) return print_result(p, db::runs_summary(d, o->study));
        const auto id = db::study_id(d, o->study);
        stream_into(d, p, db::kStudyRunsSql, {id});
      });
    });
  }
  {
    auto o = std::make_shared<QueryOptions>();
    auto* cmd =
        app.add_subcommand("metrics", "One row per run of a study: variant, matrix values, seed, metrics");
    add_common(cmd, *o);
    auto* study = cmd->add_option("--study", o->study, "study name");
    auto* summary = cmd->add_flag("--summary", o->summary,
                                  "n, mean, min and max of each metric per variant (complete runs)");
    cmd->add_option(
           "--describe", o->describe,
           "the metrics and series a study kind records: name, type, unit, description (no database)")
        ->excludes(study)
        ->excludes(summary);
    cmd->callback([o, &action] {
      // The summary is one row per variant; the table (one row per run, a column per metric) is built
      // whole by metrics_table, then printed.
      auto table = printing(o, [o](const db::ReadOnlyDatabase& d, RowPrinter& p) {
        print_result(p, o->summary ? db::metrics_summary(d, o->study) : db::metrics_table(d, o->study));
      });
      action = [o, table] {
        if (!o->describe.empty()) return describe_kind(*o);
        if (o->study.empty())
          throw studies::InputError(
              "command line", studies::InputIssue{"--study", "--study NAME or --describe KIND", "neither"});
        return table();
      };
    });
  }
  {
    auto o = std::make_shared<QueryOptions>();
    auto* cmd = app.add_subcommand("query", "Run one read-only SQL statement on the results database");
    add_common(cmd, *o);
    cmd->add_option("sql", o->sql, "SELECT statement")->required();
    cmd->callback([o, &action] {
      action = [o] {
        const Format format = parse_format(o->format);
        const auto database = open_results_database(o->db);
        RowPrinter printer(format, stdout_sink());
        try {
          stream_into(*database, printer, o->sql);
          printer.finish();
        } catch (const db::QueryRefused& e) {
          throw studies::InputError("query", studies::InputIssue{"sql", "a read-only statement", e.what()});
        } catch (const db::DbError& e) {
          throw studies::InputError("query", studies::InputIssue{"sql", "a valid SQL statement", e.what()});
        }
        return 0;
      };
    });
  }
}

}  // namespace beamride::cli

// beamride aero CASE.json [--out DIR]: the aerodynamic coefficients of the non-spinning lightcraft at
// every (mach, alpha_deg) point of the case, one flow in a free stream each (docs/aero.md).
// beamride aero --from-study NAME [--db F] [--variant V] [--table-mach M] [--out DIR]: the same
// outputs from the complete runs of an `aero` study (nothing is computed).
// Writes DIR/coefficients.csv (one row per point), DIR/points.json (the points' summaries),
// DIR/tables.json (the flight's drag_coefficient and aerodynamics section at the table Mach number),
// DIR/vehicle.json (the vehicle file with those tables: "vehicle": "DIR/vehicle.json" flies them) and,
// for a case, DIR/history-<n>.csv (residual and coefficients of point n against the iteration).
#include <fmt/core.h>

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "db/provenance.hpp"
#include "db/query.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/output_file.hpp"
#include "studies/files/study.hpp"
#include "studies/kinds/aero/aero_case.hpp"
#include "studies/kinds/flow_block.hpp"

namespace beamride::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The files DIR receives, none of which may be an input of the command (the case, its vehicle file,
// the database).
void check_aero_out_dir(const std::string& out, const std::vector<studies::NamedPath>& inputs) {
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw studies::InputError("command line",
                              studies::InputIssue{"--out", "a directory", out + " is a file"});
  studies::require_writable_directory(out, "--out");
  for (const char* name : {"coefficients.csv", "points.json", "tables.json", "vehicle.json"})
    studies::refuse_output_over_input({"--out", (fs::path(out) / name).string()}, inputs);
}

void write_aero_text(const fs::path& path, const std::string& text) {
  studies::write_output_file(path, text);
}

void write_aero_outputs(const std::string& out, const studies::VehicleFile& vehicle, const json& summaries,
                        double table_mach, const std::string& basis) {
  std::vector<studies::AeroPoint> points;
  for (const json& s : summaries) points.push_back(studies::aero_point(s));
  const json tables = studies::aero_tables(points, table_mach);
  fs::create_directories(out);
  write_aero_text(fs::path(out) / "coefficients.csv", studies::aero_points_csv(points));
  write_aero_text(fs::path(out) / "points.json", summaries.dump(2) + "\n");
  json t = tables;
  t["mach"] = table_mach;
  t["basis"] = basis;
  write_aero_text(fs::path(out) / "tables.json", t.dump(2) + "\n");
  write_aero_text(fs::path(out) / "vehicle.json",
                  studies::vehicle_with_tables(vehicle, tables, basis).dump(2) + "\n");
  fmt::print("tables at Mach {}: C_D = {:.4f} (the paper's type 200: 0.731); {} angles; written to {}\n",
             table_mach, tables.at("drag_coefficient").get<double>(),
             tables.at("aerodynamics").at("alpha_deg").size(), out);
}

int run_aero_case(const std::string& file, const std::string& out) {
  const studies::AeroCase c = studies::load_aero_case(file);
  check_aero_out_dir(out, {{"CASE", file}, {"vehicle", c.file.path}});
  json summaries = json::array();
  fs::create_directories(out);
  int n = 0;
  for (double m : c.mach)
    for (double a : c.alpha_deg) {
      const coupling::AeroSetup s = c.point(m, a);
      const coupling::PulseEstimate e = coupling::estimate_aero(s);
      fmt::print("aero: Mach {}, alpha {} deg: {} mode, {} x {} x {} cells ({:.3g} mm) ...\n", m, a,
                 coupling::to_string(e.mode), e.cells[0], e.cells[1], e.cells[2], 1e3 * e.spacing_m);
      std::fflush(stdout);
      const coupling::AeroResult r =
          studies::refusing_thin_cut_cells(file, [&] { return coupling::run_aero(s); });
      summaries.push_back(studies::aero_summary(c, m, a, r));
      std::string h = "iteration,t_s,density_residual,CD,CL,CA,CN,Cm\n";
      for (const coupling::AeroSample& x : r.history)
        h += fmt::format("{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", x.iteration, x.t_s,
                         x.density_residual, x.c.drag, x.c.lift, x.c.axial, x.c.normal, x.c.pitching_moment);
      write_aero_text(fs::path(out) / fmt::format("history-{}.csv", n++), h);
      const std::string how = s.method == coupling::AeroMethod::steady
                                  ? fmt::format("{} after {} iterations (drop {:.2g})",
                                                r.march.converged ? "converged" : "not converged",
                                                r.march.iterations, r.march.drop)
                                  : fmt::format("time average over {:.3g} ms of {:.3g} ms ({} steps)",
                                                1e3 * r.averaged_time_s, 1e3 * r.time_s, r.steps);
      fmt::print("  C_D = {:.4f} (band {:.3g}), C_N = {:.4f}, C_m = {:.4f}; {}, {:.3g} s\n", r.mean.drag,
                 r.spread.drag, r.mean.normal, r.mean.pitching_moment, how, r.wall_s);
    }
  const std::string basis = fmt::format(
      "beamride aero {} (git {}; {} cells per radius, {}, {}; flows of the "
      "non-spinning vehicle at Mach {})",
      file, db::git_commit(), c.base.cells_per_radius, c.base.viscous ? "Navier-Stokes" : "Euler",
      coupling::to_string(c.base.method), c.table_mach);
  write_aero_outputs(out, c.file, summaries, c.table_mach, basis);
  return 0;
}

int aero_from_study(const std::string& db_path, const std::string& study,
                    const std::optional<std::string>& variant, std::optional<double> table_mach,
                    const std::string& out) {
  using studies::InputError;
  using studies::InputIssue;
  check_aero_out_dir(out, {{"--db", db_path}});
  const std::unique_ptr<db::ReadOnlyDatabase> opened = open_results_database(db_path);
  const db::ReadOnlyDatabase& db = *opened;
  const db::QueryResult st =
      db.query("SELECT id, kind, file_sha256, definition FROM studies WHERE name = ?1", {study});
  if (st.rows.empty())
    throw InputError("command line", InputIssue{"--from-study", "a study in " + db_path, "'" + study + "'"});
  if (db::to_text(st.rows[0][1]) != "aero")
    throw InputError("command line", InputIssue{"--from-study", "a study of kind aero",
                                                "kind " + db::to_text(st.rows[0][1])});
  const std::int64_t id = std::get<std::int64_t>(st.rows[0][0]);
  // the runs of the study as it is defined now (a run of an earlier definition, e.g. before a case's
  // angles changed its discretisation, is not one of its points)
  std::set<std::string> keys;
  const std::vector<studies::RunSpec> points =
      studies::parse_study(json::parse(db::to_text(st.rows[0][3])), "study " + study,
                           db::to_text(st.rows[0][2]))
          .runs;
  for (const studies::RunSpec& r : points) keys.insert(r.run_key);
  const db::QueryResult vr =
      db.query("SELECT DISTINCT variant FROM runs WHERE study_id = ?1 AND status = 'complete'", {id});
  std::set<std::string> variants;
  for (const auto& r : vr.rows) variants.insert(db::to_text(r[0]));
  std::string chosen;
  if (variant) {
    if (!variants.count(*variant))
      throw InputError("command line",
                       InputIssue{"--variant", "a variant with complete runs", "'" + *variant + "'"});
    chosen = *variant;
  } else if (variants.size() == 1) {
    chosen = *variants.begin();
  } else {
    throw InputError("command line", InputIssue{"--variant",
                                                variants.empty() ? "a study with complete runs"
                                                                 : "one of the study's variants",
                                                variants.empty() ? "none complete" : "none named"});
  }
  // Every point of the chosen variant must be complete, as datamap build requires every node: a
  // table with a missing angle would be interpolated across it without a word.
  std::map<std::string, std::string> state;  // run key -> status (and error)
  for (const auto& r : db.query("SELECT run_key, status, error FROM runs WHERE study_id = ?1", {id}).rows)
    state[db::to_text(r[0])] =
        db::to_text(r[1]) + (db::to_text(r[2]).empty() ? "" : ": " + db::to_text(r[2]));
  std::vector<InputIssue> missing;
  for (const studies::RunSpec& r : points) {
    if (r.variant != chosen) continue;
    const auto found = state.find(r.run_key);
    if (found != state.end() && found->second == "complete") continue;
    missing.push_back({"--from-study",
                       "a complete run for every point (beamride run the study file, which resumes)",
                       fmt::format("Mach {}, alpha {} deg (run {}) {}", r.params.value("mach", 0.0),
                                   r.params.value("alpha_deg", 0.0), r.run_key,
                                   found == state.end() ? "not run" : found->second)});
  }
  if (!missing.empty()) throw InputError("study " + study, missing);
  const db::QueryResult rr = db.query(
      "SELECT id, params, git_commit, run_key FROM runs WHERE study_id = ?1 AND status = 'complete' AND "
      "variant = ?2 "
      "ORDER BY run_index",
      {id, chosen});
  const db::QueryResult mr = db.query(
      "SELECT m.run_id, m.name, m.value FROM metrics m JOIN runs r ON r.id = m.run_id "
      "WHERE r.study_id = ?1 AND r.status = 'complete' AND r.variant = ?2 AND m.value IS NOT NULL",
      {id, chosen});
  std::map<std::int64_t, json> by_run;
  for (const auto& m : mr.rows) by_run[std::get<std::int64_t>(m[0])][db::to_text(m[1])] = db::to_double(m[2]);
  json summaries = json::array();
  std::set<std::pair<double, double>> seen;
  std::set<std::string> commits;
  std::string vehicle_name, method;
  for (const auto& r : rr.rows) {
    if (!keys.count(db::to_text(r[3]))) continue;
    const json params = json::parse(db::to_text(r[1]));
    if (vehicle_name.empty()) {
      vehicle_name = params.at("vehicle").get<std::string>();
      method = params.value("method", std::string("time-accurate"));
    }
    if (params.at("vehicle") != vehicle_name)
      throw InputError("command line", InputIssue{"--from-study", "runs of one vehicle", "several vehicles"});
    json s = by_run[std::get<std::int64_t>(r[0])];
    if (!s.contains("CD") || !s.contains("mach") || !s.contains("alpha_deg"))
      throw InputError("command line",
                       InputIssue{"--from-study", "runs with the aero kind's metrics", "a run without"});
    if (!seen.insert({s["mach"].get<double>(), s["alpha_deg"].get<double>()}).second)
      throw InputError("command line",
                       InputIssue{"--from-study",
                                  "one run per (mach, alpha_deg) point (a matrix over other parameters "
                                  "needs one variant each)",
                                  fmt::format("two runs at Mach {}, alpha {} deg", s["mach"].get<double>(),
                                              s["alpha_deg"].get<double>())});
    commits.insert(db::to_text(r[2]));
    summaries.push_back(s);
  }
  if (summaries.empty())
    throw InputError("command line",
                     InputIssue{"--from-study", "complete runs of the study's points", "none"});
  double tm = table_mach.value_or(0.0);
  if (!table_mach) {
    tm = summaries.front()["mach"].get<double>();
    for (const json& s : summaries) tm = std::min(tm, s["mach"].get<double>());
  }
  std::string commit_list;
  for (const auto& c : commits) commit_list += (commit_list.empty() ? "" : ", ") + c;
  const std::string basis = fmt::format(
      "beamride aero --from-study {} ({}, study sha256 {}, git {}; {} flows of the "
      "non-spinning vehicle at Mach {}, {} cells per radius)",
      study, db_path, db::to_text(st.rows[0][2]), commit_list, method, tm,
      summaries.front()["cells_per_radius"].get<double>());
  write_aero_outputs(out, studies::load_vehicle(vehicle_name), summaries, tm, basis);
  return 0;
}

}  // namespace

void add_aero_command(CLI::App& app, Action& action) {
  struct Options {
    std::string file, out = "aero_out", db = "results.db";
    std::optional<std::string> study, variant;
    std::optional<double> table_mach;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "aero",
      "Aerodynamic coefficients of the non-spinning lightcraft from its flow in a free stream, "
      "written as the flight's tables (docs/aero.md)");
  cmd->add_option("case", o->file, "case file (JSON, studies/kinds/aero/aero.schema.json)");
  cmd->add_option("--from-study", o->study,
                  "take the points from the complete runs of this aero study instead");
  cmd->add_option("--db", o->db, "results database of --from-study")->capture_default_str();
  cmd->add_option("--variant", o->variant, "--from-study: the study's variant");
  cmd->add_option("--table-mach", o->table_mach,
                  "--from-study: the Mach number of the tables (default: the lowest)");
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->callback([o, &action] {
    action = [o] {
      if (o->file.empty() == !o->study.has_value())
        throw studies::InputError(
            "command line",
            studies::InputIssue{"case/--from-study", "a case file or --from-study NAME (one of them)",
                                o->file.empty() ? "neither" : "both"});
      if (!o->study && (o->variant || o->table_mach))
        throw studies::InputError(
            "command line",
            studies::InputIssue{"--variant/--table-mach",
                                "only with --from-study (a case file says table_mach)", "given"});
      return o->study ? aero_from_study(o->db, *o->study, o->variant, o->table_mach, o->out)
                      : run_aero_case(o->file, o->out);
    };
  });
}

}  // namespace beamride::cli

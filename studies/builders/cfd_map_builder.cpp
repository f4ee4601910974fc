#include "studies/builders/cfd_map_builder.hpp"

#include <fmt/format.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>

#include "core/cfd/flux/flux.hpp"
#include "core/cfd/reconstruct/reconstruct.hpp"
#include "core/cfd/time_integrator.hpp"
#include "core/impulse/map_builder.hpp"
#include "core/impulse/node_symmetry.hpp"
#include "db/provenance.hpp"
#include "db/query.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/study.hpp"
#include "studies/kinds/datamap/map_study.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"

namespace beamride::studies {

using nlohmann::json;

namespace {

constexpr const char* kComponents[6] = {"dU_x_mps",       "dU_y_mps",       "dU_z_mps",
                                        "dOmega_x_radps", "dOmega_y_radps", "dOmega_z_radps"};

struct RunRow {
  std::int64_t id = 0;
  std::string status, error, git_commit, tool_version;
  double wall_s = 0;
  std::map<std::string, double> metrics;
};

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

std::string joined(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s) out += (out.empty() ? "" : " ") + x;
  return out;
}

// The variant the map is built from: the one named, or the study's only one.
std::string choose_variant(const json& definition, const std::string& asked, const std::string& source) {
  const json variants = definition.value("variants", json::array());
  std::vector<std::string> names;
  for (const auto& v : variants) names.push_back(v.at("name").get<std::string>());
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : " | ") + n;
  if (asked.empty()) {
    if (names.size() <= 1) return names.empty() ? "" : names.front();
    throw InputError(source, InputIssue{"--variant", "one of the study's maps: " + list, "none named"});
  }
  for (const auto& n : names)
    if (n == asked) return n;
  throw InputError(source, InputIssue{"--variant", names.empty() ? "none (the study has no variants)" : list,
                                      "'" + asked + "'"});
}

}  // namespace

impulse::DataMap build_cfd_map(const CfdMapRequest& req) {
  const std::string source = "datamap build --from-study " + req.study;
  if (!std::filesystem::exists(req.db_path))
    throw InputError("command line",
                     InputIssue{"--db", "an existing results database", "'" + req.db_path + "'"});
  const db::ReadOnlyDatabase db(req.db_path);
  const db::QueryResult st =
      db.query("SELECT id, kind, definition, file_sha256, file_path, git_commit FROM studies WHERE name = ?1",
               {req.study});
  if (st.rows.empty())
    throw InputError("command line",
                     InputIssue{"--from-study", "a study in " + req.db_path, "'" + req.study + "'"});
  const auto& srow = st.rows.front();
  if (db::to_text(srow[1]) != "datamap")
    throw InputError("command line",
                     InputIssue{"--from-study", "a study of kind datamap", "kind " + db::to_text(srow[1])});
  const std::int64_t study_id = std::get<std::int64_t>(srow[0]);
  const json definition = json::parse(db::to_text(srow[2]));
  const std::string variant = choose_variant(definition, req.variant, source);
  const json params = map_params_of_variant(definition, variant);
  const MapStudy ms = map_study_from_params(params, source);

  // the runs of the study by run key
  std::map<std::string, RunRow> runs;
  std::map<std::int64_t, std::string> key_of;
  const db::QueryResult rr = db.query(
      "SELECT id, run_key, status, error, wall_s, git_commit, tool_version FROM runs WHERE study_id = ?1",
      {study_id});
  for (const auto& r : rr.rows) {
    RunRow row;
    row.id = std::get<std::int64_t>(r[0]);
    row.status = db::to_text(r[2]);
    row.error = db::to_text(r[3]);
    row.wall_s = db::to_double(r[4]);
    row.git_commit = db::to_text(r[5]);
    row.tool_version = db::to_text(r[6]);
    key_of[row.id] = db::to_text(r[1]);
    runs[db::to_text(r[1])] = row;
  }
  const db::QueryResult mr = db.query(
      "SELECT m.run_id, m.name, m.value FROM metrics m JOIN runs r ON r.id = m.run_id "
      "WHERE r.study_id = ?1 AND r.status = 'complete' AND m.value IS NOT NULL",
      {study_id});
  for (const auto& m : mr.rows)
    runs[key_of[std::get<std::int64_t>(m[0])]].metrics[db::to_text(m[1])] = db::to_double(m[2]);

  // one increment per computed placement, or the list of what is missing
  std::vector<impulse::Increment> computed;
  std::vector<std::string> keys;
  std::vector<InputIssue> missing;
  std::set<std::string> commits, versions;
  double wall_total = 0, cells_max = 0;
  for (std::size_t c = 0; c < ms.plan.computed.size(); ++c) {
    const std::string key = make_run_key("datamap", variant, ms.node_params[c], 1);
    keys.push_back(key);
    const auto found = runs.find(key);
    const impulse::ComputedNode& n = ms.plan.computed[c];
    const std::string node =
        fmt::format("node (y, z) = ({}, {}) m, tilt {} deg (run {})", n.y_m, n.z_m, ms.tilt_deg[n.it], key);
    if (found == runs.end() || found->second.status != "complete") {
      const std::string state = found == runs.end() ? "not run"
                                : found->second.error.empty()
                                    ? found->second.status
                                    : found->second.status + ": " + found->second.error;
      missing.push_back({"", "a complete run for every node (beamride run the study file, which resumes)",
                         node + " " + state});
      computed.emplace_back();
      continue;
    }
    const RunRow& r = found->second;
    impulse::Increment v;
    for (int k = 0; k < 6; ++k) {
      const auto m = r.metrics.find(kComponents[k]);
      if (m == r.metrics.end()) {
        missing.push_back({"", fmt::format("metric {} of every node", kComponents[k]), node + ": absent"});
        break;
      }
      (k < 3 ? v.dU_mps[k] : v.dOmega_radps[k - 3]) = m->second;
    }
    computed.push_back(v);
    commits.insert(r.git_commit);
    versions.insert(r.tool_version);
    wall_total += r.wall_s;
    if (r.metrics.count("cells")) cells_max = std::max(cells_max, r.metrics.at("cells"));
  }
  if (!missing.empty()) {
    const std::size_t total = missing.size();
    if (total > 20) {
      missing.resize(20);
      missing.push_back(
          {"", "", fmt::format("... {} nodes missing in all, of {}", total, ms.plan.computed.size())});
    }
    throw InputError(source, missing);
  }

  const PulseCase first = pulse_case_from_params(ms.node_params.front(), source);
  impulse::DataMap map = impulse::blank_map(first.setup.vehicle, ms.axes, "cfd", ms.outside);
  // The air of the pulses (the nodes differ only in their placement).
  map.ambient_density_kgm3 = first.setup.ambient_density_kgm3;
  map.ambient_pressure_Pa = first.setup.ambient_pressure_Pa;
  impulse::fill_from_plan(map, ms.plan, computed);
  for (const impulse::NodeSource& s : ms.plan.sources)
    map.node_provenance.push_back({keys[s.computed], s.how, runs[keys[s.computed]].wall_s});

  map.resolution["cells_per_radius"] = first.setup.cells_per_radius;
  map.resolution["map_nodes"] = static_cast<double>(map.values.size());
  map.resolution["computed_nodes"] = static_cast<double>(ms.plan.computed.size());
  map.resolution["rays"] = first.setup.rays_rings * first.setup.rays_azimuths;
  map.resolution["cells_max"] = cells_max;
  auto& p = map.provenance;
  p["tool_version"] = db::tool_version();
  p["git_commit"] = db::git_commit();
  p["runs_git_commit"] = joined(commits);
  p["runs_tool_version"] = joined(versions);
  p["created_at"] = utc_now();
  p["study"] = req.study;
  p["study_sha256"] = db::to_text(srow[3]);
  p["study_file"] = db::to_text(srow[4]);
  p["database"] = req.db_path;
  if (!variant.empty()) p["variant"] = variant;
  p["vehicle_file"] = params.at("vehicle").get<std::string>();
  p["resolution"] = first.resolution;
  p["source"] = coupling::to_string(first.setup.source);
  p["source_width_m"] = first.setup.source_width_m > 0.0
                            ? impulse::provenance_number(first.setup.source_width_m)
                            : "default (the focal cavity's gap, or one cell)";
  p["symmetry"] = impulse::to_string(ms.symmetry);
  p["mirrors"] = ms.mirrors ? "used" : "not used (spin coupling)";
  // From the solver options the pulses ran with, not from the study's text: a default is the code's.
  const auto& solver = first.setup.solver;
  p["flow_solver"] = cfd::to_string(solver.flux) + ", " + cfd::to_string(solver.reconstruction) + ", " +
                     cfd::to_string(solver.time) + ", cfl " + impulse::provenance_number(solver.cfl);
  p["node_wall_s_total"] = impulse::provenance_number(wall_total);
  p["model"] =
      "coupled single pulse per computed node: flow solver on the immersed lightcraft and 6-DOF body "
      "(docs/coupling.md); the other nodes by symmetry (docs/datamap.md)";
  map.validate();
  return map;
}

}  // namespace beamride::studies

// Report sections of `flight` studies (studies/kinds/flight/flight.cpp): altitude and vertical velocity
// against time for every run (the paper's Fig. 3a–b), lateral and angular offsets against time, a
// table per run and a comparison per variant and mass (median over seeds). Several flight studies in
// one report get one section each and a combined comparison.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

namespace {

struct Run {
  std::int64_t id = 0;
  std::string study, variant, termination;
  std::int64_t seed = 0;
  CompleteRun metrics;  // read through the kind's declarations
  std::string matrix;   // matrix values other than the mass, "name=value …"
  double get(const std::string& k) const { return metrics.number(k); }
  // The map's file as the study names it (runs recorded before the flights named their map: "").
  std::string map() const { return metrics.text("map_file"); }
  // Where the beam left the map ("" when it did not).
  std::string edge() const {
    const std::string e = metrics.text("map_edge");
    if (e.empty() || std::isnan(get("map_edge_value"))) return e;
    char buf[64];
    std::snprintf(buf, sizeof buf, " (at %.6g)", get("map_edge_value"));
    return e + buf;
  }
  std::string mass_label() const { return reports::mass_label(get("mass_kg")); }
  std::string label(bool with_seed) const {
    std::string s = (variant.empty() ? std::string("run") : variant) + " " + mass_label();
    if (!matrix.empty()) s += " " + matrix;
    if (with_seed) s += " seed " + std::to_string(seed);
    return s;
  }
  bool riding() const {
    // altitude_table: the computed altitude factor ran out with the vehicle still on the beam.
    return termination == "altitude" || termination == "duration" || termination == "pulses" ||
           termination == "altitude_table";
  }
};

std::vector<Run> load_runs(const db::ReadOnlyDatabase& db, const StudyInfo& study) {
  std::vector<Run> runs;
  std::map<std::int64_t, std::size_t> by_id;
  for (auto& c : complete_runs(db, study)) {
    by_id.emplace(c.id, runs.size());
    runs.push_back({c.id, study.name, c.variant, c.text("termination"), c.seed, std::move(c), ""});
  }
  // Matrix values other than the mass (initial offsets, …) tell runs of the same variant apart.
  const auto params = db.query(
      "SELECT p.run_id, p.name, p.value, p.text FROM run_params p JOIN runs r ON r.id = p.run_id JOIN "
      "studies st "
      "ON st.id = r.study_id WHERE st.name = ?1 AND p.in_matrix = 1 AND p.name != 'mass_kg' "
      "ORDER BY p.run_id, p.name",
      {study.name});
  for (const auto& row : params.rows) {
    const auto found = by_id.find(std::get<std::int64_t>(row[0]));
    if (found == by_id.end()) continue;
    std::string& text = runs[found->second].matrix;
    const std::string value =
        std::holds_alternative<std::nullptr_t>(row[2]) ? db::to_text(row[3]) : db::to_text(row[2]);
    text += (text.empty() ? "" : " ") + db::to_text(row[1]) + "=" + value;
  }
  return runs;
}

json vega_lines(json values, const char* x, const char* x_title, const char* y, const char* y_title,
                const std::string& legend) {
  json spec = vega_lite(std::move(values));
  spec["mark"] = {{"type", "line"}, {"strokeWidth", 1.5}};
  spec["encoding"] = {
      {"x", {{"field", x}, {"type", "quantitative"}, {"title", x_title}}},
      {"y", {{"field", y}, {"type", "quantitative"}, {"title", y_title}}},
      {"color", {{"field", "run"}, {"type", "nominal"}, {"title", legend}, {"legend", {{"labelLimit", 0}}}}}};
  return spec;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

db::Value number_or_null(double x) {
  return std::isnan(x) ? db::Value(nullptr) : db::Value(x);
}

// Median over seeds per (study, variant, mass), in order of first appearance.
Table comparison(const std::vector<Run>& runs, bool with_study) {
  Table t;
  t.title = "Comparison per variant and mass (median over seeds)";
  t.columns = {"variant",
               "mass_kg",
               "matrix",
               "map",
               "runs",
               "riding_fraction",
               "flight_time_s",
               "max_altitude_m",
               "final_vertical_velocity_mps",
               "max_lateral_offset_m",
               "max_angular_offset_deg",
               "evaluations_per_pulse",
               "wall_time_s"};
  if (with_study) t.columns.insert(t.columns.begin(), "study");
  std::vector<std::string> order;
  std::map<std::string, std::vector<const Run*>> groups;
  for (const Run& r : runs) {
    char key[256];
    std::snprintf(key, sizeof key, "%s|%s|%.9g|%s|%s", r.study.c_str(), r.variant.c_str(), r.get("mass_kg"),
                  r.matrix.c_str(), r.map().c_str());
    if (!groups.count(key)) order.push_back(key);
    groups[key].push_back(&r);
  }
  for (const std::string& k : order) {
    const auto& g = groups[k];
    auto med = [&](const char* name) {
      std::vector<double> v;
      for (const Run* r : g) v.push_back(r->get(name));
      return median(v);
    };
    double riding = 0;
    for (const Run* r : g) riding += r->riding() ? 1.0 : 0.0;
    std::vector<db::Value> row;
    if (with_study) row.emplace_back(g.front()->study);
    row.emplace_back(g.front()->variant);
    row.emplace_back(g.front()->get("mass_kg"));
    row.emplace_back(g.front()->matrix);
    row.emplace_back(g.front()->map());
    row.emplace_back(static_cast<std::int64_t>(g.size()));
    row.emplace_back(riding / static_cast<double>(g.size()));
    for (const char* name :
         {"flight_time_s", "max_altitude_m", "final_vertical_velocity_mps", "max_lateral_offset_m",
          "max_angular_offset_deg", "evaluations_per_pulse", "wall_time_s"})
      row.push_back(number_or_null(med(name)));
    t.rows.push_back(std::move(row));
  }
  t.caption =
      "riding_fraction: share of seeds whose flight ended at the altitude, duration or pulse limit "
      "rather than by losing the beam or at the ground. map: the data-map flown (table \"Data-maps "
      "flown\").";
  return t;
}

// One row per map the runs flew: file, builder, resolution, the builder's commit, and how it held for
// the flown vehicles (docs/datamap.md#scaling-to-another-vehicle).
Table maps_table(const std::vector<Run>& runs) {
  Table t;
  t.title = "Data-maps flown";
  t.columns = {"map", "builder", "resolution", "commit", "map_similarity", "runs", "beam_lost_at"};
  std::vector<std::string> order;
  std::map<std::string, std::vector<const Run*>> by_map;
  for (const Run& r : runs) {
    const std::string key = r.map() + "|" + r.metrics.text("map_similarity");
    if (!by_map.count(key)) order.push_back(key);
    by_map[key].push_back(&r);
  }
  for (const std::string& key : order) {
    const auto& g = by_map[key];
    const Run& r = *g.front();
    std::map<std::string, int> edges;
    for (const Run* x : g)
      if (!x->metrics.text("map_edge").empty()) edges[x->metrics.text("map_edge")]++;
    std::string lost;
    for (const auto& [e, n] : edges) lost += (lost.empty() ? "" : "; ") + e + " (" + std::to_string(n) + ")";
    t.rows.push_back({r.map().empty() ? std::string("not recorded") : r.map(), r.metrics.text("map_builder"),
                      r.metrics.text("map_resolution"), r.metrics.text("map_commit"),
                      r.metrics.text("map_similarity"), static_cast<std::int64_t>(g.size()),
                      lost.empty() ? std::string("-") : lost});
  }
  t.caption =
      "map_similarity: exact when the flown vehicle is dynamically similar to the map's (the offsets "
      "scale with r/r0), extrapolated when the increments are carried by the impulse laws (impulse "
      "proportional to E, Eq. 30; angular impulse to E r). beam_lost_at: the bound of the map the "
      "incidence crossed when a flight lost the beam, and how many flights (offsets in m, tilt in rad, "
      "in the flown vehicle's map).";
  return t;
}

// "on MAP (builder B, resolution R)" for the captions: every map the runs flew.
std::string maps_caption(const std::vector<Run>& runs) {
  std::vector<std::string> seen;
  std::string text;
  for (const Run& r : runs) {
    const std::string m = r.map();
    if (m.empty() || std::find(seen.begin(), seen.end(), m) != seen.end()) continue;
    seen.push_back(m);
    text += (text.empty() ? "" : "; ") + m + " (builder " + r.metrics.text("map_builder") + ", " +
            r.metrics.text("map_resolution") + ", commit " + r.metrics.text("map_commit") + ")";
  }
  return text.empty() ? "" : " Data-map: " + text + ".";
}

}  // namespace

void flight_sections(const db::ReadOnlyDatabase& db, const std::vector<StudyInfo>& studies, Report& report) {
  std::vector<Run> all;
  for (const auto& s : studies) {
    Section sec;
    sec.title = s.name + ": multi-pulse flight (laser pointing)";
    sec.paragraphs.push_back(
        "Each run flies the vehicle scaled to its mass (Eqs. 14, 22) pulse by pulse at the vehicle's "
        "frequency: the "
        "controller places the beam, the data-map gives the velocity and spin increments at the incidence, "
        "times the "
        "decay factor of Eqs. 10-11, and the 6-DOF equations carry the vehicle to the next pulse "
        "(docs/flight.md). "
        "Altitude and vertical velocity against time are the paper's Fig. 3a-b.");
    const std::vector<Run> runs = load_runs(db, s);
    if (runs.empty()) {
      sec.paragraphs.push_back("No complete runs.");
      report.sections.push_back(std::move(sec));
      continue;
    }
    std::map<std::string, int> seeds_per_group;
    for (const Run& r : runs) seeds_per_group[r.variant + "|" + r.mass_label() + "|" + r.matrix]++;
    bool several_seeds = false;
    for (const auto& [k, n] : seeds_per_group) several_seeds |= n > 1;

    Table t;
    t.title = "Runs";
    t.columns = {"variant",
                 "seed",
                 "mass_kg",
                 "matrix",
                 "map",
                 "termination",
                 "map_edge",
                 "flight_time_s",
                 "pulses",
                 "max_altitude_m",
                 "final_vertical_velocity_mps",
                 "max_lateral_offset_m",
                 "max_angular_offset_deg",
                 "evaluations_per_pulse",
                 "wall_time_s"};
    for (const Run& r : runs) {
      std::vector<db::Value> row;
      row.emplace_back(r.variant);
      row.emplace_back(r.seed);
      row.emplace_back(r.get("mass_kg"));
      row.emplace_back(r.matrix);
      row.emplace_back(r.map());
      row.emplace_back(r.termination);
      row.emplace_back(r.edge());
      for (const char* k :
           {"flight_time_s", "pulses", "max_altitude_m", "final_vertical_velocity_mps",
            "max_lateral_offset_m", "max_angular_offset_deg", "evaluations_per_pulse", "wall_time_s"})
        row.push_back(number_or_null(r.get(k)));
      t.rows.push_back(std::move(row));
    }
    const std::string on_maps = maps_caption(runs);
    t.caption =
        "map_edge: the bound of the data-map the beam's incidence crossed when the flight lost it, "
        "and the incidence's value there." +
        on_maps;
    sec.tables.push_back(maps_table(runs));
    sec.tables.push_back(comparison(runs, false));
    sec.tables.back().caption += on_maps;
    sec.tables.push_back(std::move(t));

    // What tells the runs apart names the curves; what they share goes to the captions.
    std::vector<Parameters> params;
    for (const Run& r : runs) {
      Parameters p = {{"variant", r.variant}, {"m", r.mass_label()}};
      std::stringstream matrix(r.matrix);
      for (std::string kv; matrix >> kv;) p.push_back({kv.substr(0, kv.find('=')), kv});
      if (several_seeds) p.push_back({"seed", "seed " + std::to_string(r.seed)});
      params.push_back(std::move(p));
    }
    const ParameterSplit split = split_parameters(params);
    // Trajectories, thinned to about 400 points per run.
    json values = json::array();
    std::map<std::string, std::vector<double>> columns;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const Run& r = runs[k];
      const std::int64_t pulses = static_cast<std::int64_t>(std::max(1.0, r.get("pulses")));
      const std::int64_t stride = std::max<std::int64_t>(1, pulses / 400);
      const auto traj = db.query(
          "SELECT t_s, x_m, vx_mps, lateral_offset_m, angular_offset_rad FROM trajectory WHERE run_id = ?1 "
          "AND "
          "(pulse % ?2 = 0 OR pulse = (SELECT MAX(pulse) FROM trajectory WHERE run_id = ?1)) ORDER BY pulse",
          {r.id, stride});
      const std::string label = split.labels[k].empty() ? r.label(several_seeds) : split.labels[k];
      for (const auto& row : traj.rows) {
        const json point = {{"run", label},
                            {"t_s", db::to_double(row[0])},
                            {"altitude_m", db::to_double(row[1])},
                            {"vertical_velocity_mps", db::to_double(row[2])},
                            {"lateral_offset_mm", 1000 * db::to_double(row[3])},
                            {"angular_offset_deg", db::to_double(row[4]) * 180.0 / M_PI}};
        for (const char* c : {"altitude_m", "lateral_offset_mm", "angular_offset_deg"})
          columns[c].push_back(point.at(c).get<double>());
        values.push_back(point);
      }
    }
    double height = 0;
    for (double a : columns["altitude_m"]) height = std::max(height, std::abs(a));
    const std::string legend = split.legend_title("run");
    auto figure = [&](const char* title, const char* field, const char* axis, const char* caption) {
      Figure f;
      f.title = title;
      f.caption = with_shared(caption, split, "flights") + on_maps;
      f.vega_lite = vega_lines(values, "t_s", "time (s)", field, axis, legend);
      sec.figures.push_back(std::move(f));
    };
    figure("Altitude against time (Fig. 3a)", "altitude_m", "altitude (m)",
           "Altitude at each pulse. Flights end at the altitude or duration limit, at the ground, or when "
           "the beam "
           "is lost (the incidence leaves the data-map).");
    figure("Vertical velocity against time (Fig. 3b)", "vertical_velocity_mps", "vertical velocity (m/s)",
           "Under geometric scaling the heavier vehicles fly faster: the drag term shrinks as (m0/m)^(1/3) "
           "(Eq. 37).");
    // A flight that stays on the axis has neither offset: zero to 1e-9 of the altitude climbed (mm
    // against m, deg against m with a 1-m lever: rounding either way).
    if (nonzero(columns["lateral_offset_mm"], 1000 * height))
      figure("Lateral offset against time", "lateral_offset_mm", "distance from the launch axis (mm)",
             "Distance of the centre of mass from the launch axis (R of Eqs. 12-13).");
    else
      sec.paragraphs.push_back(not_drawn("the lateral offset against time",
                                         "every flight stays on the launch axis: the offset is zero"));
    if (nonzero(columns["angular_offset_deg"], height))
      figure("Angular offset against time", "angular_offset_deg", "angle between axis and beam (deg)",
             "Angle between the vehicle axis and the beam (alpha of Eq. 12).");
    else
      sec.paragraphs.push_back(not_drawn("the angular offset against time",
                                         "every flight keeps its axis on the beam: the angle is zero"));
    report.sections.push_back(std::move(sec));
    all.insert(all.end(), runs.begin(), runs.end());
  }
  if (studies.size() > 1 && !all.empty()) {
    Section sec;
    sec.title = "Flight studies compared";
    sec.tables.push_back(maps_table(all));
    sec.tables.push_back(comparison(all, true));
    report.sections.push_back(std::move(sec));
  }
}

}  // namespace beamride::reports

// Report sections of `optics` studies (studies/kinds/optics/optics.cpp): the runs' energy balance and
// blast source, the energy distribution along the focal ring, and slices of the ray-impulse
// response — ΔU_y against the lateral offset and ΔΩ_z against the tilt — as Vega-Lite plots.
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <string>

#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

namespace {

struct OpticsRun {
  std::int64_t id = 0;
  std::string variant;
  CompleteRun metrics;  // read through the kind's declarations
  double get(const std::string& k) const { return metrics.number(k); }
  std::string label() const {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s%sy=%.1f cm z=%.1f cm tilt=%.1f deg", variant.c_str(),
                  variant.empty() ? "" : " ", 100 * get("beam_offset_y_m"), 100 * get("beam_offset_z_m"),
                  get("beam_tilt_deg"));
    return buf;
  }
};

json vega(json values, json mark, json encoding) {
  json spec = vega_lite(std::move(values), 520, 300);
  spec["mark"] = std::move(mark);
  spec["encoding"] = std::move(encoding);
  return spec;
}

json q(const char* field, const char* title) {
  return {{"field", field}, {"type", "quantitative"}, {"title", title}};
}

// The complete runs with their numeric metrics, in run order.
struct OpticsRuns {
  std::vector<OpticsRun> list;
  std::map<std::int64_t, std::size_t> index_of;  // run id -> position in list
};

OpticsRuns load_optics_runs(const db::ReadOnlyDatabase& db, const StudyInfo& study) {
  OpticsRuns runs;
  for (auto& c : complete_runs(db, study)) {
    if (!c.has_numbers()) continue;  // the kind's runs all have numbers; a text-only run has no point
    runs.index_of.emplace(c.id, runs.list.size());
    runs.list.push_back({c.id, c.variant, std::move(c)});
  }
  return runs;
}

Table runs_table(const OpticsRuns& runs) {
  Table t;
  t.title = "Runs: energy balance, blast source, ray-impulse increments";
  t.columns = {"variant",        "offset_y_m",         "offset_z_m", "tilt_deg",  "captured_fraction",
               "deposited_J",    "missed_J",           "shadowed_J", "escaped_J", "source_r_m",
               "source_x_m",     "source_azimuth_deg", "dU_x_mps",   "dU_y_mps",  "dU_z_mps",
               "dOmega_y_radps", "dOmega_z_radps"};
  const char* keys[] = {"beam_offset_y_m", "beam_offset_z_m", "beam_tilt_deg",      "captured_fraction",
                        "deposited_J",     "missed_J",        "shadowed_J",         "escaped_J",
                        "source_r_m",      "source_x_m",      "source_azimuth_deg", "dU_x_mps",
                        "dU_y_mps",        "dU_z_mps",        "dOmega_y_radps",     "dOmega_z_radps"};
  for (const auto& r : runs.list) {
    std::vector<db::Value> row;
    row.reserve(1 + std::size(keys));
    row.emplace_back(std::in_place_type<std::string>, r.variant);
    for (const char* k : keys) {
      const double v = r.get(k);
      if (std::isnan(v))
        row.emplace_back(nullptr);
      else
        row.emplace_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

// Energy along the focal ring, one line per run: only the untilted runs (all runs when none is),
// coloured by the offset.
std::optional<Figure> ring_figure(const db::ReadOnlyDatabase& db, const std::string& study,
                                  const OpticsRuns& runs) {
  const auto ring = db.query(
      "SELECT r.id, se.t, se.value FROM series se JOIN runs r ON r.id = se.run_id JOIN studies st ON st.id "
      "= r.study_id WHERE st.name = ?1 AND r.status = 'complete' AND se.name = 'ring_energy_J' "
      "ORDER BY r.run_index, se.i",
      {study});
  bool any_untilted = false;
  for (const auto& r : runs.list) any_untilted = any_untilted || r.get("beam_tilt_deg") == 0;
  json values = json::array();
  for (const auto& row : ring.rows) {
    const auto it = runs.index_of.find(std::get<std::int64_t>(row[0]));
    if (it == runs.index_of.end()) continue;
    const OpticsRun& r = runs.list[it->second];
    if (any_untilted && r.get("beam_tilt_deg") != 0) continue;
    values.push_back({{"azimuth_deg", db::to_double(row[1])},
                      {"energy_J", db::to_double(row[2])},
                      {"run", r.label()},
                      {"offset_y_cm", 100 * r.get("beam_offset_y_m")},
                      {"series", r.variant.empty() ? "run" : r.variant}});
  }
  if (values.empty()) return std::nullopt;
  Figure f;
  f.title = "Absorbed energy along the focal ring";
  f.caption = std::string("Energy per azimuth bin of the focal grid (azimuth from +y towards +z)") +
              (any_untilted ? ", untilted runs" : "") +
              ". On axis it is uniform; an offset towards +y brightens the ring near 0 deg.";
  f.vega_lite =
      vega(values, {{"type", "line"}},
           {{"x", q("azimuth_deg", "azimuth (deg)")},
            {"y", q("energy_J", "absorbed energy per bin (J)")},
            {"color", {{"field", "offset_y_cm"}, {"type", "quantitative"}, {"title", "offset y (cm)"}}},
            {"detail", {{"field", "run"}, {"type", "nominal"}}},
            {"column", {{"field", "series"}, {"type", "nominal"}, {"title", nullptr}}}});
  f.vega_lite["width"] = 300;
  return f;
}

// The data-map slices through the runs: against the lateral offset (z = 0, no tilt), against the
// tilt (beam centred), and the captured fraction of every run.
struct Slices {
  json lateral = json::array(), tilt = json::array(), capture = json::array();
};

Slices slices(const OpticsRuns& runs) {
  Slices out;
  for (const auto& r : runs.list) {
    const double y = r.get("beam_offset_y_m"), z = r.get("beam_offset_z_m"), th = r.get("beam_tilt_deg");
    const std::string series = r.variant.empty() ? "run" : r.variant;
    out.capture.push_back({{"offset_y_cm", 100 * y},
                           {"tilt_deg", th},
                           {"series", series},
                           {"captured_fraction", r.get("captured_fraction")}});
    if (z == 0 && th == 0 && !std::isnan(r.get("dU_y_mps")))
      out.lateral.push_back({{"offset_y_cm", 100 * y},
                             {"dU_y_mps", r.get("dU_y_mps")},
                             {"dOmega_z_radps", r.get("dOmega_z_radps")},
                             {"series", series}});
    if (y == 0 && z == 0 && !std::isnan(r.get("dOmega_z_radps")))
      out.tilt.push_back({{"tilt_deg", th},
                          {"dOmega_z_radps", r.get("dOmega_z_radps")},
                          {"dU_y_mps", r.get("dU_y_mps")},
                          {"series", series}});
  }
  return out;
}

void add_slice_figures(const Slices& s, Section& sec) {
  if (!s.lateral.empty()) {
    Figure f;
    f.title = "Data-map slice: dU_y against the lateral offset (z = 0, no tilt)";
    f.caption = "dU_y with the sign of the offset pushes the vehicle towards the beam centre (restoring).";
    f.vega_lite = vega(s.lateral, {{"type", "line"}, {"point", true}},
                       {{"x", q("offset_y_cm", "beam offset y (cm)")},
                        {"y", q("dU_y_mps", "dU_y (m/s)")},
                        {"color", {{"field", "series"}, {"type", "nominal"}}}});
    sec.figures.push_back(std::move(f));
    Figure g;
    g.title = "Data-map slice: dOmega_z against the lateral offset (z = 0, no tilt)";
    g.vega_lite = vega(s.lateral, {{"type", "line"}, {"point", true}},
                       {{"x", q("offset_y_cm", "beam offset y (cm)")},
                        {"y", q("dOmega_z_radps", "dOmega_z (rad/s)")},
                        {"color", {{"field", "series"}, {"type", "nominal"}}}});
    sec.figures.push_back(std::move(g));
  }
  if (!s.tilt.empty()) {
    Figure f;
    f.title = "Data-map slice: dOmega_z against the tilt (beam centred)";
    f.caption = "The tilt leans the beam towards +y; dOmega_z > 0 turns the nose towards the beam direction.";
    f.vega_lite = vega(s.tilt, {{"type", "line"}, {"point", true}},
                       {{"x", q("tilt_deg", "tilt (deg)")},
                        {"y", q("dOmega_z_radps", "dOmega_z (rad/s)")},
                        {"color", {{"field", "series"}, {"type", "nominal"}}}});
    sec.figures.push_back(std::move(f));
  }
  Figure f;
  f.title = "Captured fraction against the lateral offset";
  f.vega_lite = vega(s.capture, {{"type", "point"}, {"filled", true}},
                     {{"x", q("offset_y_cm", "beam offset y (cm)")},
                      {"y", q("captured_fraction", "captured fraction")},
                      {"color", {{"field", "tilt_deg"}, {"type", "quantitative"}, {"title", "tilt (deg)"}}},
                      {"shape", {{"field", "series"}, {"type", "nominal"}}}});
  sec.figures.push_back(std::move(f));
}

}  // namespace

void optics_sections(const db::ReadOnlyDatabase& db, const std::vector<StudyInfo>& studies, Report& report) {
  for (const auto& s : studies) {
    Section sec;
    sec.title = s.name + ": optics (ray tracing, focal deposition, ray-impulse response)";
    sec.paragraphs.push_back(
        "Each run traces the beam through the parametric type-200 optics at one offset (y, z, in the "
        "centre-of-mass plane) and tilt (the beam leaning towards +y): rays are reflected by the parabolic "
        "mirror onto the focal ring, a fraction mu is absorbed along their paths through the focal grid, the "
        "densest cell is the blast source (paper Section II.D). The ray-impulse model turns the deposition "
        "into dU and dOmega (docs/optics.md).");
    const OpticsRuns runs = load_optics_runs(db, s);
    if (runs.list.empty()) {
      sec.paragraphs.push_back("No complete runs.");
      report.sections.push_back(std::move(sec));
      continue;
    }
    sec.tables.push_back(runs_table(runs));
    if (auto ring = ring_figure(db, s.name, runs)) sec.figures.push_back(std::move(*ring));
    add_slice_figures(slices(runs), sec);
    report.sections.push_back(std::move(sec));
  }
}

}  // namespace beamride::reports

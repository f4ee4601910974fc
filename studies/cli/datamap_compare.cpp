// beamride datamap compare A.json B.json [--tilt-deg T] [--z-m Z] [--format table|csv|json] [--report FILE]
// beamride datamap crossval FILE [--format table|csv|json]
// compare: both maps at the same points of a slice (core/impulse/map_compare.hpp), printed, and with
// --report an HTML (or Markdown) report holding the table and Vega-Lite plots of ΔU and ΔΩ against y.
// crossval: the leave-one-node-out errors of the map's trilinear and monotone cubic interpolants
// (core/impulse/cross_validation.hpp).
#include "studies/cli/datamap_compare.hpp"

#include <fmt/core.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/impulse/cross_validation.hpp"
#include "core/impulse/map_compare.hpp"
#include "reports/report.hpp"
#include "studies/cli/format.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/output_file.hpp"

namespace beamride::cli {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr const char* kNames[6] = {"dU_mps", "dV_mps", "dW_mps", "dP_radps", "dQ_radps", "dR_radps"};

db::Value value_or_null(const std::optional<impulse::Increment>& v, int c) {
  return v ? db::Value(impulse::component(*v, c)) : db::Value(nullptr);
}

std::string label(const std::string& path, const impulse::DataMap& m) {
  return std::filesystem::path(path).filename().string() + " (" + m.builder + ")";
}

// Vega-Lite: the components c0 … c0+2 against y, one row per component, one line per map.
nlohmann::json slice_plot(const impulse::SliceComparison& s, const std::string& la, const std::string& lb,
                          int c0, const char* unit) {
  nlohmann::json values = nlohmann::json::array();
  for (std::size_t i = 0; i < s.y_m.size(); ++i)
    for (int c = c0; c < c0 + 3; ++c)
      for (int which = 0; which < 2; ++which) {
        const auto& v = which == 0 ? s.a[i] : s.b[i];
        if (!v) continue;
        values.push_back({{"y_cm", 100 * s.y_m[i]},
                          {"map", which == 0 ? la : lb},
                          {"component", kNames[c]},
                          {"value", impulse::component(*v, c)}});
      }
  return {{"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
          {"data", {{"values", values}}},
          {"facet", {{"row", {{"field", "component"}, {"type", "nominal"}, {"title", nullptr}}}}},
          {"resolve", {{"scale", {{"y", "independent"}}}}},
          {"spec",
           {{"width", 520},
            {"height", 150},
            {"mark", {{"type", "line"}, {"point", true}}},
            {"encoding",
             {{"x", {{"field", "y_cm"}, {"type", "quantitative"}, {"title", "beam offset y (cm)"}}},
              {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", unit}}},
              {"color", {{"field", "map"}, {"type", "nominal"}}}}}}}};
}

struct CompareOptions {
  std::string a, b, format = "table", report;
  double tilt_deg = 0, z_m = 0;
};

int compare(const CompareOptions& o) {
  const Format format = parse_format(o.format);
  if (!std::isfinite(o.tilt_deg) || o.tilt_deg < 0 || o.tilt_deg > 90)
    throw studies::InputError("command line",
                              studies::InputIssue{"--tilt-deg", "0 to 90", fmt::format("{}", o.tilt_deg)});
  if (!std::isfinite(o.z_m) || std::abs(o.z_m) > 1)
    throw studies::InputError("command line",
                              studies::InputIssue{"--z-m", "-1 to 1", fmt::format("{}", o.z_m)});
  std::string report_format;
  if (!o.report.empty()) {
    report_format = std::filesystem::path(o.report).extension() == ".md" ? "md" : "html";
    require_output_directory(o.report, "--report");
    studies::refuse_output_over_input({"--report", o.report}, {{"A", o.a}, {"B", o.b}});
  }
  const impulse::DataMap a = studies::load_impulse_map(o.a);
  impulse::DataMap b = studies::load_impulse_map(o.b);
  const impulse::MapVehicle a_vehicle{a.mass_kg, a.energy_J, a.reference_radius_m, a.inertia_kgm2};
  const impulse::MapSimilarity similarity = impulse::map_similarity(b, a_vehicle);
  const bool scaled = similarity != impulse::MapSimilarity::same;
  if (scaled) b = impulse::scale_map(b, a_vehicle);
  const std::string scaled_how =
      similarity == impulse::MapSimilarity::exact
          ? "scaled to A's vehicle, exact by similarity: offsets by r/r0"
          : "scaled to A's vehicle, extrapolated: offsets by r/r0, impulse by E (Eq. 30), angular impulse by "
            "E r";
  const impulse::SliceComparison s = impulse::compare_slice(a, b, o.z_m, o.tilt_deg * kDeg);

  db::QueryResult table;
  table.columns = {"y_m"};
  for (const char* n : kNames) {
    table.columns.push_back(std::string(n) + "_A");
    table.columns.push_back(std::string(n) + "_B");
  }
  for (std::size_t i = 0; i < s.y_m.size(); ++i) {
    std::vector<db::Value> row = {s.y_m[i]};
    for (int c = 0; c < 6; ++c) {
      row.push_back(value_or_null(s.a[i], c));
      row.push_back(value_or_null(s.b[i], c));
    }
    table.rows.push_back(std::move(row));
  }
  const std::string la = label(o.a, a), lb = label(o.b, b);
  const std::string where = fmt::format("z = {} m, tilt = {} deg (tilt-aligned frame)", o.z_m, o.tilt_deg);
  if (format == Format::json) {
    nlohmann::json out = {{"A", o.a},
                          {"B", o.b},
                          {"z_m", o.z_m},
                          {"tilt_deg", o.tilt_deg},
                          {"B_scaled_to_A", scaled},
                          {"map_similarity", impulse::to_string(similarity)},
                          {"common_points", s.common},
                          {"rows", nlohmann::json::array()}};
    for (int c = 0; c < 6; ++c) out["max_abs_difference"][kNames[c]] = s.max_abs_difference[c];
    for (const auto& row : table.rows) {
      nlohmann::json r = nlohmann::json::object();
      for (std::size_t c = 0; c < row.size(); ++c)
        r[table.columns[c]] =
            std::holds_alternative<double>(row[c]) ? nlohmann::json(std::get<double>(row[c])) : nullptr;
      out["rows"].push_back(r);
    }
    fmt::print("{}\n", out.dump(2));
  } else {
    if (format == Format::table) {
      fmt::print("A: {}\nB: {}{}\nslice at {}; empty: outside the map (beam lost)\n", la, lb,
                 scaled ? " (" + scaled_how + ")" : "", where);
    }
    fmt::print("{}", format_result(table, format));
    if (format == Format::table) {
      fmt::print("max |A - B| over {} common points:", s.common);
      for (int c = 0; c < 6; ++c) fmt::print(" {} {:.4g}", kNames[c], s.max_abs_difference[c]);
      fmt::print("\n");
    }
  }
  if (!o.report.empty()) {
    reports::Report r;
    r.title = "Data-maps compared: " + la + " and " + lb;
    reports::Section sec;
    sec.title = "Slice at " + where;
    sec.paragraphs.push_back("A = " + o.a + " (builder " + a.builder + "), B = " + o.b + " (builder " +
                             b.builder + ")" + (scaled ? ", " + scaled_how + "." : ".") +
                             " Each map is evaluated by its own interpolant at the y nodes of both maps; "
                             "an empty cell is outside the map (beam lost).");
    reports::Table t = reports::table_from_query(table, "Increments against y");
    db::QueryResult diff;
    diff.columns = {"component", "max_abs_difference"};
    for (int c = 0; c < 6; ++c) diff.rows.push_back({std::string(kNames[c]), s.max_abs_difference[c]});
    sec.tables.push_back(std::move(t));
    sec.tables.push_back(reports::table_from_query(diff, "Largest difference over the common points"));
    sec.figures.push_back({"Velocity increments against the beam offset", slice_plot(s, la, lb, 0, "m/s"),
                           "dU along the vehicle axis, dV along the tilt direction, dW across it."});
    sec.figures.push_back(
        {"Angular-velocity increments against the beam offset", slice_plot(s, la, lb, 3, "rad/s"),
         "dP about the axis, dQ and dR about the lateral axes (dR turns the vehicle in the tilt plane)."});
    r.sections.push_back(std::move(sec));
    studies::write_output_file(o.report,
                               report_format == "md" ? reports::render_markdown(r) : reports::render_html(r));
    fmt::print(stderr, "report -> {}\n", o.report);
  }
  return 0;
}

int crossval(const std::string& path, const std::string& format_text) {
  const Format format = parse_format(format_text);
  const impulse::DataMap m = studies::load_impulse_map(path);
  const impulse::CrossValidation lin = impulse::leave_one_out(m, impulse::Interpolation::trilinear);
  const impulse::CrossValidation cub = impulse::leave_one_out(m, impulse::Interpolation::monotone_cubic);
  db::QueryResult t;
  t.columns = {"component",     "axis",          "nodes",     "range",
               "trilinear_rms", "trilinear_max", "cubic_rms", "cubic_max"};
  const char* axes[4] = {"all", "y", "z", "tilt"};
  for (int c = 0; c < 6; ++c)
    for (int a = 0; a < 4; ++a) {
      const impulse::PredictionError& l = a == 0 ? lin.all[c] : lin.by_axis[a - 1][c];
      const impulse::PredictionError& q = a == 0 ? cub.all[c] : cub.by_axis[a - 1][c];
      if (a > 0 && l.count == 0) continue;
      t.rows.push_back({std::string(kNames[c]), std::string(axes[a]), static_cast<std::int64_t>(l.count),
                        lin.range[c], l.rms, l.max, q.rms, q.max});
    }
  if (format == Format::table)
    fmt::print(
        "leave-one-node-out errors of {} (each interior node of an axis with 3 or more nodes, predicted "
        "from the rest of its line)\n",
        path);
  fmt::print("{}", format_result(t, format));
  return 0;
}

}  // namespace

void add_datamap_compare_commands(CLI::App& datamap, Action& action) {
  auto o = std::make_shared<CompareOptions>();
  auto* cmd = datamap.add_subcommand("compare",
                                     "Two maps on the same slice: ΔU and ΔΩ against y, printed and plotted");
  cmd->add_option("a", o->a, "first map file")->required();
  cmd->add_option("b", o->b, "second map file (scaled to the first's vehicle if it differs)")->required();
  cmd->add_option("--tilt-deg", o->tilt_deg, "tilt of the slice")->capture_default_str();
  cmd->add_option("--z-m", o->z_m, "z offset of the slice")->capture_default_str();
  cmd->add_option("--format", o->format, "table, csv or json")->capture_default_str();
  cmd->add_option("--report", o->report,
                  "also write a report with the table and Vega-Lite plots (.html or .md)");
  cmd->callback([o, &action] { action = [o] { return compare(*o); }; });

  auto path = std::make_shared<std::pair<std::string, std::string>>("", "table");
  auto* cv = datamap.add_subcommand("crossval", "Leave-one-node-out errors of the map's interpolants");
  cv->add_option("file", path->first, "map file")->required();
  cv->add_option("--format", path->second, "table, csv or json")->capture_default_str();
  cv->callback([path, &action] { action = [path] { return crossval(path->first, path->second); }; });
}

}  // namespace beamride::cli

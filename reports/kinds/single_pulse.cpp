// Report sections of `single_pulse` studies (studies/kinds/single_pulse/single_pulse.cpp): the
// runs' increments, impulse, interaction time and cost; the paper's Fig. 1 (ΔU and ΔΩ against t* for
// the masses of the study, one curve each); Fig. 2 (axial impulse against energy with the fitted
// k_b and its spread, the thrust history of each energy, and Δt_b against energy with the fitted
// Δt_b0 and Eq. 32's E^(1/3) law); the pressure on the symmetry plane of the first run at four times
// (the blast leaving the cavity and reaching the shroud); the coupled pulse beside a data-map's value
// at the same placement when the runs name one (compare_map).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

namespace {

struct Run {
  std::int64_t id = 0;
  std::string variant, mode, resolution, source;
  CompleteRun metrics;  // read through the kind's declarations
  double get(const std::string& k) const { return metrics.number(k); }
  std::string label() const {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s%s%s, E = %.4g J, y = %.3g mm, tilt = %.3g deg", variant.c_str(),
                  variant.empty() ? "" : " ", mass_label(get("mass_kg")).c_str(), get("energy_J"),
                  1e3 * get("offset_y_m"), get("tilt_deg"));
    return buf;
  }
};

std::vector<Run> load_runs(const db::ReadOnlyDatabase& db, const StudyInfo& study) {
  std::vector<Run> runs;
  for (auto& c : complete_runs(db, study))
    runs.push_back({c.id, c.variant, c.text("mode"), c.text("resolution"), c.text("source"), std::move(c)});
  return runs;
}

db::Value num(double x) {
  return std::isnan(x) ? db::Value(nullptr) : db::Value(x);
}

Table runs_table(const std::vector<Run>& runs) {
  Table t;
  t.title = "Pulses";
  t.columns = {"run",           "mode",      "resolution", "source", "dU_x m/s", "dU_y m/s", "dOmega_z rad/s",
               "impulse_x N s", "k_b N s/J", "dt_b us",    "end t*", "cells",    "steps",    "wall s"};
  for (const Run& r : runs)
    t.rows.push_back({r.label(), r.mode, r.resolution, r.source, num(r.get("dU_x_mps")),
                      num(r.get("dU_y_mps")), num(r.get("dOmega_z_radps")), num(r.get("impulse_x_Ns")),
                      num(r.get("kb_NsJ")), num(1e6 * r.get("interaction_time_s")),
                      num(r.get("end_time_tstar")), num(r.get("cells")), num(r.get("steps")),
                      num(r.get("wall_s"))});
  t.caption =
      "dU, dOmega in the tilt-aligned frame (docs/datamap.md); k_b = axial impulse / beam energy (Eq. 30); "
      "dt_b: the "
      "time after which the running axial impulse stays within 1 % of its final value (docs/coupling.md).";
  return t;
}

// The histories of the runs, thinned to about 400 points per curve, with t in units of t*.
json histories(const db::ReadOnlyDatabase& db, const std::vector<Run>& runs,
               const std::vector<std::string>& names) {
  json values = json::array();
  for (const Run& r : runs) {
    const double tstar = r.get("tstar_s");
    for (const std::string& name : names) {
      const auto rows =
          db.query("SELECT t, value FROM series WHERE run_id = ?1 AND name = ?2 ORDER BY i", {r.id, name});
      const std::size_t n = rows.rows.size(), every = std::max<std::size_t>(1, n / 400);
      for (std::size_t k = 0; k < n; ++k) {
        if (k % every != 0 && k + 1 != n) continue;
        const double t = db::to_double(rows.rows[k][0]);
        values.push_back({{"run", r.label()},
                          {"quantity", name},
                          {"t_us", 1e6 * t},
                          {"tstar", t / tstar},
                          {"value", db::to_double(rows.rows[k][1])}});
      }
    }
  }
  return values;
}

json line_chart(json values, const char* x, const char* x_title, const char* quantity, const char* y_title) {
  json spec = vega_lite(std::move(values), 520, 260);
  spec["transform"] = json::array({{{"filter", std::string("datum.quantity == '") + quantity + "'"}}});
  spec["mark"] = {{"type", "line"}, {"strokeWidth", 1.5}};
  spec["encoding"] = {{"x", {{"field", x}, {"type", "quantitative"}, {"title", x_title}}},
                      {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", y_title}}},
                      {"color", {{"field", "run"}, {"type", "nominal"}, {"title", "run"}}}};
  return spec;
}

// Fig. 1: the increments against t* for every run (the masses of the study).
void fig1(const db::ReadOnlyDatabase& db, const std::vector<Run>& runs, Section& sec) {
  const json v = histories(db, runs, {"Ux_mps", "Uy_mps", "r_radps", "Fx_N"});
  sec.figures.push_back({"Fig. 1a: axial velocity increment against t*",
                         line_chart(v, "tstar", "t / t*", "Ux_mps", "dU_x (m/s)"),
                         "Dynamical equivalence (Eqs. 14, 22): scaled vehicles give the same curve."});
  sec.figures.push_back({"Fig. 1b: lateral velocity increment against t*",
                         line_chart(v, "tstar", "t / t*", "Uy_mps", "dU_y (m/s)"), ""});
  sec.figures.push_back({"Fig. 1c: angular velocity increment (pitch about z) against t*",
                         line_chart(v, "tstar", "t / t*", "r_radps", "dOmega_z (rad/s)"), ""});
  sec.figures.push_back({"Blast load on the vehicle", line_chart(v, "tstar", "t / t*", "Fx_N", "F_x (N)"),
                         "The wall-face load (pressure on the staircase surface), whole vehicle."});
}

// Fig. 2: impulse and interaction time against energy, at one mass.
void fig2(const db::ReadOnlyDatabase& db, const std::vector<Run>& runs, Section& sec) {
  double sie = 0, see = 0, e0 = std::nan("");
  std::vector<double> ratio;
  json points = json::array();
  for (const Run& r : runs) {
    const double e = r.get("energy_J"), i = r.get("impulse_x_Ns");
    sie += i * e, see += e * e;
    ratio.push_back(i / e);
    e0 = r.get("reference_energy_J");
    points.push_back({{"energy_J", e},
                      {"impulse_Ns", i},
                      {"dt_b_us", 1e6 * r.get("interaction_time_s")},
                      {"dt_b90_us", 1e6 * r.get("interaction_time_90_s")}});
  }
  const double kb = sie / see;
  std::sort(ratio.begin(), ratio.end());
  // Δt_b = Δt_b0 (r/r0)^(5/2) (E0/E)^(1/2) (Eq. 31) by least squares on Δt_b0: at one vehicle size the
  // blast time t* ∝ E^(-1/2); Eq. 32's E^(1/3) is the same law for vehicles scaled by Eqs. 14 and 22
  double num_ = 0, den = 0;
  const double rr = runs.front().get("radius_ratio");
  for (const Run& r : runs) {
    const double s = std::pow(r.get("radius_ratio"), 2.5) * std::sqrt(e0 / r.get("energy_J"));
    num_ += r.get("interaction_time_s") * s, den += s * s;
  }
  const double dtb0 = num_ / den;
  json fit = json::array();
  double emin = INFINITY, emax = 0;
  for (const Run& r : runs)
    emax = std::max(emax, r.get("energy_J")), emin = std::min(emin, r.get("energy_J"));
  for (int k = 0; k <= 40; ++k) {
    const double e = emin * 0.9 + (emax * 1.05 - emin * 0.9) * k / 40;
    fit.push_back({{"energy_J", e},
                   {"impulse_Ns", kb * e},
                   {"dt_b_us", 1e6 * dtb0 * std::pow(rr, 2.5) * std::sqrt(e0 / e)},
                   {"dt_b32_us", 1e6 * dtb0 * std::cbrt(e / e0)}});
  }
  char buf[600];
  std::snprintf(buf, sizeof buf,
                "Fitted k_b = %.4g N s/J (least squares through the origin; I/E from %.4g to %.4g over the "
                "runs; the paper: "
                "1.1e-4, Fig. 2a). Fitted Dt_b0 = %.4g us at E0 = %.4g J (the paper: about 1000 us, Fig. "
                "2b), by Eq. 31, "
                "Dt_b = Dt_b0 (r/r0)^(5/2) (E0/E)^(1/2): at one vehicle size the blast time scales as t*, "
                "E^(-1/2); Eq. 32's "
                "E^(1/3) is the same law for vehicles scaled with the energy (Eqs. 14, 22), drawn dotted for "
                "comparison.",
                kb, ratio.front(), ratio.back(), 1e6 * dtb0, e0);
  sec.paragraphs.push_back(buf);
  auto layered = [&](const char* y, const char* title) {
    return json{
        {"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
        {"width", 520},
        {"height", 260},
        {"layer",
         json::array(
             {{{"data", {{"values", points}}},
               {"mark", {{"type", "point"}, {"filled", true}, {"size", 60}}},
               {"encoding",
                {{"x", {{"field", "energy_J"}, {"type", "quantitative"}, {"title", "beam energy E (J)"}}},
                 {"y", {{"field", y}, {"type", "quantitative"}, {"title", title}}}}}},
              {{"data", {{"values", fit}}},
               {"mark", {{"type", "line"}, {"strokeDash", {4, 3}}}},
               {"encoding",
                {{"x", {{"field", "energy_J"}, {"type", "quantitative"}}},
                 {"y", {{"field", y}, {"type", "quantitative"}}}}}}})}};
  };
  sec.figures.push_back({"Fig. 2a: axial impulse against energy",
                         layered("impulse_Ns", "axial impulse (N s)"),
                         "Dashed: k_b E with the fitted k_b (Eq. 30)."});
  sec.figures.push_back({"Fig. 2b: thrust history",
                         line_chart(histories(db, runs, {"Fx_N"}), "t_us", "t (us)", "Fx_N", "F_x (N)"), ""});
  json dtb = layered("dt_b_us", "interaction time (us)");
  dtb["layer"].push_back({{"data", {{"values", fit}}},
                          {"mark", {{"type", "line"}, {"strokeDash", {1, 2}}}},
                          {"encoding",
                           {{"x", {{"field", "energy_J"}, {"type", "quantitative"}}},
                            {"y", {{"field", "dt_b32_us"}, {"type", "quantitative"}}}}}});
  sec.figures.push_back(
      {"Fig. 2c: interaction time against energy", dtb,
       "Dashed: Eq. 31 at this vehicle's size with the fitted Dt_b0; dotted: Eq. 32, Dt_b0 (E/E0)^(1/3)."});
}

// The pressure on the symmetry plane at the run's pictures (plane_p_Pa_K over the tiles plane_x_m,
// plane_y_m), a heatmap per time, p / p_ambient on a log scale; nothing when the run has none.
void pressure_plane(const db::ReadOnlyDatabase& db, const Run& r, Section& sec) {
  const auto rows = db.query(
      "SELECT name, i, t, value FROM series WHERE run_id = ?1 AND name LIKE 'plane\\_%' ESCAPE '\\' "
      "ORDER BY name, i",
      {r.id});
  std::map<std::int64_t, double> x, y;
  std::map<std::string, std::vector<std::array<double, 3>>> times;  // name -> (i, t, p)
  for (const auto& row : rows.rows) {
    const std::string name = std::get<std::string>(row[0]);
    const auto i = static_cast<std::int64_t>(db::to_double(row[1]));
    const double t = db::to_double(row[2]), v = db::to_double(row[3]);
    if (name == "plane_x_m")
      x[i] = v;
    else if (name == "plane_y_m")
      y[i] = v;
    else
      times[name].push_back({double(i), t, v});
  }
  if (times.empty() || x.empty()) return;
  // the tiles' half-widths: half the smallest gap between distinct centres
  auto half_gap = [](const std::map<std::int64_t, double>& c) {
    std::vector<double> v;
    for (const auto& [i, value] : c) v.push_back(value);
    std::sort(v.begin(), v.end());
    double gap = INFINITY;
    for (std::size_t k = 1; k < v.size(); ++k)
      if (v[k] - v[k - 1] > 1e-12 * std::abs(v[k])) gap = std::min(gap, v[k] - v[k - 1]);
    return std::isfinite(gap) ? 0.5 * gap : 0.5;
  };
  const double hx = half_gap(x), hy = half_gap(y), tstar = r.get("tstar_s");
  const double p_amb = std::isnan(r.get("ambient_pressure_Pa")) ? 101325.0 : r.get("ambient_pressure_Pa");
  json values = json::array();
  for (const auto& [name, cells] : times)
    for (const auto& [i, t, p] : cells) {
      const auto tile = static_cast<std::int64_t>(i);
      if (!x.count(tile) || !y.count(tile)) continue;
      char label[64];
      std::snprintf(label, sizeof label, "t = %.2f t*", t / tstar);
      values.push_back({{"time", label},
                        {"tstar", t / tstar},
                        {"x0_mm", 1e3 * (x[tile] - hx)},
                        {"x1_mm", 1e3 * (x[tile] + hx)},
                        {"y0_mm", 1e3 * (y[tile] - hy)},
                        {"y1_mm", 1e3 * (y[tile] + hy)},
                        {"p_ratio", p / p_amb}});
    }
  json spec = {{"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
               {"data", {{"values", std::move(values)}}},
               {"facet",
                {{"field", "time"},
                 {"type", "ordinal"},
                 {"title", nullptr},
                 {"sort", {{"field", "tstar"}, {"op", "min"}}}}},
               {"columns", 2},
               {"spec",
                {{"width", 260},
                 {"height", 180},
                 {"mark", {{"type", "rect"}}},
                 {"encoding",
                  {{"x", {{"field", "x0_mm"}, {"type", "quantitative"}, {"title", "x along the axis (mm)"}}},
                   {"x2", {{"field", "x1_mm"}}},
                   {"y", {{"field", "y0_mm"}, {"type", "quantitative"}, {"title", "r or y (mm)"}}},
                   {"y2", {{"field", "y1_mm"}}},
                   {"color",
                    {{"field", "p_ratio"},
                     {"type", "quantitative"},
                     {"scale", {{"type", "log"}, {"scheme", "inferno"}}},
                     {"title", "p / p_ambient"}}}}}}}};
  sec.figures.push_back(
      {"Pressure on the symmetry plane at " + std::to_string(times.size()) + " times", spec,
       "Run " + r.label() +
           ": the pressure over the fluid cells of the plane z = 0 (axisymmetric: the (x, r) "
           "plane), averaged on tiles of at most 60 x 60; blank tiles are the vehicle's "
           "solids. The blast leaves the cavity and reaches the shroud within about one t*."});
}

Table map_table(const std::vector<Run>& runs) {
  Table t;
  t.title = "Coupled pulse beside the data-map";
  t.columns = {"run", "dU_x pulse", "dU_x map", "dU_y pulse", "dU_y map", "dOmega_z pulse", "dOmega_z map"};
  for (const Run& r : runs)
    if (!std::isnan(r.get("map_dU_x_mps")))
      t.rows.push_back({r.label(), num(r.get("dU_x_mps")), num(r.get("map_dU_x_mps")), num(r.get("dU_y_mps")),
                        num(r.get("map_dU_y_mps")), num(r.get("dOmega_z_radps")),
                        num(r.get("map_dOmega_z_radps"))});
  t.caption =
      "The map's increments interpolated at the pulse's placement (the map scaled to the pulse's vehicle).";
  return t;
}

// The inertia law (docs/models.md#scaling-theory): per exponent xi the increments of each mass against
// the smallest mass's at the same xi (or the reference vehicle's), with dOmega_z scaled by r/r0
// (invariant under geometric similarity). Empty unless the runs differ in xi and in mass.
Table inertia_law_table(const std::vector<Run>& runs) {
  Table t;
  std::map<double, std::vector<const Run*>> by_xi;
  std::set<double> masses;
  for (const Run& r : runs) by_xi[r.get("inertia_exponent")].push_back(&r), masses.insert(r.get("mass_kg"));
  if (by_xi.size() < 2 || masses.size() < 2) return t;
  t.title = "Inertia law: the rotational equivalence of the scaled vehicles";
  t.columns = {"run",
               "xi",
               "mass kg",
               "r/r0",
               "dU_x m/s",
               "dU_y m/s",
               "dOmega_z rad/s",
               "dOmega_z r/r0",
               "dU_y vs ref %",
               "dOmega_z r/r0 vs ref %"};
  auto pct = [](double a, double ref) { return ref == 0 ? std::nan("") : 100.0 * (a / ref - 1.0); };
  // The reference of each xi: its smallest mass, or a run of the reference vehicle (r/r0 = 1, where
  // I = I0 whatever xi) when that is smaller.
  const Run* base = nullptr;
  for (const Run& r : runs)
    if (r.get("radius_ratio") == 1.0 && (!base || r.get("mass_kg") < base->get("mass_kg"))) base = &r;
  for (auto& [xi, group] : by_xi) {
    std::sort(group.begin(), group.end(),
              [](const Run* a, const Run* b) { return a->get("mass_kg") < b->get("mass_kg"); });
    const Run& ref = base && base->get("mass_kg") <= group.front()->get("mass_kg") ? *base : *group.front();
    const double ref_w = ref.get("dOmega_z_radps") * ref.get("radius_ratio");
    for (const Run* r : group) {
      const double w = r->get("dOmega_z_radps") * r->get("radius_ratio");
      t.rows.push_back({r->label(), num(xi), num(r->get("mass_kg")), num(r->get("radius_ratio")),
                        num(r->get("dU_x_mps")), num(r->get("dU_y_mps")), num(r->get("dOmega_z_radps")),
                        num(w), num(pct(r->get("dU_y_mps"), ref.get("dU_y_mps"))), num(pct(w, ref_w))});
    }
  }
  t.caption =
      "I = I0 (m/m0)^xi. Under geometric similarity at one air density (E ~ m, r ~ m^(1/3), I ~ m r^2, "
      "xi = 5/3) the coupled pulse is similar in t*, so dU and dOmega_z r/r0 are the same for every mass "
      "(to round-off at one number of cells per radius); at the paper's xi = 4/3 (Eq. 22) the heavier "
      "vehicle turns further during its pulse and the flow it meets differs. 'vs ref': against the "
      "smallest mass at the same xi, or the reference vehicle's run (r/r0 = 1, where xi changes nothing).";
  return t;
}

}  // namespace

void single_pulse_sections(const db::ReadOnlyDatabase& db, const std::vector<StudyInfo>& studies,
                           Report& report) {
  for (const auto& s : studies) {
    Section sec;
    sec.title = s.name + ": coupled single pulses (flow solver + 6-DOF)";
    sec.paragraphs.push_back(
        "Each run is one laser pulse computed by the flow solver on the immersed lightcraft coupled to the "
        "6-DOF rigid "
        "body (paper Section II.C, docs/coupling.md): the beam is ray traced, the absorbed energy deposited "
        "in the gas, "
        "and flow and body advance together until the blast load has died away.");
    const std::vector<Run> runs = load_runs(db, s);
    if (runs.empty()) {
      sec.paragraphs.push_back("No complete run.");
      report.sections.push_back(std::move(sec));
      continue;
    }
    sec.tables.push_back(runs_table(runs));
    std::set<double> masses, energies;
    for (const Run& r : runs) masses.insert(r.get("mass_kg")), energies.insert(r.get("energy_J"));
    fig1(db, runs, sec);
    pressure_plane(db, runs.front(), sec);
    if (masses.size() == 1 && energies.size() >= 2) fig2(db, runs, sec);
    if (Table law = inertia_law_table(runs); !law.rows.empty()) sec.tables.push_back(std::move(law));
    const Table maps = map_table(runs);
    if (!maps.rows.empty()) sec.tables.push_back(maps);
    report.sections.push_back(std::move(sec));
  }
}

}  // namespace beamride::reports

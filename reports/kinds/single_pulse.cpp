// Report sections of `single_pulse` studies (studies/kinds/single_pulse/single_pulse.cpp): the
// runs' increments, impulse, interaction time and cost; the paper's Fig. 1 (ΔU and ΔΩ against t* for
// the masses of the study, one curve each); Fig. 2 (axial impulse against energy with the fitted
// k_b and its spread, the thrust history of each energy, and Δt_b against energy with the fitted
// Δt_b0 and Eq. 32's E^(1/3) law); the pressure on the symmetry plane of the first run at four times
// (the blast leaving the cavity and reaching the shroud); the coupled pulse beside a data-map's value
// at the same placement when the runs name one (compare_map).
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "reports/paper.hpp"
#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

namespace {

struct Run {
  std::int64_t id = 0;
  std::string variant, mode, resolution, source;
  CompleteRun metrics;  // read through the kind's declarations
  std::string legend;   // what differs from the study's other runs (split_parameters)
  json key = nullptr;   // the case without its grid (Report::case_key), null when there is none
  double get(const std::string& k) const { return metrics.number(k); }
  std::string label() const {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s%s%s, E = %.4g J, y = %.3g mm, tilt = %.3g deg", variant.c_str(),
                  variant.empty() ? "" : " ", mass_label(get("mass_kg")).c_str(), get("energy_J"),
                  1e3 * get("offset_y_m"), get("tilt_deg"));
    return buf;
  }
  Parameters parameters() const {
    char e[48], y[48], tilt[48];
    std::snprintf(e, sizeof e, "E = %.4g J", get("energy_J"));
    std::snprintf(y, sizeof y, "y = %.3g mm", 1e3 * get("offset_y_m"));
    std::snprintf(tilt, sizeof tilt, "tilt = %.3g deg", get("tilt_deg"));
    return {{"variant", variant},
            {"m", mass_label(get("mass_kg"))},
            {"E", e},
            {"y", y},
            {"tilt", tilt},
            {"resolution", resolution.empty() ? ""
                           : std::isdigit(static_cast<unsigned char>(resolution[0]))
                               ? resolution + " cells/r"
                               : resolution + " resolution"}};
  }
};

struct Runs {
  std::vector<Run> runs;
  ParameterSplit split;
};

Runs load_runs(const db::ReadOnlyDatabase& db, const StudyInfo& study, const Report& report) {
  Runs out;
  for (auto& c : complete_runs(db, study))
    out.runs.push_back(
        {c.id, c.variant, c.text("mode"), c.text("resolution"), c.text("source"), std::move(c), "", nullptr});
  for (Run& r : out.runs) r.key = run_case_key(report, "single_pulse", r.metrics);
  std::vector<Parameters> params;
  for (const Run& r : out.runs) params.push_back(r.parameters());
  out.split = split_parameters(params);
  for (std::size_t i = 0; i < out.runs.size(); ++i)
    out.runs[i].legend =
        out.split.labels[i].empty() ? mass_label(out.runs[i].get("mass_kg")) : out.split.labels[i];
  return out;
}

db::Value num(double x) {
  return std::isnan(x) ? db::Value(nullptr) : db::Value(x);
}

// The grid uncertainty of one of a run's values (docs/convergence.md#grid-uncertainty-in-the-reports); no
// study when the run has no key.
ValueUncertainty run_uncertainty(const Report& report, const Run& r, const std::string& quantity) {
  return uncertainty_for(report, r.key, quantity, r.get("cells_per_radius"), r.get(quantity));
}

// The grid uncertainty of every value a convergence study covers (the shared table of report.hpp).
Table grid_uncertainty_table(const Report& report, const std::vector<Run>& runs) {
  std::vector<KeyedRun> keyed;
  for (const Run& r : runs)
    keyed.push_back({r.label(), r.key, r.resolution, [&r](const std::string& m) { return r.get(m); }});
  return reports::grid_uncertainty_table(report, keyed);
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

// The histories of the runs with t in units of t*, thinned to about 400 points per curve: evenly in
// the sample index, or (log_time) one point per 1/400 of the decades the curve spans, t > 0 only, so
// that a log time axis keeps the first microseconds of the blast.
json histories(const db::ReadOnlyDatabase& db, const std::vector<Run>& runs,
               const std::vector<std::string>& names, bool log_time = false) {
  json values = json::array();
  for (const Run& r : runs) {
    const double tstar = r.get("tstar_s");
    for (const std::string& name : names) {
      const auto rows =
          db.query("SELECT t, value FROM series WHERE run_id = ?1 AND name = ?2 ORDER BY i", {r.id, name});
      const std::size_t n = rows.rows.size(), every = std::max<std::size_t>(1, n / 400);
      double t_lo = INFINITY, t_hi = 0;
      for (const auto& row : rows.rows)
        if (const double t = db::to_double(row[0]); t > 0) t_lo = std::min(t_lo, t), t_hi = std::max(t_hi, t);
      long last_bucket = -1;
      for (std::size_t k = 0; k < n; ++k) {
        const double t = db::to_double(rows.rows[k][0]);
        if (log_time) {
          if (!(t > 0)) continue;
          const long bucket =
              t_hi > t_lo ? static_cast<long>(std::floor(400 * std::log(t / t_lo) / std::log(t_hi / t_lo)))
                          : 0;
          if (bucket == last_bucket && k + 1 != n) continue;
          last_bucket = bucket;
        } else if (k % every != 0 && k + 1 != n) {
          continue;
        }
        values.push_back({{"run", r.legend},
                          {"quantity", name},
                          {"t_us", 1e6 * t},
                          {"tstar", t / tstar},
                          {"value", db::to_double(rows.rows[k][1])}});
      }
    }
  }
  return values;
}

std::vector<double> values_of(const json& v, const std::string& quantity) {
  std::vector<double> out;
  for (const auto& p : v)
    if (p.at("quantity") == quantity && p.at("value").is_number()) out.push_back(p.at("value").get<double>());
  return out;
}

json line_chart(json values, const char* x, const std::string& x_title, const char* quantity,
                const char* y_title, const std::string& legend_title, bool log_x = false) {
  json spec = vega_lite(std::move(values), 520, 260);
  spec["transform"] = json::array({{{"filter", std::string("datum.quantity == '") + quantity + "'"}}});
  spec["mark"] = {{"type", "line"}, {"strokeWidth", 1.5}};
  json xenc = {{"field", x}, {"type", "quantitative"}, {"title", x_title}};
  if (log_x) xenc["scale"] = {{"type", "log"}};
  spec["encoding"] = {
      {"x", xenc},
      {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", y_title}}},
      {"color",
       {{"field", "run"}, {"type", "nominal"}, {"title", legend_title}, {"legend", {{"labelLimit", 0}}}}}};
  return spec;
}

// Fig. 1: the increments against t* for every run (the masses of the study). The lateral and
// angular increments are drawn only when some run has one (an on-axis pulse has none).
void fig1(const db::ReadOnlyDatabase& db, const Runs& rs, Section& sec) {
  const auto& runs = rs.runs;
  const std::string legend = rs.split.legend_title();
  const json v = histories(db, runs, {"Ux_mps", "Uy_mps", "r_radps"});
  double ux = 0;
  for (double x : values_of(v, "Ux_mps")) ux = std::max(ux, std::abs(x));
  std::set<double> masses;
  for (const Run& r : runs) masses.insert(r.get("mass_kg"));
  sec.figures.push_back(
      {"Fig. 1a: axial velocity increment against t*",
       line_chart(v, "tstar", "t / t*", "Ux_mps", "dU_x (m/s)", legend),
       with_shared(masses.size() > 1
                       ? "Dynamical equivalence (Eqs. 14, 22): scaled vehicles give the same curve."
                       : "",
                   rs.split, "runs")});
  // zero up to rounding: at most 1e-9 of the largest axial increment (dOmega_z with a 1-m lever)
  const char* why =
      "zero in every run, at most 1e-9 of the largest dU_x: on-axis, untilted pulses push the vehicle "
      "only along its axis";
  if (nonzero(values_of(v, "Uy_mps"), ux))
    sec.figures.push_back({"Fig. 1b: lateral velocity increment against t*",
                           line_chart(v, "tstar", "t / t*", "Uy_mps", "dU_y (m/s)", legend),
                           rs.split.shared_sentence("runs")});
  else
    sec.paragraphs.push_back(
        not_drawn("Fig. 1b, the lateral velocity increment against t*", std::string("dU_y is ") + why));
  if (nonzero(values_of(v, "r_radps"), ux))
    sec.figures.push_back({"Fig. 1c: angular velocity increment (pitch about z) against t*",
                           line_chart(v, "tstar", "t / t*", "r_radps", "dOmega_z (rad/s)", legend),
                           rs.split.shared_sentence("runs")});
  else
    sec.paragraphs.push_back(
        not_drawn("Fig. 1c, the pitch-rate increment against t*", std::string("dOmega_z is ") + why));
  sec.figures.push_back(
      {"Blast load on the vehicle",
       line_chart(histories(db, runs, {"Fx_N"}, true), "tstar", "t / t* (log)", "Fx_N", "F_x (N)", legend,
                  true),
       with_shared(
           "The wall-face load (pressure on the staircase surface), whole vehicle; log time, so that the "
           "blast of the first hundredths of t* and the tail after it both show.",
           rs.split, "runs")});
}

// A point-and-line figure over energy with its fit (dashed) and, below it, the residuals of the fit
// in percent of the fitted value: the fit's quality at a glance.
json fit_and_residuals(const json& points, const json& fit, const char* y, const char* y_title,
                       const char* fit_y, const char* residual) {
  const json x = {{"field", "energy_J"}, {"type", "quantitative"}, {"title", "beam energy E (J)"}};
  json top = {
      {"width", 520},
      {"height", 240},
      {"layer",
       json::array(
           {{{"data", {{"values", points}}},
             {"mark", {{"type", "point"}, {"filled", true}, {"size", 60}}},
             {"encoding", {{"x", x}, {"y", {{"field", y}, {"type", "quantitative"}, {"title", y_title}}}}}},
            {{"data", {{"values", fit}}},
             {"mark", {{"type", "line"}, {"strokeDash", {4, 3}}}},
             {"encoding",
              {{"x", {{"field", "energy_J"}, {"type", "quantitative"}}},
               {"y", {{"field", fit_y}, {"type", "quantitative"}}}}}}})}};
  json bottom = {
      {"width", 520},
      {"height", 110},
      {"layer",
       json::array(
           {{{"data", {{"values", points}}},
             {"mark", {{"type", "point"}, {"filled", true}, {"size", 40}}},
             {"encoding",
              {{"x", x},
               {"y", {{"field", residual}, {"type", "quantitative"}, {"title", "residual (% of fit)"}}}}}},
            {{"data", {{"values", json::array({{{"zero", 0}}})}}},
             {"mark", {{"type", "rule"}, {"color", "#888"}}},
             {"encoding", {{"y", {{"field", "zero"}, {"type", "quantitative"}}}}}}})}};
  return {{"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
          {"vconcat", json::array({top, bottom})}};
}

std::string fmt_runs(std::size_t with_u, std::size_t n) {
  return "a grid uncertainty on " + std::to_string(with_u) + " of the " + std::to_string(n) + " runs";
}

// Fig. 2: impulse and interaction time against energy, at one mass, beside the paper's values.
void fig2(const db::ReadOnlyDatabase& db, const Runs& rs, Section& sec, const Report& report) {
  const auto& runs = rs.runs;
  double sie = 0, see = 0, e0 = std::nan("");
  std::vector<double> ratio;
  for (const Run& r : runs) {
    const double e = r.get("energy_J"), i = r.get("impulse_x_Ns");
    sie += i * e, see += e * e;
    ratio.push_back(i / e);
    e0 = r.get("reference_energy_J");
  }
  const double kb = sie / see;
  std::sort(ratio.begin(), ratio.end());
  // Δt_b = Δt_b0 (r/r0)^(5/2) (E0/E)^(1/2) (Eq. 31) by least squares on Δt_b0: at one vehicle size the
  // blast time t* ∝ E^(-1/2); Eq. 32's E^(1/3) is the same law for vehicles scaled by Eqs. 14 and 22
  double num_ = 0, den = 0;
  const double rr = runs.front().get("radius_ratio");
  auto eq31 = [&](const Run& r) {
    return std::pow(r.get("radius_ratio"), 2.5) * std::sqrt(e0 / r.get("energy_J"));
  };
  for (const Run& r : runs) {
    const double s = eq31(r);
    num_ += r.get("interaction_time_s") * s, den += s * s;
  }
  const double dtb0 = num_ / den;
  // The grid uncertainty of each run's impulse (docs/convergence.md#grid-uncertainty-in-the-reports): a
  // study's impulse_x_Ns, else its kb_NsJ times the run's energy (k_b is the impulse over the beam energy,
  // Eq. 30, at the run's fixed energy). The fit through the origin, k_b = sum(I E)/sum(E^2), gets sum(U_I
  // E)/sum(E^2) when every run has one: the grid's error taken as fully correlated between energies (the same
  // grid, the same walls), the bound of the linear sum.
  std::vector<ValueUncertainty> impulse_u;
  std::size_t with_u = 0;
  double sue = 0;
  for (const Run& r : runs) {
    ValueUncertainty u = run_uncertainty(report, r, "impulse_x_Ns");
    if (!u.has_u()) {
      ValueUncertainty k = run_uncertainty(report, r, "kb_NsJ");
      if (k.has_u() || !u.study) {
        if (k.grid && k.grid->u) k.grid->u = *k.grid->u * r.get("energy_J");
        k.value = r.get("impulse_x_Ns");
        u = k;
      }
    }
    if (u.has_u()) ++with_u, sue += u.u() * r.get("energy_J");
    impulse_u.push_back(u);
  }
  const bool fit_u = with_u == runs.size() && !runs.empty();
  const double kb_u = fit_u ? sue / see : std::nan("");
  json points = json::array();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const Run& r = runs[k];
    const double e = r.get("energy_J"), i = r.get("impulse_x_Ns"), dt = r.get("interaction_time_s");
    points.push_back({{"energy_J", e},
                      {"impulse_Ns", i},
                      {"impulse_residual_pct", 100 * (i - kb * e) / (kb * e)},
                      {"dt_b_us", 1e6 * dt},
                      {"dt_b_residual_pct", 100 * (dt - dtb0 * eq31(r)) / (dtb0 * eq31(r))},
                      {"dt_b90_us", 1e6 * r.get("interaction_time_90_s")}});
    if (impulse_u[k].has_u()) {
      const double u = impulse_u[k].u();
      points.back()["impulse_u_Ns"] = u;
      points.back()["impulse_lo_Ns"] = i - u;
      points.back()["impulse_hi_Ns"] = i + u;
      points.back()["impulse_u_from"] = impulse_u[k].source_text();
    }
  }
  json fit = json::array();
  double emin = INFINITY, emax = 0;
  for (const Run& r : runs)
    emax = std::max(emax, r.get("energy_J")), emin = std::min(emin, r.get("energy_J"));
  for (int k = 0; k <= 40; ++k) {
    const double e = emin * 0.9 + (emax * 1.05 - emin * 0.9) * k / 40;
    fit.push_back({{"energy_J", e},
                   {"impulse_fit_Ns", kb * e},

                   {"impulse_paper_Ns", paper::kImpulseCoefficient.value * e},
                   {"dt_b_fit_us", 1e6 * dtb0 * std::pow(rr, 2.5) * std::sqrt(e0 / e)},
                   {"dt_b32_us", 1e6 * dtb0 * std::cbrt(e / e0)}});
    if (fit_u)
      fit.back()["impulse_fit_lo_Ns"] = (kb - kb_u) * e, fit.back()["impulse_fit_hi_Ns"] = (kb + kb_u) * e;
  }
  char buf[600];
  std::snprintf(buf, sizeof buf,
                "Fitted k_b = %.4g N s/J (least squares through the origin; I/E from %.4g to %.4g over the "
                "runs). Fitted Dt_b0 = %.4g us at E0 = %.4g J by Eq. 31, "
                "Dt_b = Dt_b0 (r/r0)^(5/2) (E0/E)^(1/2): at one vehicle size the blast time scales as t*, "
                "E^(-1/2); Eq. 32's "
                "E^(1/3) is the same law for vehicles scaled with the energy (Eqs. 14, 22), drawn dotted for "
                "comparison.",
                kb, ratio.front(), ratio.back(), 1e6 * dtb0, e0);
  sec.paragraphs.push_back(buf);
  json kb_fig = fit_and_residuals(points, fit, "impulse_Ns", "axial impulse (N s)", "impulse_fit_Ns",
                                  "impulse_residual_pct");
  kb_fig["vconcat"][0]["layer"].push_back(
      {{"data", {{"values", fit}}},
       {"mark", {{"type", "line"}, {"color", "#999"}, {"strokeDash", {1, 2}}}},
       {"encoding",
        {{"x", {{"field", "energy_J"}, {"type", "quantitative"}}},
         {"y", {{"field", "impulse_paper_Ns"}, {"type", "quantitative"}}}}}});
  std::string band_caption;
  if (with_u > 0) {
    const json x = {{"field", "energy_J"}, {"type", "quantitative"}};
    kb_fig["vconcat"][0]["layer"].push_back(
        {{"data", {{"values", points}}},
         {"transform", json::array({{{"filter", "isValid(datum.impulse_lo_Ns)"}}})},
         {"mark", {{"type", "errorbar"}, {"color", "#d62728"}, {"ticks", true}}},
         {"encoding",
          {{"x", x},
           {"y", {{"field", "impulse_lo_Ns"}, {"type", "quantitative"}, {"title", "axial impulse (N s)"}}},
           {"y2", {{"field", "impulse_hi_Ns"}}}}}});
    if (fit_u)
      kb_fig["vconcat"][0]["layer"].push_back(
          {{"data", {{"values", fit}}},
           {"mark", {{"type", "area"}, {"color", "#d62728"}, {"opacity", 0.12}}},
           {"encoding",
            {{"x", x},
             {"y", {{"field", "impulse_fit_lo_Ns"}, {"type", "quantitative"}}},
             {"y2", {{"field", "impulse_fit_hi_Ns"}}}}}});
    for (const ValueUncertainty& u : impulse_u)
      if (u.has_u()) {
        band_caption = " Red bars: the grid uncertainty of " + std::to_string(with_u) + " of the " +
                       std::to_string(runs.size()) + " runs (" + u.source_text() + ")" +
                       (fit_u ? "; shaded: the fit's, k_b +- sum(U E)/sum(E^2)." : ".");
        break;
      }
  }
  sec.figures.push_back(
      {"Fig. 2a: axial impulse against energy", kb_fig,
       with_shared("Dashed: k_b E with the fitted k_b (Eq. 30); grey dotted: the paper's k_b = 1.1e-4 "
                   "N s/J (Fig. 2a). Below: each run's impulse less the fit, in % of the fit." +
                       band_caption,
                   rs.split, "runs")});
  // The thrust history on a log time axis (the blast is over in microseconds, the tail lasts a
  // millisecond) and, below it, the running impulse as a fraction of the final one, whose approach to
  // 99 % is the interaction time Dt_b.
  const json f = histories(db, runs, {"Fx_N", "Ux_mps"}, true);
  json frac = json::array();
  std::map<std::string, double> final_ux;
  for (const auto& p : f)
    if (p.at("quantity") == "Ux_mps") final_ux[p.at("run")] = p.at("value");
  for (const auto& p : f)
    if (p.at("quantity") == "Ux_mps" && final_ux[p.at("run")] != 0) {
      json q = p;
      q["quantity"] = "impulse_fraction";
      q["value"] = p.at("value").get<double>() / final_ux[p.at("run")];
      frac.push_back(std::move(q));
    }
  const std::string legend = rs.split.legend_title();
  json thrust = line_chart(f, "t_us", "t (us, log)", "Fx_N", "F_x (N)", legend, true);
  json running =
      line_chart(frac, "t_us", "t (us, log)", "impulse_fraction", "running impulse / final", legend, true);
  for (json* j : {&thrust, &running}) j->erase("$schema");
  running["height"] = 160;
  const json lines = {{"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
                      {"vconcat", json::array({thrust, running})}};
  sec.figures.push_back(
      {"Fig. 2b: thrust history", lines,
       with_shared(
           "Log time: the blast's peak in the first microseconds and the millisecond-long tail the paper's "
           "Fig. 2b shows. Below: the running axial impulse (m dU_x) over its final value; Dt_b is where it "
           "stays within 1 % of 1.",
           rs.split, "runs")});
  json dtb =
      fit_and_residuals(points, fit, "dt_b_us", "interaction time (us)", "dt_b_fit_us", "dt_b_residual_pct");
  dtb["vconcat"][0]["layer"].push_back({{"data", {{"values", fit}}},
                                        {"mark", {{"type", "line"}, {"strokeDash", {1, 2}}}},
                                        {"encoding",
                                         {{"x", {{"field", "energy_J"}, {"type", "quantitative"}}},
                                          {"y", {{"field", "dt_b32_us"}, {"type", "quantitative"}}}}}});
  dtb["vconcat"][0]["layer"].push_back(
      {{"data",
        {{"values", json::array({{{"energy_J", paper::kReferenceEnergy.value},
                                  {"dt_b_us", 1e6 * paper::kInteractionTime.value}}})}}},
       {"mark", {{"type", "point"}, {"shape", "diamond"}, {"color", "#999"}, {"size", 90}, {"filled", true}}},
       {"encoding",
        {{"x", {{"field", "energy_J"}, {"type", "quantitative"}}},
         {"y", {{"field", "dt_b_us"}, {"type", "quantitative"}}}}}});
  sec.figures.push_back(
      {"Fig. 2c: interaction time against energy", dtb,
       with_shared(
           "Dashed: Eq. 31 at this vehicle's size with the fitted Dt_b0; dotted: Eq. 32, Dt_b0 (E/E0)^(1/3); "
           "grey diamond: the paper's Dt_b0 of about 1000 us at E0 = 420 J (Fig. 2b). Below: each run's Dt_b "
           "less the Eq. 31 fit, in % of the fit.",
           rs.split, "runs")});
  // Beside the paper, for its reference vehicle (the 32.5-g type 200 at E0 = 420 J, r/r0 = 1).
  if (std::abs(rr - 1) < 1e-9 &&
      std::abs(e0 - paper::kReferenceEnergy.value) < 1e-9 * paper::kReferenceEnergy.value) {
    std::vector<paper::Comparison> rows = {
        {"k_b", paper::kImpulseCoefficient.value, kb, paper::kImpulseCoefficient.unit,
         paper::kImpulseCoefficient.where},
        {"Dt_b0", 1e6 * paper::kInteractionTime.value, 1e6 * dtb0, "us", paper::kInteractionTime.where},
        {"u_lim (Eq. 34)", paper::kLimitVelocity.value, paper::limit_velocity(kb, dtb0, e0),
         paper::kLimitVelocity.unit, paper::kLimitVelocity.where}};
    // The grid uncertainty where a convergence study covers the runs: the fit's when every run has
    // one, and the k_b of the run at E0 itself (the quantity a study at E0 measures) as a row of its own.
    if (with_u > 0 || std::any_of(impulse_u.begin(), impulse_u.end(),
                                  [](const ValueUncertainty& u) { return u.study != nullptr; })) {
      rows[0].quantity = "k_b (fit over " + std::to_string(runs.size()) + " energies)";
      rows[0].u = kb_u;
      rows[0].u_source = fit_u ? "the runs' U, fully correlated: sum(U E)/sum(E^2)"
                               : fmt_runs(with_u, runs.size()) + ": none for the fit";
      rows[1].u_source = rows[2].u_source = "no convergence study of this fit";
      for (const Run& r : runs)
        if (std::abs(r.get("energy_J") - e0) <= 1e-9 * e0) {
          const ValueUncertainty u = run_uncertainty(report, r, "kb_NsJ");
          if (!u.study) break;
          paper::Comparison c{"k_b of the run at E0", paper::kImpulseCoefficient.value, r.get("kb_NsJ"),
                              paper::kImpulseCoefficient.unit, paper::kImpulseCoefficient.where};
          c.u = u.u();
          c.u_source = u.source_text();
          rows.insert(rows.begin() + 1, c);
          break;
        }
    }
    sec.tables.push_back(paper::beside_the_paper(
        rows,
        "beamride: the fits above (k_b through the origin, Dt_b0 by Eq. 31) over this study's runs at its "
        "resolution, and Eq. 34's limit velocity from them with the paper's rho = 1.0 kg/m3, S_0 = pi "
        "(0.0612 m)^2 "
        "and C_D = 0.731 (its own k_b and Dt_b0 give 103.6 m/s, printed 104); the paper reads its values off "
        "its "
        "Fig. 2 (\"about 1000 us\")."));
  }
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
               "dOmega_z vs ref %",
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
                        num(w), num(pct(r->get("dU_y_mps"), ref.get("dU_y_mps"))),
                        num(pct(r->get("dOmega_z_radps"), ref.get("dOmega_z_radps"))), num(pct(w, ref_w))});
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
    const Runs rs = load_runs(db, s, report);
    const std::vector<Run>& runs = rs.runs;
    if (runs.empty()) {
      sec.paragraphs.push_back("No complete run.");
      report.sections.push_back(std::move(sec));
      continue;
    }
    sec.tables.push_back(runs_table(runs));
    std::set<double> masses, energies;
    for (const Run& r : runs) masses.insert(r.get("mass_kg")), energies.insert(r.get("energy_J"));
    fig1(db, rs, sec);
    pressure_plane(db, runs.front(), sec);
    if (masses.size() == 1 && energies.size() >= 2)
      fig2(db, rs, sec, report);
    else
      sec.paragraphs.push_back(not_drawn(
          "Fig. 2, impulse and interaction time against energy",
          masses.size() > 1 ? "it needs one vehicle mass; the runs have " + std::to_string(masses.size())
                            : "it needs two energies or more; the runs have one"));
    // The pulse energies of the scaled vehicles beside Eqs. 23-24 (paper-fig1's 1-kg and 10-kg runs).
    std::vector<paper::Comparison> scaled;
    for (const Run& r : runs)
      for (const auto& v : paper::kScaledVehicles)
        if (std::abs(r.get("mass_kg") - v.mass_kg) < 1e-9 * v.mass_kg)
          scaled.push_back({"E of " + r.label(), v.energy_J, r.get("energy_J"), "J", v.where});
    if (!scaled.empty())
      sec.tables.push_back(paper::beside_the_paper(
          scaled,
          "The pulse energy E = E0 m/m0 (Eq. 22) of the scaled vehicles; the paper rounds it to two "
          "figures."));
    if (Table law = inertia_law_table(runs); !law.rows.empty()) sec.tables.push_back(std::move(law));
    const Table maps = map_table(runs);
    if (!maps.rows.empty()) sec.tables.push_back(maps);
    if (Table grid = grid_uncertainty_table(report, runs); !grid.rows.empty())
      sec.tables.push_back(std::move(grid));
    report.sections.push_back(std::move(sec));
  }
}

}  // namespace beamride::reports

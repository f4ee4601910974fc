// Report sections of `aero` studies (studies/kinds/aero/aero.cpp): the coefficients of every point
// (Mach number, angle of attack, resolution) with their band over the averaging window, C_D against
// the paper's 0.731, C_D / C_N / C_m against the angle of attack (one curve per Mach number and
// resolution), and the drag history of each point (how settled the average is).
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "reports/paper.hpp"
#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

namespace {

constexpr double kPaperDrag = paper::kDragCoefficient.value;  // the paper's C_D of the type 200

db::Value num(double x) {
  return std::isnan(x) ? db::Value(nullptr) : db::Value(x);
}

double get(const CompleteRun& r, const std::string& k) {
  return r.number(k);
}

std::string curve(const CompleteRun& r) {
  char buf[120];
  std::snprintf(buf, sizeof buf, "%s%sM %.3g, %s cells/r, %s", r.variant.c_str(),
                r.variant.empty() ? "" : " ", get(r, "mach"), r.text("resolution").c_str(),
                r.text("method").c_str());
  return buf;
}

Table points_table(const std::vector<CompleteRun>& runs) {
  Table t;
  t.title = "Coefficients";
  t.columns = {"curve", "alpha deg", "C_D",      "C_D band", "C_D / 0.731", "C_L",   "C_A",
               "C_N",   "C_m",       "C_m band", "Re",       "mode",        "cells", "wall s"};
  for (const CompleteRun& r : runs)
    t.rows.push_back({curve(r), num(get(r, "alpha_deg")), num(get(r, "CD")), num(get(r, "CD_band")),
                      num(get(r, "CD") / kPaperDrag), num(get(r, "CL")), num(get(r, "CA")), num(get(r, "CN")),
                      num(get(r, "Cm")), num(get(r, "Cm_band")), num(get(r, "reynolds")), r.text("mode"),
                      num(get(r, "cells")), num(get(r, "wall_s"))});
  t.caption =
      "On the vehicle's reference area S and length L = 2r, moments about the centre of mass; C_N pushes "
      "against "
      "the lateral velocity, C_m < 0 turns the nose into the wind (core/dynamics/aerodynamics.hpp). The band "
      "is max "
      "- min over the averaging window (a wake that keeps moving has a wide one). The paper uses C_D = 0.731 "
      "(source not given).";
  return t;
}

}  // namespace

void aero_sections(const db::ReadOnlyDatabase& db, const std::vector<StudyInfo>& studies, Report& report) {
  for (const auto& s : studies) {
    Section sec;
    sec.title = s.name + ": aerodynamic coefficients of the non-spinning lightcraft";
    sec.paragraphs.push_back(
        "Each run is the flow around the immersed vehicle in a free stream at one Mach number and angle of "
        "attack "
        "(core/coupling/aero.hpp, docs/aero.md): the loads on its walls averaged in time (time-accurate) or "
        "over "
        "the last iterations of an LU-SGS march, reduced to coefficients. `beamride aero --from-study " +
        s.name + "` writes them as the flight's tables.");
    const std::vector<CompleteRun> runs = complete_runs(db, s);
    if (runs.empty()) {
      sec.paragraphs.push_back("No complete run.");
      report.sections.push_back(std::move(sec));
      continue;
    }
    sec.tables.push_back(points_table(runs));
    // The curves are named by what differs between them (Mach number, resolution, method, variant).
    std::vector<Parameters> params;
    for (const CompleteRun& r : runs) {
      char mach[32];
      std::snprintf(mach, sizeof mach, "M %.3g", get(r, "mach"));
      params.push_back({{"variant", r.variant},
                        {"M", mach},
                        {"cells/r", r.text("resolution") + " cells/r"},
                        {"method", r.text("method")}});
    }
    const ParameterSplit split = split_parameters(params);
    std::map<std::int64_t, std::string> name_of;
    for (std::size_t k = 0; k < runs.size(); ++k)
      name_of[runs[k].id] = split.labels[k].empty() ? curve(runs[k]) : split.labels[k];
    // Beside the paper: C_D at zero incidence against the paper's 0.731.
    std::vector<paper::Comparison> cmp;
    for (const CompleteRun& r : runs)
      if (std::abs(get(r, "alpha_deg")) < 1e-9 && std::isfinite(get(r, "CD")))
        cmp.push_back(
            {"C_D at alpha = 0, " + curve(r), kPaperDrag, get(r, "CD"), "", paper::kDragCoefficient.where});
    if (!cmp.empty())
      sec.tables.push_back(paper::beside_the_paper(
          cmp,
          "The paper's C_D of the type 200 enters its limit velocity (Eq. 34); it does not say at which "
          "Mach number or how it was found. beamride: each zero-incidence run of this study."));
    // The grid uncertainty of the coefficients where a convergence study covers a point's case
    // (docs/convergence.md#grid-uncertainty-in-the-reports).
    std::vector<KeyedRun> keyed;
    for (const CompleteRun& r : runs) {
      char label[200];
      std::snprintf(label, sizeof label, "%s, alpha %.3g deg", curve(r).c_str(), get(r, "alpha_deg"));
      keyed.push_back({label, run_case_key(report, "aero", r), r.text("resolution"),
                       [&r](const std::string& m) { return r.number(m); }});
    }
    json values = json::array();
    std::size_t with_u = 0;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const CompleteRun& r = runs[k];
      for (const char* c : {"CD", "CN", "Cm"}) {
        json v = {{"curve", name_of[r.id]},
                  {"coefficient", c},
                  {"alpha_deg", get(r, "alpha_deg")},
                  {"value", get(r, c)},
                  {"band", get(r, std::string(c) + "_band")}};
        const ValueUncertainty u =
            uncertainty_for(report, keyed[k].key, c, get(r, "cells_per_radius"), get(r, c));
        // a value without U gets a bar of zero length (nothing drawn): a facet whose values all lack
        // one would otherwise give the bars' layer an empty extent, which Vega warns about
        const double bar = u.has_u() ? u.u() : 0.0;
        if (u.has_u()) v["u"] = bar, ++with_u;
        v["lo"] = get(r, c) - bar;
        v["hi"] = get(r, c) + bar;
        values.push_back(std::move(v));
      }
    }
    const json x = {{"field", "alpha_deg"}, {"type", "quantitative"}, {"title", "angle of attack (deg)"}};
    const json color = {{"field", "curve"},
                        {"type", "nominal"},
                        {"title", split.legend_title("curve")},
                        {"legend", {{"labelLimit", 0}}}};
    json spec = vega_lite(values, 260, 220);
    json line = {{"mark", {{"type", "line"}, {"point", true}}},
                 {"encoding",
                  {{"x", x},
                   {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", "coefficient"}}},
                   {"color", color}}}};
    std::string caption =
        "One curve per Mach number, resolution and method; the flight interpolates the tables linearly in "
        "the angle.";
    if (with_u == 0) {
      spec["mark"] = line["mark"];
      spec["encoding"] = line["encoding"];
      spec["encoding"]["column"] = {{"field", "coefficient"}, {"type", "nominal"}};
    } else {
      // a facet of two layers: the curves and the grid uncertainty's bars
      json bars = {{"mark", {{"type", "rule"}, {"strokeWidth", 2}, {"color", "#c0392b"}}},
                   {"encoding",
                    {{"x", x},
                     {"y", {{"field", "lo"}, {"type", "quantitative"}, {"title", "coefficient"}}},
                     {"y2", {{"field", "hi"}}}}}};
      spec["facet"] = {{"column", {{"field", "coefficient"}, {"type", "nominal"}}}};
      spec["spec"] = {
          {"width", spec["width"]}, {"height", spec["height"]}, {"layer", json::array({line, bars})}};
      spec.erase("width");
      spec.erase("height");
      caption += " Red bars: value ± U, the grid uncertainty of " + std::to_string(with_u) + " of the " +
                 std::to_string(values.size()) + " values (table \"Grid uncertainty\").";
    }
    spec["resolve"] = {{"scale", {{"y", "independent"}}}};
    sec.figures.push_back(
        {"C_D, C_N and C_m against the angle of attack", spec, with_shared(caption, split)});
    json hist = json::array();
    for (const CompleteRun& r : runs) {
      const auto rows =
          db.query("SELECT i, value FROM series WHERE run_id = ?1 AND name = 'CD' ORDER BY i", {r.id});
      const std::size_t n = rows.rows.size(), every = std::max<std::size_t>(1, n / 300);
      char label[160];
      std::snprintf(label, sizeof label, "%s%salpha %.3g", name_of[r.id].c_str(),
                    split.varying.empty() ? "" : ", ", get(r, "alpha_deg"));
      for (std::size_t k = 0; k < n; ++k)
        if (k % every == 0 || k + 1 == n)
          hist.push_back({{"point", label},
                          {"n", db::to_double(rows.rows[k][0])},
                          {"CD", db::to_double(rows.rows[k][1])}});
    }
    json h = vega_lite(hist, 560, 260);
    h["mark"] = {{"type", "line"}, {"strokeWidth", 1.2}};
    h["encoding"] = {
        {"x", {{"field", "n"}, {"type", "quantitative"}, {"title", "step (time-accurate) or iteration"}}},
        {"y",
         {{"field", "CD"},
          {"type", "quantitative"},
          {"title", "C_D"},
          {"scale", {{"domain", {0, 2}}, {"clamp", true}}}}},
        {"color",
         {{"field", "point"}, {"type", "nominal"}, {"title", "run"}, {"legend", {{"labelLimit", 0}}}}}};
    sec.figures.push_back(
        {"C_D during each run", h,
         with_shared("From the impulsive start; the average is taken over the last part of each run.", split,
                     "runs")});
    if (Table grid = grid_uncertainty_table(report, keyed); !grid.rows.empty())
      sec.tables.push_back(std::move(grid));
    report.sections.push_back(std::move(sec));
  }
}

}  // namespace beamride::reports

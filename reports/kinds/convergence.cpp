// Report sections of `convergence` studies (studies/kinds/convergence/convergence.cpp): the
// grid-convergence table of Celik et al. (J. Fluids Eng. 130, 078001, 2008) per quantity and
// triplet of grids (db/grid_convergence.hpp, the same table as `beamride convergence`), and per
// quantity the value against the grid spacing h: every run (its lattice shifts), the mean per grid,
// the Richardson-extrapolated value at h = 0 and the GCI band on the finest grid; and the least-squares
// procedure of Eça & Hoekstra (J. Comput. Phys. 262, 104-130, 2014), a row per quantity and its fit
// drawn on the same figure (docs/convergence.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "db/grid_convergence.hpp"
#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

namespace {

json layer(const std::string& what, json mark, json encoding) {
  return {{"transform", json::array({{{"filter", {{"field", "what"}, {"equal", what}}}}})},
          {"mark", std::move(mark)},
          {"encoding", std::move(encoding)}};
}

Figure quantity_figure(const db::ConvergenceAnalysis& a, const std::string& unit) {
  json values = json::array();
  for (const db::GridSample& s : a.samples)
    values.push_back({{"what", "run"}, {"h", s.h}, {"value", s.value}});
  for (const db::GridLevel& l : a.levels) values.push_back({{"what", "mean"}, {"h", l.h}, {"value", l.phi}});
  std::string caption =
      "Grey: each run (its lattice shifts); blue: the mean per grid, the phi of the procedure. ";
  const db::GciResult* g = a.triplets.empty() ? nullptr : &a.triplets.front();
  // The uncertainty of the finest triplet's grids 1 and 2 (db::grid_uncertainty, the rule the other
  // kinds' reports apply to their runs): a red bar on each, and the fine grid's band phi1 +- U as a
  // shaded strip from h = 0 to h1, where the extrapolated value should fall.
  const auto bars = [&](const char* what) {
    for (int grid = 1; grid <= 2; ++grid)
      if (const auto u = db::grid_uncertainty(a, a.levels[grid - 1].cells_per_radius);
          u && u->triplet == 0 && u->u) {
        values.push_back({{"what", "band"},
                          {"h", g->h[grid - 1]},
                          {"grid", grid},
                          {"value", u->phi},
                          {"u", *u->u},
                          {"lo", u->phi - *u->u},
                          {"hi", u->phi + *u->u}});
        if (grid == 1)
          values.push_back({{"what", "strip"},
                            {"h", 0.0},
                            {"h2", g->h[0]},
                            {"lo", u->phi - *u->u},
                            {"hi", u->phi + *u->u},
                            {"band", what}});
      }
  };
  if (g && g->cls == db::ConvergenceClass::monotone && g->phi_ext && g->gci21) {
    values.push_back({{"what", "extrapolation"}, {"h", 0.0}, {"value", *g->phi_ext}});
    values.push_back({{"what", "extrapolation"}, {"h", g->h[0]}, {"value", g->phi[0]}});
    bars("GCI");
    caption +=
        "Monotone on the three finest grids: red, the Richardson extrapolation to h = 0 (observed order " +
        std::to_string(*g->p) +
        "); the bars are phi1 +- GCI21 |phi1| on the finest grid and phi2 +- GCI32 |phi2| on the middle one, "
        "the shaded strip phi1 +- GCI21 |phi1| down to h = 0.";
  } else if (g && g->cls == db::ConvergenceClass::oscillatory) {
    bars("half range");
    caption +=
        "Oscillatory on the three finest grids: no order and no extrapolation; the bars on the finest and "
        "the middle grid and the shaded strip are phi +- half the range of the three values.";
  } else if (g) {
    caption += "Class on the three finest grids: " + db::to_string(g->cls) + " (no order, no extrapolation).";
  }
  // the least-squares fit the procedure chose, from h = 0 to the coarsest grid
  const db::LeastSquaresResult& ls = a.least_squares;
  if (!ls.no_estimate) {
    const double h_max = a.levels.back().h;
    for (int k = 0; k <= 48; ++k) {
      const double h = h_max * k / 48.0;
      values.push_back({{"what", "fit"}, {"h", h}, {"value", ls.chosen.phi0 + ls.chosen.error(h)}});
    }
    caption += " Green: the least-squares fit phi0 + " + db::to_string(ls.chosen.expansion) +
               (ls.chosen.weighted ? " (weighted by 1/h)" : "") + " over every run (Eca & Hoekstra 2014), " +
               fmt::format("phi0 = {:.4g}, sigma = {:.2g}.", ls.chosen.phi0, ls.chosen.sigma);
  } else {
    caption += " Least squares: no estimate (" + *ls.no_estimate + ").";
  }
  const json x = {{"field", "h"},
                  {"type", "quantitative"},
                  {"title", "grid spacing h (m)"},
                  {"scale", {{"domainMin", 0}}}};
  const std::string title = a.quantity + (unit.empty() ? "" : " (" + unit + ")");
  const json y = {
      {"field", "value"}, {"type", "quantitative"}, {"title", title}, {"scale", {{"zero", false}}}};
  json spec = vega_lite(values, 420, 260);
  json layers = json::array(
      {layer("strip", {{"type", "rect"}, {"color", "#d62728"}, {"opacity", 0.12}},
             {{"x", x},
              {"x2", {{"field", "h2"}}},
              {"y", {{"field", "lo"}, {"type", "quantitative"}, {"title", title}}},
              {"y2", {{"field", "hi"}}}}),
       layer("run", {{"type", "point"}, {"color", "#999"}, {"opacity", 0.7}}, {{"x", x}, {"y", y}}),
       layer("mean", {{"type", "line"}, {"point", true}, {"color", "#1f77b4"}}, {{"x", x}, {"y", y}}),
       layer("fit", {{"type", "line"}, {"color", "#2ca02c"}, {"strokeDash", {2, 2}}}, {{"x", x}, {"y", y}}),
       layer("extrapolation",
             {{"type", "line"}, {"point", true}, {"color", "#d62728"}, {"strokeDash", {4, 3}}},
             {{"x", x}, {"y", y}}),
       layer("band", {{"type", "errorbar"}, {"color", "#d62728"}, {"thickness", 3}, {"ticks", true}},
             {{"x", x},
              {"y", {{"field", "lo"}, {"type", "quantitative"}, {"title", title}}},
              {"y2", {{"field", "hi"}}}})});
  // a layer without data would draw nothing and make Vega warn of an empty extent
  spec["layer"] = json::array();
  for (const json& l : layers) {
    const json& what = l.at("transform").at(0).at("filter").at("equal");
    if (std::any_of(values.begin(), values.end(), [&](const json& v) { return v.at("what") == what; }))
      spec["layer"].push_back(l);
  }
  return {(a.variant.empty() ? "" : a.variant + ": ") + a.quantity + " against the grid spacing", spec,
          caption};
}

}  // namespace

void convergence_sections(const db::ReadOnlyDatabase& db, const std::vector<StudyInfo>& studies,
                          Report& report) {
  for (const auto& s : studies) {
    Section sec;
    sec.title = s.name + ": grid convergence (GCI, Celik et al. 2008)";
    sec.paragraphs.push_back(
        "Each run is the base case (" + s.definition.value("base_kind", std::string("?")) +
        ") at one resolution and lattice shift. Per quantity and triplet of consecutive grids (finest "
        "first): the class by R = eps21/eps32 (monotone 0 < R < 1, oscillatory R < 0, divergent R >= 1), "
        "the observed order p, the extrapolated value, the relative errors e_a21 and e_ext21, the "
        "fine-grid GCI21 and GCI32 (fractions of phi, safety factor 1.25) and GCI32/(r21^p GCI21), 1 in "
        "the asymptotic range; uncertainty is GCI21 |phi1| (monotone) or half the range of the three values "
        "(oscillatory); spread1 is the half-range of the lattice shifts on the finest grid; "
        "steps_resolved is 1 when each grid step exceeds the two grids' half-ranges together, 0 when a "
        "step lies within them (the class is then the lattice's, not the grid's), NULL with one run a "
        "grid (docs/convergence.md). `beamride convergence --from-study " +
        s.name + "` prints the same table.");
    const db::ConvergenceStudy analysed = db::analyse_convergence_study(
        s.definition, declared_metrics(db, s, db::convergence_metric_names(s.definition)));
    const std::vector<db::ConvergenceAnalysis>& analyses = analysed.analyses;
    const bool any = std::any_of(analyses.begin(), analyses.end(),
                                 [](const db::ConvergenceAnalysis& a) { return !a.triplets.empty(); });
    if (!any) {
      sec.paragraphs.push_back("Fewer than three grids with complete runs: no convergence table yet (" +
                               std::to_string(analysed.complete_runs) + " complete runs).");
      report.sections.push_back(std::move(sec));
      continue;
    }
    const db::QueryResult t = db::convergence_table(analyses);
    Table table = table_from_query(t, "Grid convergence per quantity and triplet");
    table.caption =
        "h in m, cells per reference radius; e_a21, e_ext21, GCI21, GCI32 are fractions of phi; uncertainty "
        "in the quantity's unit. NULL: the class has no such value.";
    sec.tables.push_back(std::move(table));
    Table ls = table_from_query(db::least_squares_table(analyses),
                                "Least-squares uncertainty per quantity (Eca & Hoekstra 2014)");
    ls.caption =
        "Every run a point at its h (the lattice shifts of a grid are points of the same h): the fits phi0 + "
        "alpha h^p, alpha h, alpha h^2 and alpha h + alpha2 h^2, unweighted and weighted by 1/h; p_observed "
        "is the order of the alpha h^p fit of smaller sigma, which chooses the fit (0.5 <= p < 2.05: alpha "
        "h^p; above: the smaller sigma of alpha h^2 and the two-term fit; below: the smallest of the three "
        "fixed-order fits); safety factor 1.25 when 0.5 <= p < 2.05 and sigma < delta_phi (the data range "
        "over the grids' means divided by their number less one), else 3; U = Fs eps + sigma + |phi - fit| "
        "per grid, or 3 sigma/delta_phi (eps + sigma + |phi - fit|) when sigma >= delta_phi "
        "(docs/convergence.md#the-least-squares-procedure). Study field \"uncertainty\": " +
        s.definition.value("uncertainty", std::string("celik")) + " (what the reports quote).";
    sec.tables.push_back(std::move(ls));
    for (const db::ConvergenceAnalysis& a : analyses) {
      if (a.triplets.empty()) continue;
      std::string unit;
      if (s.declared)
        if (const db::Quantity* d = s.declared->find(db::Quantity::Type::number, a.quantity)) unit = d->unit;
      sec.figures.push_back(quantity_figure(a, unit));
    }
    report.sections.push_back(std::move(sec));
  }
}

}  // namespace beamride::reports

// Grid uncertainty on the reports' values (docs/convergence.md#grid-uncertainty-in-the-reports): which
// completed convergence study covers a reported run (its base case is the run's case but for the grid), and
// what db::grid_uncertainty gives the run's grid, as the tables and figures quote it.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "db/query.hpp"
#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

std::string plus_minus(double value, double u) {
  if (!std::isfinite(value) || !std::isfinite(u)) return fmt::format("{:.4g}", value);
  const double a = std::abs(value);
  const int e = a > 0 ? int(std::floor(std::log10(a))) : 0;
  const bool exponent = e < -2 || e > 4;
  const double scale = exponent ? std::pow(10.0, e) : 1.0;
  // decimals for two significant figures of U (at least two of the mantissa with an exponent)
  const int d = std::clamp(u > 0 ? 1 - int(std::floor(std::log10(u / scale))) : 2, exponent ? 2 : 0, 6);
  if (exponent) return fmt::format("{:.{}f}e{} ± {:.{}f}e{}", value / scale, d, e, u / scale, d, e);
  return fmt::format("{:.{}f} ± {:.{}f}", value, d, u, d);
}

json resolve_case_key(const std::string& kind, json key,
                      const std::function<double(const std::string&)>& number,
                      const std::function<std::string(const std::string&)>& text) {
  if (kind == "single_pulse" && key.is_object()) {
    for (const char* name : {"mass_kg", "energy_J", "inertia_exponent"})
      if (const double v = number(name); std::isfinite(v)) key[name] = v;
    if (const std::string mode = text("mode"); !mode.empty()) key["mode"] = mode;
  }
  if (kind == "aero" && key.is_object())
    if (const std::string mode = text("mode"); !mode.empty()) key["mode"] = mode;
  return key;
}

json run_case_key(const Report& report, const std::string& kind, const CompleteRun& run) {
  if (!report.case_key || report.grid_studies.empty()) return nullptr;
  const json params = json::parse(run.params(), nullptr, false);
  if (params.is_discarded()) return nullptr;
  try {
    if (const std::optional<json> key = report.case_key(kind, params))
      return resolve_case_key(
          kind, *key, [&](const std::string& m) { return run.number(m); },
          [&](const std::string& m) { return run.text(m); });
  } catch (const std::exception&) {
    // parameters this binary cannot read (another version's): no key, no uncertainty
  }
  return nullptr;
}

std::vector<std::string> covered_quantities(const Report& report, const json& key) {
  std::vector<std::string> out;
  if (key.is_null()) return out;
  for (const GridStudy& g : report.grid_studies)
    for (const auto& [variant, k] : g.keys)
      if (k == key)
        for (const db::ConvergenceAnalysis& a : g.analysis.analyses)
          if (a.variant == variant && std::find(out.begin(), out.end(), a.quantity) == out.end())
            out.push_back(a.quantity);
  return out;
}

Table grid_uncertainty_table(const Report& report, const std::vector<KeyedRun>& runs) {
  const auto num = [](double x) { return std::isnan(x) ? db::Value(nullptr) : db::Value(x); };
  Table t;
  t.title = "Grid uncertainty";
  t.columns = {"run", "quantity", "value", "U", "U %", "value +- U", "resolution", "from"};
  for (const KeyedRun& r : runs)
    for (const std::string& q : covered_quantities(report, r.key)) {
      const ValueUncertainty u = uncertainty_for(report, r.key, q, r.number("cells_per_radius"), r.number(q));
      if (!u.study || std::isnan(u.value)) continue;
      t.rows.push_back({r.label, q, num(u.value), num(u.u()),
                        num(u.has_u() && u.value != 0 ? 100 * u.u() / std::abs(u.value) : std::nan("")),
                        u.value_text(), r.resolution, u.source_text()});
    }
  t.caption =
      "From the complete convergence studies whose base case is the run's case but for its grid "
      "(docs/convergence.md#grid-uncertainty-in-the-reports): U is GCI21 |phi1| on a study's fine grid, "
      "GCI32 |phi2| on its middle grid (Celik et al., J. Fluids Eng. 130, 078001, 2008), half the range "
      "of the three values for an oscillatory triplet; the finest triplet in which the run's grid is the "
      "fine or the middle grid. A study with \"uncertainty\": \"least_squares\" gives U of the run's grid "
      "from its least-squares fits over every grid (Eca & Hoekstra, J. Comput. Phys. 262, 104-130, 2014). "
      "A run on another grid has none.";
  return t;
}

namespace {

std::string cells_list(const std::vector<double>& cells, const char* sep) {
  std::string out;
  for (double c : cells) out += (out.empty() ? "" : sep) + fmt::format("{:g}", c);
  return out;
}

}  // namespace

std::string ValueUncertainty::value_text() const {
  return has_u() ? plus_minus(value, *grid->u) : fmt::format("{:.4g}", value);
}

std::string ValueUncertainty::source_text() const {
  if (!study) return "";
  if (!grid)
    return fmt::format("no uncertainty for this grid (study {} covers {})", study->name,
                       cells_list(study->cells, "/"));
  if (grid->least_squares) {
    const std::vector<double> cells(grid->fit_cells.rbegin(), grid->fit_cells.rend());
    const std::string where = "least squares over the " + cells_list(cells, "-") + "-cell grids";
    if (!grid->u) return where + ": no estimate (" + grid->no_estimate + "), study " + study->name;
    return fmt::format("{} ({}, Fs {:g}), study {}", where, grid->fit, grid->safety_factor, study->name);
  }
  const std::vector<double> triplet = {grid->cells[2], grid->cells[1], grid->cells[0]};
  const std::string where = fmt::format("{} {}-cell triplet ({} grid{})", db::to_string(grid->cls),
                                        cells_list(triplet, "-"), grid->grid == 1 ? "fine" : "middle",
                                        grid->gci ? grid->grid == 1 ? ", GCI21" : ", GCI32" : "");
  // a triplet whose grid steps lie inside its lattice shifts' scatter: the class is the lattice's
  const std::string lattice =
      grid->steps_resolved == false ? ", grid steps within the lattice shifts' scatter" : "";
  if (!grid->u) return where + lattice + ": no uncertainty, study " + study->name;
  return where + lattice + ", study " + study->name;
}

ValueUncertainty uncertainty_for(const Report& report, const json& key, const std::string& quantity,
                                 double cells, double value) {
  ValueUncertainty out;
  out.value = value;
  if (key.is_null()) return out;  // a run without a case key: no study can cover it
  for (int named = 1; named >= 0; --named)
    for (const GridStudy& g : report.grid_studies) {
      if (g.named != bool(named)) continue;
      for (const auto& [variant, k] : g.keys) {
        if (k != key) continue;
        const db::ConvergenceAnalysis* a = g.analysis.find(variant, quantity);
        if (!a) continue;
        out.study = &g;
        out.grid = db::grid_uncertainty(*a, cells);
        return out;
      }
    }
  return out;
}

}  // namespace beamride::reports

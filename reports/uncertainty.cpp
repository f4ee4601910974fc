// Grid uncertainty on the reports' values (docs/convergence.md#grid-uncertainty-in-the-reports): which
// completed convergence study covers a reported run (its base case is the run's case but for the grid), and
// what db::grid_uncertainty gives the run's grid, as the tables and figures quote it.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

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
  return key;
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
  const std::vector<double> triplet = {grid->cells[2], grid->cells[1], grid->cells[0]};
  const std::string where = fmt::format("{} {}-cell triplet ({} grid{})", db::to_string(grid->cls),
                                        cells_list(triplet, "-"), grid->grid == 1 ? "fine" : "middle",
                                        grid->gci ? grid->grid == 1 ? ", GCI21" : ", GCI32" : "");
  if (!grid->u) return where + ": no uncertainty, study " + study->name;
  return where + ", study " + study->name;
}

ValueUncertainty uncertainty_for(const Report& report, const json& key, const std::string& quantity,
                                 double cells, double value) {
  ValueUncertainty out;
  out.value = value;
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

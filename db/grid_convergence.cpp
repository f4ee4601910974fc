#include "db/grid_convergence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>

namespace beamride::db {

std::string to_string(ConvergenceClass c) {
  switch (c) {
    case ConvergenceClass::monotone:
      return "monotone";
    case ConvergenceClass::oscillatory:
      return "oscillatory";
    case ConvergenceClass::divergent:
      return "divergent";
    case ConvergenceClass::converged:
      return "converged";
    case ConvergenceClass::degenerate:
      return "degenerate";
    case ConvergenceClass::no_order:
      return "no order";
  }
  return "?";
}

namespace {

// The observed order of a monotone triplet: Celik 2008's fixed-point iteration
// p = |ln|ε32/ε21| + q(p)| / ln r21, q(p) = ln((r21^p − 1)/(r32^p − 1)) (s = 1), from q = 0. When
// it does not settle to 1e-13 (it converges linearly for the ratios of practice, in ~30 iterations),
// the same equation without the absolute value is bisected on (1e-6, 64); nullopt when neither finds
// a positive p (two unequal ratios and a ratio of differences that no power law gives).
std::optional<double> observed_order(double r21, double r32, double ln_ratio, int& iterations) {
  const double l21 = std::log(r21);
  const auto q = [&](double p) { return std::log((std::pow(r21, p) - 1.0) / (std::pow(r32, p) - 1.0)); };
  double p = std::abs(ln_ratio) / l21;
  for (iterations = 1; iterations <= 500; ++iterations) {
    const double next = std::abs(ln_ratio + q(p)) / l21;
    if (!std::isfinite(next) || !(next > 0)) break;
    if (std::abs(next - p) <= 1e-13 * std::max(1.0, p)) return next;
    p = next;
  }
  iterations = 0;  // the bisection's answer
  const auto g = [&](double x) { return x * l21 - ln_ratio - q(x); };
  double lo = 1e-6, hi = 64.0, glo = g(lo), ghi = g(hi);
  if (!std::isfinite(glo) || !std::isfinite(ghi) || (glo > 0) == (ghi > 0)) return std::nullopt;
  for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
    const double mid = 0.5 * (lo + hi), gm = g(mid);
    if ((gm > 0) == (glo > 0))
      lo = mid, glo = gm;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

GciResult grid_convergence_index(const std::array<double, 3>& h, const std::array<double, 3>& phi) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(h[i]) || !std::isfinite(phi[i]))
      throw std::invalid_argument("grid convergence: every h and value must be finite");
  if (!(0 < h[0] && h[0] < h[1] && h[1] < h[2]))
    throw std::invalid_argument("grid convergence: the grids must satisfy 0 < h1 < h2 < h3");
  GciResult r;
  r.h = h, r.phi = phi;
  r.r21 = h[1] / h[0], r.r32 = h[2] / h[1];
  r.eps21 = phi[1] - phi[0], r.eps32 = phi[2] - phi[1];
  r.R = r.eps32 != 0 ? r.eps21 / r.eps32 : std::numeric_limits<double>::quiet_NaN();
  if (phi[0] != 0) r.e_a21 = std::abs((phi[0] - phi[1]) / phi[0]);
  const double scale = std::max({std::abs(phi[0]), std::abs(phi[1]), std::abs(phi[2])});
  const double zero = 64 * std::numeric_limits<double>::epsilon() * scale;
  const bool z21 = std::abs(r.eps21) <= zero, z32 = std::abs(r.eps32) <= zero;
  if (z21 && z32) {
    r.cls = ConvergenceClass::converged;
    return r;
  }
  if (z21 || z32) {
    r.cls = ConvergenceClass::degenerate;
    return r;
  }
  if (r.R < 0) {
    r.cls = ConvergenceClass::oscillatory;
    r.oscillation_half_range =
        0.5 * (*std::max_element(phi.begin(), phi.end()) - *std::min_element(phi.begin(), phi.end()));
    return r;
  }
  if (r.R >= 1) {
    r.cls = ConvergenceClass::divergent;
    return r;
  }
  r.p = observed_order(r.r21, r.r32, std::log(std::abs(r.eps32 / r.eps21)), r.iterations);
  if (!r.p) {
    r.cls = ConvergenceClass::no_order;
    return r;
  }
  r.cls = ConvergenceClass::monotone;
  const double rp21 = std::pow(r.r21, *r.p), rp32 = std::pow(r.r32, *r.p);
  r.phi_ext = (rp21 * phi[0] - phi[1]) / (rp21 - 1);
  if (*r.phi_ext != 0) r.e_ext21 = std::abs((*r.phi_ext - phi[0]) / *r.phi_ext);
  if (r.e_a21) r.gci21 = 1.25 * *r.e_a21 / (rp21 - 1);
  if (phi[1] != 0) r.gci32 = 1.25 * std::abs((phi[1] - phi[2]) / phi[1]) / (rp32 - 1);
  if (r.gci21 && r.gci32 && *r.gci21 > 0) r.asymptotic_ratio = *r.gci32 / (rp21 * *r.gci21);
  return r;
}

ConvergenceAnalysis analyse_convergence(std::string variant, std::string quantity,
                                        const std::vector<GridSample>& samples) {
  ConvergenceAnalysis a;
  a.variant = std::move(variant), a.quantity = std::move(quantity);
  a.samples = samples;
  std::vector<GridSample> s = samples;
  std::sort(s.begin(), s.end(), [](const GridSample& x, const GridSample& y) { return x.h < y.h; });
  for (std::size_t i = 0; i < s.size();) {
    std::size_t j = i;
    double sum = 0, lo = s[i].value, hi = s[i].value;
    while (j < s.size() && std::abs(s[j].h - s[i].h) <= 1e-12 * s[i].h) {
      sum += s[j].value, lo = std::min(lo, s[j].value), hi = std::max(hi, s[j].value);
      ++j;
    }
    const int n = int(j - i);
    a.levels.push_back({s[i].h, s[i].cells_per_radius, sum / n, 0.5 * (hi - lo), n});
    i = j;
  }
  for (std::size_t k = 0; k + 2 < a.levels.size(); ++k)
    a.triplets.push_back(grid_convergence_index({a.levels[k].h, a.levels[k + 1].h, a.levels[k + 2].h},
                                                {a.levels[k].phi, a.levels[k + 1].phi, a.levels[k + 2].phi}));
  return a;
}

std::vector<std::string> convergence_quantities(const nlohmann::json& definition,
                                                const std::string& variant) {
  for (const nlohmann::json& v : definition.value("variants", nlohmann::json::array()))
    if (v.value("name", "") == variant && v.contains("quantities"))
      return v.at("quantities").get<std::vector<std::string>>();
  return definition.value("quantities", std::vector<std::string>{});
}

std::vector<std::string> convergence_metric_names(const nlohmann::json& definition) {
  std::vector<std::string> names = {"h_m", "cells_per_radius"};
  std::vector<std::string> variants = {""};
  for (const nlohmann::json& v : definition.value("variants", nlohmann::json::array()))
    variants.push_back(v.value("name", ""));
  for (const std::string& v : variants)
    for (const std::string& q : convergence_quantities(definition, v))
      if (std::find(names.begin(), names.end(), q) == names.end()) names.push_back(q);
  return names;
}

std::size_t ConvergenceStudy::grids() const {
  std::size_t n = SIZE_MAX;
  for (const ConvergenceAnalysis& a : analyses) n = std::min(n, a.levels.size());
  return analyses.empty() ? 0 : n;
}

const ConvergenceAnalysis* ConvergenceStudy::find(const std::string& variant,
                                                  const std::string& quantity) const {
  for (const ConvergenceAnalysis& a : analyses)
    if (a.variant == variant && a.quantity == quantity) return &a;
  return nullptr;
}

ConvergenceStudy analyse_convergence_study(const nlohmann::json& definition, const QueryResult& columns) {
  const auto column = [&](const std::string& name) {
    const auto it = std::find(columns.columns.begin(), columns.columns.end(), name);
    if (it == columns.columns.end())
      throw std::invalid_argument("grid convergence: no column '" + name + "' in the study's metrics");
    return std::size_t(it - columns.columns.begin());
  };
  const std::size_t variant_col = column("variant"), h_col = column("h_m"),
                    cells_col = column("cells_per_radius");
  ConvergenceStudy out;
  std::vector<std::pair<std::string, std::string>> order;  // (variant, quantity) as first seen
  std::map<std::pair<std::string, std::string>, std::vector<GridSample>> samples;
  for (const auto& r : columns.rows) {
    const double h = to_double(r[h_col]), cells = to_double(r[cells_col]);
    if (!(h > 0)) continue;
    ++out.complete_runs;
    const std::string variant = to_text(r[variant_col]);
    for (const std::string& q : convergence_quantities(definition, variant)) {
      const Value& v = r[column(q)];
      if (!std::holds_alternative<double>(v) && !std::holds_alternative<std::int64_t>(v)) continue;
      const double x = to_double(v);
      if (std::isnan(x)) continue;
      auto& list = samples[{variant, q}];
      if (list.empty()) order.emplace_back(variant, q);
      list.push_back({h, cells, x});
    }
  }
  for (const auto& key : order)
    out.analyses.push_back(analyse_convergence(key.first, key.second, samples[key]));
  return out;
}

std::optional<GridUncertainty> grid_uncertainty(const ConvergenceAnalysis& a, double cells_per_radius) {
  const auto same = [&](double c) { return std::abs(c - cells_per_radius) <= 1e-9 * cells_per_radius; };
  for (std::size_t k = 0; k < a.triplets.size(); ++k)
    for (int grid = 1; grid <= 2; ++grid) {
      if (!same(a.levels[k + grid - 1].cells_per_radius)) continue;
      const GciResult& g = a.triplets[k];
      GridUncertainty u;
      u.triplet = k, u.grid = grid, u.cls = g.cls;
      u.cells = {a.levels[k].cells_per_radius, a.levels[k + 1].cells_per_radius,
                 a.levels[k + 2].cells_per_radius};
      u.phi = g.phi[grid - 1];
      if (g.cls == ConvergenceClass::monotone) {
        u.gci = grid == 1 ? g.gci21 : g.gci32;
        if (u.gci) u.u = *u.gci * std::abs(u.phi);
      } else if (g.cls == ConvergenceClass::oscillatory) {
        u.u = g.oscillation_half_range;
      } else if (g.cls == ConvergenceClass::converged) {
        u.u = 0.0;
      }
      return u;
    }
  return std::nullopt;
}

QueryResult convergence_table(const std::vector<ConvergenceAnalysis>& analyses) {
  QueryResult t;
  t.columns = {"variant",     "quantity",  "triplet", "h1_m",    "h2_m",  "h3_m",    "cells1",
               "cells2",      "cells3",    "phi1",    "phi2",    "phi3",  "spread1", "class",
               "p",           "phi_ext",   "e_a21",   "e_ext21", "gci21", "gci32",   "asymptotic_ratio",
               "uncertainty", "iterations"};
  const auto opt = [](const std::optional<double>& v) -> Value {
    if (v) return *v;
    return nullptr;
  };
  for (const ConvergenceAnalysis& a : analyses)
    for (std::size_t k = 0; k < a.triplets.size(); ++k) {
      const GciResult& g = a.triplets[k];
      std::optional<double> u;
      if (g.cls == ConvergenceClass::monotone && g.gci21) u = *g.gci21 * std::abs(g.phi[0]);
      if (g.cls == ConvergenceClass::oscillatory) u = g.oscillation_half_range;
      if (g.cls == ConvergenceClass::converged) u = 0.0;
      t.rows.push_back({a.variant,
                        a.quantity,
                        std::int64_t(k + 1),
                        g.h[0],
                        g.h[1],
                        g.h[2],
                        a.levels[k].cells_per_radius,
                        a.levels[k + 1].cells_per_radius,
                        a.levels[k + 2].cells_per_radius,
                        g.phi[0],
                        g.phi[1],
                        g.phi[2],
                        a.levels[k].spread,
                        to_string(g.cls),
                        opt(g.p),
                        opt(g.phi_ext),
                        opt(g.e_a21),
                        opt(g.e_ext21),
                        opt(g.gci21),
                        opt(g.gci32),
                        opt(g.asymptotic_ratio),
                        opt(u),
                        g.p ? Value(std::int64_t(g.iterations)) : Value(nullptr)});
    }
  return t;
}

}  // namespace beamride::db

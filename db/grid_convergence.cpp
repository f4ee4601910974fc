#include "db/grid_convergence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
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

std::vector<GridLevel> grid_levels(const std::vector<GridSample>& samples) {
  for (const GridSample& x : samples)
    if (!std::isfinite(x.h) || !(x.h > 0) || !std::isfinite(x.value))
      throw std::invalid_argument(
          "grid convergence: every h must be finite and positive, every value finite");
  std::vector<GridSample> s = samples;
  std::sort(s.begin(), s.end(), [](const GridSample& x, const GridSample& y) { return x.h < y.h; });
  std::vector<GridLevel> levels;
  for (std::size_t i = 0; i < s.size();) {
    std::size_t j = i;
    double sum = 0, lo = s[i].value, hi = s[i].value;
    while (j < s.size() && std::abs(s[j].h - s[i].h) <= 1e-12 * s[i].h) {
      sum += s[j].value, lo = std::min(lo, s[j].value), hi = std::max(hi, s[j].value);
      ++j;
    }
    const int n = int(j - i);
    levels.push_back({s[i].h, s[i].cells_per_radius, sum / n, 0.5 * (hi - lo), n});
    i = j;
  }
  return levels;
}

std::string to_string(ErrorExpansion e) {
  switch (e) {
    case ErrorExpansion::free_order:
      return "alpha h^p";
    case ErrorExpansion::first_order:
      return "alpha h";
    case ErrorExpansion::second_order:
      return "alpha h^2";
    case ErrorExpansion::first_and_second:
      return "alpha h + alpha2 h^2";
  }
  return "?";
}

double ExpansionFit::error(double h) const {
  switch (expansion) {
    case ErrorExpansion::free_order:
    case ErrorExpansion::first_order:
    case ErrorExpansion::second_order:
      return alpha * std::pow(h, p);
    case ErrorExpansion::first_and_second:
      return alpha * h + alpha2 * h * h;
  }
  return 0;
}

const LeastSquaresGrid* LeastSquaresResult::find(double cells_per_radius) const {
  for (const LeastSquaresGrid& g : levels)
    if (std::abs(g.cells_per_radius - cells_per_radius) <= 1e-9 * cells_per_radius) return &g;
  return nullptr;
}

namespace {

// The data of the fits: x = h/h_max (so that the powers of h stay of order one whatever the unit),
// the values, and the weights (summing to 1).
struct FitData {
  std::vector<double> x, y, w;
  double h_max = 1;
};

// Weighted linear least squares y ≈ Σ_j c_j f_j(x) by the normal equations (at most three
// functions, every one of order one on x in (0, 1]: well conditioned enough), Gaussian elimination
// with partial pivoting. Returns the coefficients and the weighted sum of squared residuals; nullopt
// when the system is singular (fewer distinct x than functions).
struct LinearFit {
  std::vector<double> c;
  double ssr = 0;  // Σ w r²
};
std::optional<LinearFit> linear_fit(const FitData& d, const std::vector<std::vector<double>>& columns) {
  const std::size_t m = columns.size(), n = d.y.size();
  std::vector<std::vector<double>> a(m, std::vector<double>(m + 1, 0.0));
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t j = 0; j < m; ++j)
      for (std::size_t k = 0; k < n; ++k) a[i][j] += d.w[k] * columns[i][k] * columns[j][k];
    for (std::size_t k = 0; k < n; ++k) a[i][m] += d.w[k] * columns[i][k] * d.y[k];
  }
  double scale = 0;
  for (std::size_t i = 0; i < m; ++i) scale = std::max(scale, std::abs(a[i][i]));
  for (std::size_t col = 0; col < m; ++col) {
    std::size_t piv = col;
    for (std::size_t r = col + 1; r < m; ++r)
      if (std::abs(a[r][col]) > std::abs(a[piv][col])) piv = r;
    if (!(std::abs(a[piv][col]) > 1e-13 * scale)) return std::nullopt;
    std::swap(a[col], a[piv]);
    for (std::size_t r = col + 1; r < m; ++r) {
      const double f = a[r][col] / a[col][col];
      for (std::size_t j = col; j <= m; ++j) a[r][j] -= f * a[col][j];
    }
  }
  LinearFit out;
  out.c.assign(m, 0.0);
  for (std::size_t i = m; i-- > 0;) {
    double v = a[i][m];
    for (std::size_t j = i + 1; j < m; ++j) v -= a[i][j] * out.c[j];
    out.c[i] = v / a[i][i];
  }
  for (std::size_t k = 0; k < n; ++k) {
    double f = 0;
    for (std::size_t j = 0; j < m; ++j) f += out.c[j] * columns[j][k];
    out.ssr += d.w[k] * (d.y[k] - f) * (d.y[k] - f);
  }
  return out;
}

std::vector<double> powers(const std::vector<double>& x, double p) {
  std::vector<double> out;
  for (double v : x) out.push_back(std::pow(v, p));
  return out;
}

// σ = sqrt(Σ n w r² / (n − m)), m fitted constants.
double fit_sigma(const FitData& d, double ssr, std::size_t m) {
  const double n = double(d.y.size());
  return std::sqrt(std::max(0.0, n * ssr / (n - double(m))));
}

// δ_RE: for a given p the fit is linear in (φ0, a); p minimises the sum of squares S(p). S is scanned
// on 321 orders log-spaced over [1/20, 16], then the stationary point dS/dp = 0 next to the smallest
// S is bisected (to the last bits: for data that follow a power law exactly S has a double zero there,
// which its derivative turns into a simple one, so p comes back to round-off; a minimum of S itself
// would give p to the square root of round-off only). An order at the end of the scan is reported as
// that end (both ends are outside 0.5 <= p < 2.05, where the procedure does not take δ_RE).
constexpr double p_lo = 0.05, p_hi = 16.0;
std::optional<ExpansionFit> free_order_fit(const FitData& d, bool weighted) {
  constexpr int scan = 321;
  const auto ssr = [&](double p) -> double {
    const auto f = linear_fit(d, {std::vector<double>(d.x.size(), 1.0), powers(d.x, p)});
    return f ? f->ssr : std::numeric_limits<double>::infinity();
  };
  // dS/dp up to a positive factor: −a Σ w r x^p ln x (S is the minimum over φ0, a at fixed p)
  const auto slope = [&](double p) {
    const std::vector<double> xp = powers(d.x, p);
    const auto f = linear_fit(d, {std::vector<double>(d.x.size(), 1.0), xp});
    if (!f) return std::numeric_limits<double>::quiet_NaN();
    double g = 0;
    for (std::size_t k = 0; k < d.x.size(); ++k)
      g -= f->c[1] * d.w[k] * (d.y[k] - f->c[0] - f->c[1] * xp[k]) * xp[k] * std::log(d.x[k]);
    return g;
  };
  std::vector<double> ps(scan);
  int best = -1;
  double best_s = std::numeric_limits<double>::infinity();
  for (int k = 0; k < scan; ++k) {
    ps[k] = p_lo * std::pow(p_hi / p_lo, double(k) / (scan - 1));
    const double v = ssr(ps[k]);
    if (v < best_s) best_s = v, best = k;
  }
  if (best < 0) return std::nullopt;
  double p = ps[best];
  if (best > 0 && best < scan - 1) {
    // S(p_{k-1}) >= S(p_k) <= S(p_{k+1}): the slope is <= 0 at the left end and >= 0 at the right
    double lo = ps[best - 1], hi = ps[best + 1];
    double glo = slope(lo);
    if (slope(hi) >= 0 && glo <= 0) {
      for (int it = 0; it < 200 && hi - lo > 4 * std::numeric_limits<double>::epsilon() * hi; ++it) {
        const double mid = 0.5 * (lo + hi), gm = slope(mid);
        if (!std::isfinite(gm)) break;
        if (gm <= 0)
          lo = mid, glo = gm;
        else
          hi = mid;
      }
      p = 0.5 * (lo + hi);
    }
  }
  const auto f = linear_fit(d, {std::vector<double>(d.x.size(), 1.0), powers(d.x, p)});
  if (!f) return std::nullopt;
  ExpansionFit e;
  e.expansion = ErrorExpansion::free_order, e.weighted = weighted;
  e.phi0 = f->c[0], e.alpha = f->c[1] / std::pow(d.h_max, p), e.p = p;
  e.sigma = fit_sigma(d, f->ssr, 3);
  return e;
}

// δ_1, δ_2, δ_12: linear in their constants.
std::optional<ExpansionFit> fixed_order_fit(const FitData& d, ErrorExpansion expansion, bool weighted) {
  std::vector<std::vector<double>> columns = {std::vector<double>(d.x.size(), 1.0)};
  if (expansion != ErrorExpansion::second_order) columns.push_back(d.x);
  if (expansion != ErrorExpansion::first_order) columns.push_back(powers(d.x, 2.0));
  const auto f = linear_fit(d, columns);
  if (!f) return std::nullopt;
  ExpansionFit e;
  e.expansion = expansion, e.weighted = weighted;
  e.phi0 = f->c[0];
  switch (expansion) {
    case ErrorExpansion::first_order:
      e.p = 1, e.alpha = f->c[1] / d.h_max;
      break;
    case ErrorExpansion::second_order:
      e.p = 2, e.alpha = f->c[1] / (d.h_max * d.h_max);
      break;
    default:
      e.alpha = f->c[1] / d.h_max, e.alpha2 = f->c[2] / (d.h_max * d.h_max);
  }
  e.sigma = fit_sigma(d, f->ssr, columns.size());
  return e;
}

}  // namespace

LeastSquaresResult least_squares_uncertainty(const std::vector<GridSample>& samples) {
  const std::vector<GridLevel> levels = grid_levels(samples);
  LeastSquaresResult r;
  r.grids = levels.size(), r.samples = samples.size();
  if (levels.size() < 4) {
    r.no_estimate = "fewer than four grids (" + std::to_string(levels.size()) + ")";
    return r;
  }
  double lo = levels[0].phi, hi = levels[0].phi;
  for (const GridLevel& l : levels) lo = std::min(lo, l.phi), hi = std::max(hi, l.phi);
  r.data_range = (hi - lo) / double(levels.size() - 1);
  if (!(r.data_range > 64 * std::numeric_limits<double>::epsilon() * std::max(std::abs(lo), std::abs(hi)))) {
    r.no_estimate = "every grid gives the same value (data range 0): nothing to fit";
    return r;
  }
  // every sample a data point at its h; weights 1/n or (1/h)/Σ(1/h) over the samples
  FitData unweighted, weighted;
  unweighted.h_max = weighted.h_max = levels.back().h;
  double inverse_h = 0;
  for (const GridSample& s : samples) inverse_h += 1 / s.h;
  for (const GridSample& s : samples) {
    for (FitData* d : {&unweighted, &weighted})
      d->x.push_back(s.h / levels.back().h), d->y.push_back(s.value);
    unweighted.w.push_back(1.0 / double(samples.size()));
    weighted.w.push_back((1 / s.h) / inverse_h);
  }
  for (const ErrorExpansion e : {ErrorExpansion::free_order, ErrorExpansion::first_order,
                                 ErrorExpansion::second_order, ErrorExpansion::first_and_second})
    for (const bool w : {false, true}) {
      const FitData& d = w ? weighted : unweighted;
      const auto f = e == ErrorExpansion::free_order ? free_order_fit(d, w) : fixed_order_fit(d, e, w);
      if (f) r.fits.push_back(*f);
    }
  // of the given expansions, the fit (either weighting) with the smallest σ; the unweighted on a tie
  const auto best = [&](std::initializer_list<ErrorExpansion> among) -> const ExpansionFit* {
    const ExpansionFit* b = nullptr;
    for (const ExpansionFit& f : r.fits)
      if (std::find(among.begin(), among.end(), f.expansion) != among.end() && (!b || f.sigma < b->sigma))
        b = &f;
    return b;
  };
  const ExpansionFit* order = best({ErrorExpansion::free_order});
  if (!order) {
    r.no_estimate = "no fit of alpha h^p (the grids' spacings do not determine one)";
    return r;
  }
  r.order_fit = *order;
  const double p = order->p;
  const bool in_range = p >= 0.5 && p < 2.05;
  const ExpansionFit* chosen = nullptr;
  if (in_range) {
    chosen = order;
    r.choice = "0.5 <= p < 2.05: alpha h^p";
  } else if (p >= 2.05) {
    chosen = best({ErrorExpansion::second_order, ErrorExpansion::first_and_second});
    r.choice = "p >= 2.05: the smaller sigma of alpha h^2 and alpha h + alpha2 h^2";
  } else {
    chosen =
        best({ErrorExpansion::first_order, ErrorExpansion::second_order, ErrorExpansion::first_and_second});
    r.choice = "p < 0.5: the smallest sigma of alpha h, alpha h^2 and alpha h + alpha2 h^2";
  }
  if (p <= p_lo || p >= p_hi) r.choice += " (p at the end of the orders scanned, 0.05 to 16)";
  if (!chosen) {
    r.no_estimate = "no fit of the fixed-order expansions (the grids' spacings do not determine one)";
    return r;
  }
  r.chosen = *chosen;
  r.scattered = !(chosen->sigma < r.data_range);
  r.safety_factor = in_range && !r.scattered ? 1.25 : 3.0;
  for (const GridLevel& l : levels) {
    LeastSquaresGrid g;
    g.h = l.h, g.cells_per_radius = l.cells_per_radius, g.phi = l.phi, g.samples = l.samples;
    g.error = std::abs(chosen->error(l.h));
    g.fit = chosen->phi0 + chosen->error(l.h);
    const double sum = g.error + chosen->sigma + std::abs(l.phi - g.fit);
    g.u = r.scattered ? 3 * chosen->sigma / r.data_range * sum
                      : r.safety_factor * g.error + chosen->sigma + std::abs(l.phi - g.fit);
    if (l.phi != 0) g.u_fraction = g.u / std::abs(l.phi);
    r.levels.push_back(g);
  }
  return r;
}

UncertaintyMethod convergence_uncertainty_method(const nlohmann::json& definition) {
  return definition.value("uncertainty", std::string("celik")) == "least_squares"
             ? UncertaintyMethod::least_squares
             : UncertaintyMethod::celik;
}

ConvergenceAnalysis analyse_convergence(std::string variant, std::string quantity,
                                        const std::vector<GridSample>& samples) {
  ConvergenceAnalysis a;
  a.variant = std::move(variant), a.quantity = std::move(quantity);
  a.samples = samples;
  a.levels = grid_levels(samples);
  a.least_squares = least_squares_uncertainty(samples);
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
      if (!std::isfinite(x)) continue;  // no sample (grid_levels refuses what is not finite)
      auto& list = samples[{variant, q}];
      if (list.empty()) order.emplace_back(variant, q);
      list.push_back({h, cells, x});
    }
  }
  const UncertaintyMethod method = convergence_uncertainty_method(definition);
  for (const auto& key : order) {
    out.analyses.push_back(analyse_convergence(key.first, key.second, samples[key]));
    out.analyses.back().method = method;
  }
  return out;
}

std::optional<bool> steps_resolved(const ConvergenceAnalysis& a, std::size_t triplet) {
  if (triplet + 2 >= a.levels.size()) throw std::invalid_argument("steps_resolved: no such triplet");
  const GridLevel* g = &a.levels[triplet];
  for (int i = 0; i < 3; ++i)
    if (g[i].samples < 2) return std::nullopt;
  for (int i = 0; i < 2; ++i)
    if (!(std::abs(g[i].phi - g[i + 1].phi) > g[i].spread + g[i + 1].spread)) return false;
  return true;
}

std::optional<GridUncertainty> grid_uncertainty(const ConvergenceAnalysis& a, double cells_per_radius) {
  const auto same = [&](double c) { return std::abs(c - cells_per_radius) <= 1e-9 * cells_per_radius; };
  if (a.method == UncertaintyMethod::least_squares) {
    const auto level = std::find_if(a.levels.begin(), a.levels.end(),
                                    [&](const GridLevel& l) { return same(l.cells_per_radius); });
    if (level == a.levels.end()) return std::nullopt;
    const LeastSquaresResult& ls = a.least_squares;
    GridUncertainty u;
    u.least_squares = true;
    u.phi = level->phi;
    for (const GridLevel& l : a.levels) u.fit_cells.push_back(l.cells_per_radius);
    if (ls.no_estimate) {
      u.no_estimate = *ls.no_estimate;
      return u;
    }
    u.fit = to_string(ls.chosen.expansion) + (ls.chosen.weighted ? ", weighted" : "");
    u.safety_factor = ls.safety_factor;
    if (const LeastSquaresGrid* g = ls.find(cells_per_radius)) u.u = g->u;
    return u;
  }
  for (std::size_t k = 0; k < a.triplets.size(); ++k)
    for (int grid = 1; grid <= 2; ++grid) {
      if (!same(a.levels[k + grid - 1].cells_per_radius)) continue;
      const GciResult& g = a.triplets[k];
      GridUncertainty u;
      u.triplet = k, u.grid = grid, u.cls = g.cls;
      u.steps_resolved = steps_resolved(a, k);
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
  t.columns = {"variant",          "quantity",    "triplet",   "h1_m",  "h2_m",    "h3_m",    "cells1",
               "cells2",           "cells3",      "phi1",      "phi2",  "phi3",    "spread1", "class",
               "steps_resolved",   "p",           "phi_ext",   "e_a21", "e_ext21", "gci21",   "gci32",
               "asymptotic_ratio", "uncertainty", "iterations"};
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
      const std::optional<bool> resolved = steps_resolved(a, k);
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
                        resolved ? Value(std::int64_t(*resolved)) : Value(nullptr),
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

namespace {

// printf's %.<digits>g (the library has no formatting dependency)
std::string general(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace

QueryResult least_squares_table(const std::vector<ConvergenceAnalysis>& analyses) {
  QueryResult t;
  t.columns = {"variant",       "quantity", "grids",  "samples",     "cells",     "fit",    "weights",
               "p_observed",    "p",        "phi0",   "alpha",       "alpha2",    "sigma",  "delta_phi",
               "safety_factor", "phi_fine", "u_fine", "u_fine_frac", "u_by_grid", "choice", "no_estimate"};
  for (const ConvergenceAnalysis& a : analyses) {
    const LeastSquaresResult& ls = a.least_squares;
    std::string cells;
    for (std::size_t k = a.levels.size(); k-- > 0;)
      cells += (cells.empty() ? "" : "-") + general(a.levels[k].cells_per_radius, 6);
    std::vector<Value> row = {a.variant, a.quantity, std::int64_t(ls.grids), std::int64_t(ls.samples), cells};
    if (ls.no_estimate) {
      row.resize(t.columns.size(), nullptr);
      row.back() = *ls.no_estimate;
      t.rows.push_back(std::move(row));
      continue;
    }
    const ExpansionFit& f = ls.chosen;
    const LeastSquaresGrid& fine = ls.levels.front();
    std::string by_grid;
    for (const LeastSquaresGrid& g : ls.levels)
      by_grid += (by_grid.empty() ? "" : "; ") + general(g.cells_per_radius, 6) + ": " + general(g.u, 3) +
                 (g.u_fraction ? " (" + general(100 * *g.u_fraction, 2) + "%)" : "");
    const auto opt = [](const std::optional<double>& v) -> Value {
      if (v) return *v;
      return nullptr;
    };
    row.insert(row.end(),
               {to_string(f.expansion), f.weighted ? "1/h" : "equal", ls.order_fit.p,
                f.expansion == ErrorExpansion::first_and_second ? Value(nullptr) : Value(f.p), f.phi0,
                f.alpha, f.expansion == ErrorExpansion::first_and_second ? Value(f.alpha2) : Value(nullptr),
                f.sigma, ls.data_range, ls.safety_factor, fine.phi, fine.u, opt(fine.u_fraction), by_grid,
                ls.choice, nullptr});
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace beamride::db

#include "optimizers/evaluator.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace beamride::opt {

void check_problem(const Problem& p) {
  if (p.dimension == 0) throw std::invalid_argument("problem: dimension must be > 0");
  if (!p.evaluate) throw std::invalid_argument("problem: evaluate is not set");
  for (const auto* b : {&p.lower, &p.upper}) {
    if (!b->empty() && b->size() != p.dimension)
      throw std::invalid_argument("problem: bounds must be empty or have " + std::to_string(p.dimension) +
                                  " components, found " + std::to_string(b->size()));
  }
  for (std::size_t i = 0; i < p.lower.size(); ++i)
    if (std::isnan(p.lower[i]))
      throw std::invalid_argument("problem: lower bound " + std::to_string(i) + " is NaN");
  for (std::size_t i = 0; i < p.upper.size(); ++i)
    if (std::isnan(p.upper[i]))
      throw std::invalid_argument("problem: upper bound " + std::to_string(i) + " is NaN");
  if (p.equality_count > p.constraint_count)
    throw std::invalid_argument("problem: equality_count exceeds constraint_count");
  if (!p.lower.empty() && !p.upper.empty())
    for (std::size_t i = 0; i < p.dimension; ++i)
      if (p.lower[i] > p.upper[i])
        throw std::invalid_argument("problem: lower bound " + std::to_string(i) + " exceeds the upper bound");
}

Vector clamp_start(const Problem& p, const Vector& start) {
  if (!start.empty() && start.size() != p.dimension)
    throw std::invalid_argument("start has " + std::to_string(start.size()) + " components, the problem " +
                                std::to_string(p.dimension));
  Vector x(p.dimension);
  for (std::size_t i = 0; i < p.dimension; ++i) {
    const double lo = p.lower.empty() ? -INFINITY : p.lower[i];
    const double hi = p.upper.empty() ? INFINITY : p.upper[i];
    double v;
    if (!start.empty())
      v = start[i];
    else if (std::isfinite(lo) && std::isfinite(hi))
      v = 0.5 * (lo + hi);
    else if (std::isfinite(lo))
      v = std::max(lo, 0.0);
    else if (std::isfinite(hi))
      v = std::min(hi, 0.0);
    else
      v = 0.0;
    x[i] = std::clamp(v, lo, hi);
  }
  return x;
}

double constraint_violation(const Evaluation& e, std::size_t equality_count) {
  double v = 0.0;
  const std::size_t m = e.constraints.size();
  const std::size_t first_eq = m >= equality_count ? m - equality_count : 0;
  for (std::size_t j = 0; j < m; ++j)
    v = std::max(v, j < first_eq ? e.constraints[j] : std::abs(e.constraints[j]));
  return v;
}

double constraint_violation(const Problem& p, const Evaluation& e) {
  const double v = constraint_violation(e, p.equality_count);
  return v <= p.constraint_tol ? 0.0 : v;
}

Evaluator::Evaluator(const Problem& problem, const Budget& budget, const EvaluationCallback& callback)
    : problem_(problem), budget_(budget), callback_(callback), start_(std::chrono::steady_clock::now()) {}

namespace {

// The checks every evaluation passes, whoever computed it: NaN or infinite objective, wrong number
// of constraints, a non-finite constraint make it a failed evaluation with its reason.
void check_evaluation(Evaluation& e, std::size_t constraint_count) {
  if (e.status == EvalStatus::ok) {
    if (std::isnan(e.f)) {
      e.status = EvalStatus::failed;
      e.message = "objective is NaN";
    } else if (std::isinf(e.f)) {
      e.status = EvalStatus::failed;
      e.message = "objective is infinite";
    } else if (e.constraints.size() != constraint_count) {
      e.status = EvalStatus::failed;
      e.message = "expected " + std::to_string(constraint_count) + " constraint values, got " +
                  std::to_string(e.constraints.size());
    } else {
      for (std::size_t j = 0; j < e.constraints.size(); ++j)
        if (!std::isfinite(e.constraints[j])) {
          e.status = EvalStatus::failed;
          e.message = "constraint " + std::to_string(j) + " is not finite";
          break;
        }
    }
  }
  if (e.status == EvalStatus::failed && e.message.empty()) e.message = "evaluation failed";
}

Evaluation failed_with(std::string message) {
  Evaluation e;
  e.f = std::numeric_limits<double>::quiet_NaN();
  e.status = EvalStatus::failed;
  e.message = std::move(message);
  return e;
}

}  // namespace

EvaluationRecord Evaluator::compute(const Vector& x) const {
  EvaluationRecord rec;
  rec.x = x;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    rec.eval = problem_.evaluate(x);
  } catch (const std::exception& e) {
    rec.eval = failed_with(std::string("exception: ") + e.what());
  } catch (...) {
    rec.eval = failed_with("exception of unknown type");
  }
  rec.wall_s = rec.eval.wall_s >= 0
                   ? rec.eval.wall_s
                   : std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  check_evaluation(rec.eval, problem_.constraint_count);
  return rec;
}

std::vector<EvaluationRecord> Evaluator::evaluate_batch(const std::vector<Vector>& points,
                                                        std::size_t threads) {
  std::vector<Vector> xs = points;
  if (xs.size() > remaining()) xs.resize(remaining());
  std::vector<EvaluationRecord> out(xs.size());
  if (xs.empty()) return out;
  if (problem_.evaluate_batch) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Evaluation> evals = problem_.evaluate_batch(xs);
    const double share = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                         static_cast<double>(xs.size());
    if (evals.size() != xs.size())
      throw std::runtime_error("evaluate_batch returned " + std::to_string(evals.size()) +
                               " evaluations for " + std::to_string(xs.size()) + " points");
    for (std::size_t k = 0; k < xs.size(); ++k) {
      out[k].x = xs[k];
      out[k].eval = std::move(evals[k]);
      out[k].wall_s = out[k].eval.wall_s >= 0 ? out[k].eval.wall_s : share;
      check_evaluation(out[k].eval, problem_.constraint_count);
    }
  } else {
    const int n = static_cast<int>(xs.size());
    const int t = threads == 0 ? omp_get_max_threads() : static_cast<int>(threads);
    if (problem_.thread_safe && t > 1 && n > 1) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::min(t, n))
      for (int i = 0; i < n; ++i) out[i] = compute(xs[i]);
    } else {
      for (int i = 0; i < n; ++i) out[i] = compute(xs[i]);
    }
  }
  for (auto& r : out) record(r);
  return out;
}

void Evaluator::record(EvaluationRecord& rec) {
  rec.seq = count_++;
  if (rec.eval.status == EvalStatus::failed)
    ++failures_;
  else if (constraint_violation(problem_, rec.eval) == 0.0 && rec.eval.f < best_f_) {
    best_f_ = rec.eval.f;
    best_x_ = rec.x;
    has_best_ = true;
  }
  if (callback_) callback_(rec);
}

EvaluationRecord Evaluator::evaluate(const Vector& x) {
  EvaluationRecord rec = compute(x);
  record(rec);
  return rec;
}

double Evaluator::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::uint64_t Evaluator::remaining() const {
  if (budget_.max_evaluations == 0) return UINT64_MAX;
  return budget_.max_evaluations > count_ ? budget_.max_evaluations - count_ : 0;
}

double default_fd_step(FiniteDifference method) {
  const double eps = std::numeric_limits<double>::epsilon();
  return method == FiniteDifference::forward ? std::sqrt(eps) : std::cbrt(eps);
}

bool finite_difference(Evaluator& ev, const Vector& x, const Evaluation& fx, FiniteDifference method,
                       double step, Vector& grad_f, std::vector<Vector>* grad_g) {
  const Problem& p = ev.problem();
  const std::size_t n = x.size(), m = fx.constraints.size();
  if (step <= 0) step = default_fd_step(method);
  grad_f.assign(n, 0.0);
  if (grad_g) grad_g->assign(m, Vector(n, 0.0));
  // Every difference point first, then one batch: the points are independent (parallel when the
  // problem evaluates batches) and recorded in this order (i ascending, +h before -h).
  struct Difference {
    std::ptrdiff_t plus = -1, minus = -1;  // index in the batch; -1 = the point x itself
    double denom = 1;
  };
  std::vector<Difference> diffs(n);
  std::vector<Vector> points;
  for (std::size_t i = 0; i < n; ++i) {
    const double lo = p.lower.empty() ? -INFINITY : p.lower[i];
    const double hi = p.upper.empty() ? INFINITY : p.upper[i];
    const double h = step * std::max(1.0, std::abs(x[i]));
    const bool up = x[i] + h <= hi, down = x[i] - h >= lo;
    auto add = [&](double v) {
      points.push_back(x);
      points.back()[i] = v;
      return static_cast<std::ptrdiff_t>(points.size() - 1);
    };
    Difference& d = diffs[i];
    if (method == FiniteDifference::central && up && down) {
      d.plus = add(x[i] + h);
      d.minus = add(x[i] - h);
      d.denom = 2 * h;
    } else if (up || !down) {
      d.plus = add(x[i] + h);
      d.denom = h;
    } else {
      d.minus = add(x[i] - h);
      d.denom = h;
    }
  }
  const std::vector<EvaluationRecord> recs = ev.evaluate_batch(points);  // at most remaining()
  auto value = [&](std::ptrdiff_t k) -> const Evaluation* {
    if (k < 0) return &fx;
    if (static_cast<std::size_t>(k) >= recs.size() || recs[k].eval.status != EvalStatus::ok) return nullptr;
    return &recs[k].eval;
  };
  bool ok = true;
  for (std::size_t i = 0; i < n; ++i) {
    const Evaluation* a = value(diffs[i].plus);
    const Evaluation* b = value(diffs[i].minus);
    if (!a || !b) {
      ok = false;
      continue;
    }
    grad_f[i] = (a->f - b->f) / diffs[i].denom;
    if (grad_g)
      for (std::size_t j = 0; j < m; ++j)
        (*grad_g)[j][i] = (a->constraints[j] - b->constraints[j]) / diffs[i].denom;
  }
  return ok;
}

double standard_normal(Rng& rng) {
  const double u1 = 1.0 - uniform01(rng);  // (0, 1]
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace beamride::opt

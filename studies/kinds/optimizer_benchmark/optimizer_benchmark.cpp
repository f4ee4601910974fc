// Study kind `optimizer_benchmark`: one optimizer on one standard test problem per run, so that
// each optimizer is trusted before it steers a vehicle. Every evaluation is recorded; metrics:
// best value, error to the known optimum, evaluations to the target, wall time, status.
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "optimizers/evaluator.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/test_functions.hpp"
#include "studies/contract/kind.hpp"
#include "studies/contract/params.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"
#include "studies/kinds/evaluation_row.hpp"

namespace beamride::studies {

namespace {

using nlohmann::json;

// The parameters of optimizer_benchmark.schema.json, each default the schema's.
struct Params {
  std::string function;
  std::size_t dimension = 0;
  std::optional<opt::Vector> start;  // default: uniform in the bounds, from the seed
  std::optional<json> lower, upper;  // a number or one per variable; default the function's
  json optimizer;                    // the optimizer spec
  std::optional<double> target;      // default: f* + target_gap
  double target_gap = 1e-4;
  bool stop_at_target = false;
  double constraint_tol = 1e-6;
  bool analytic_gradient = false;
  static Params from_json(const json& p) {
    Params r;
    read(p, "function", r.function);
    read(p, "dimension", r.dimension);
    read(p, "start", r.start);
    read(p, "lower", r.lower);
    read(p, "upper", r.upper);
    read(p, "optimizer", r.optimizer);
    read(p, "target", r.target);
    read(p, "target_gap", r.target_gap);
    read(p, "stop_at_target", r.stop_at_target);
    read(p, "constraint_tol", r.constraint_tol);
    read(p, "analytic_gradient", r.analytic_gradient);
    return r;
  }
};

struct Setup {
  Params params;
  opt::TestFunction function;
  opt::Problem problem;
  double target = 0;
};

opt::Vector bound(const std::optional<json>& v, const char* key, const opt::Vector& def, std::size_t n) {
  if (!v) return def;
  if (v->is_number()) return opt::Vector(n, v->get<double>());
  if (v->size() != n)
    throw InputError("study",
                     InputIssue{std::string("/") + key, std::to_string(n) + " values (one per dimension)",
                                std::to_string(v->size()) + " values"});
  return v->get<opt::Vector>();
}

Setup setup(const RunSpec& spec) {
  Setup s;
  s.params = Params::from_json(spec.params);
  const Params& p = s.params;
  const std::size_t n = p.dimension;
  try {
    s.function = opt::make_test_function(p.function, n);
  } catch (const std::invalid_argument& e) {
    throw InputError("study", InputIssue{"/dimension", "a dimension the function takes", e.what()});
  }
  s.problem = s.function.problem(p.analytic_gradient);
  // Cheap objectives: evaluating children in parallel costs more than it saves, and the
  // executor already runs runs in parallel.
  s.problem.thread_safe = false;
  s.problem.constraint_tol = p.constraint_tol;
  s.problem.lower = bound(p.lower, "lower", s.function.lower, n);
  s.problem.upper = bound(p.upper, "upper", s.function.upper, n);
  for (std::size_t i = 0; i < n; ++i)
    if (!(s.problem.lower[i] < s.problem.upper[i]))
      throw InputError("study",
                       InputIssue{"/upper", "upper bounds above the lower bounds",
                                  "upper[" + std::to_string(i) + "] <= lower[" + std::to_string(i) + "]"});
  if (p.start && p.start->size() != n)
    throw InputError("study", InputIssue{"/start", std::to_string(n) + " values (one per dimension)",
                                         std::to_string(p.start->size()) + " values"});
  s.target = p.target.value_or(s.function.f_opt + p.target_gap);
  return s;
}

class OptimizerBenchmarkKind final : public StudyKind {
 public:
  std::string name() const override { return "optimizer_benchmark"; }
  const db::Quantities& quantities() const override {
    using namespace declare;
    static const db::Quantities q({
        number("best_f", "", "the best objective value over the run's evaluations"),
        number("error", "", "best_f - f_opt"),
        number("result_f", "", "the optimizer's reported optimum (when finite)"),
        number("f_opt", "", "the test function's known optimum"),
        number("target", "", "the value that counts as reached"),
        number("target_reached", "", "1 when an evaluation reached the target, else 0"),
        number("evaluations_to_target", "", "evaluations until the target was first reached"),
        number("evaluations", "", "evaluations the optimizer made"),
        number("iterations", "", "the optimizer's iterations"),
        number("failed_evaluations", "", "evaluations that failed"),
        number("wall_s", "s", "wall time of the optimisation"),
        text("optimizer_status", "how the optimizer stopped"),
        text("message", "the optimizer's final message"),
        text("optimizer", "the optimizer's name"),
    });
    return q;
  }

  const json& schema() const override { return embedded_schema("optimizer_benchmark.schema.json"); }

  void check(const RunSpec& spec) const override {
    const Setup s = setup(spec);
    try {
      opt::check_optimizer_spec(s.params.optimizer, "/optimizer");
    } catch (const opt::SpecError& e) {
      throw InputError("study", InputIssue{e.path, e.expected, e.found});
    }
  }

  void execute(const RunSpec& spec, Recorder& rec) const override {
    const Setup s = setup(spec);
    std::unique_ptr<opt::Optimizer> optimizer;
    try {
      optimizer = opt::make_optimizer(s.params.optimizer, "/optimizer");
    } catch (const opt::SpecError& e) {
      throw InputError("study", InputIssue{e.path, e.expected, e.found});
    }
    if (s.params.stop_at_target) {
      opt::Budget b = optimizer->budget();
      b.target = std::min(b.target == -INFINITY ? s.target : b.target, s.target);
      optimizer->set_budget(b);
    }

    opt::Rng rng(spec.seed);
    opt::Vector start;
    if (s.params.start) {
      start = *s.params.start;
    } else {
      start.resize(s.problem.dimension);
      for (std::size_t i = 0; i < start.size(); ++i)
        start[i] = s.problem.lower[i] + (s.problem.upper[i] - s.problem.lower[i]) * opt::uniform01(rng);
    }

    double best = INFINITY;
    std::int64_t to_target = -1;
    std::uint64_t failed = 0;
    optimizer->set_callback([&](const opt::EvaluationRecord& r) {
      if (rec.stop_requested()) throw Interrupted();
      db::EvaluationRow row = evaluation_row(r);
      if (s.problem.constraint_count > 0 && r.eval.status == opt::EvalStatus::ok)
        row.extras["violation"] = opt::constraint_violation(s.problem, r.eval);  // 0 = feasible
      for (std::size_t j = 0; j < r.eval.constraints.size(); ++j)
        row.extras["g" + std::to_string(j)] = r.eval.constraints[j];
      rec.evaluation(row);
      if (r.eval.status != opt::EvalStatus::ok) {
        ++failed;
        return;
      }
      if (opt::constraint_violation(s.problem, r.eval) == 0.0 && r.eval.f < best) best = r.eval.f;
      if (to_target < 0 && best <= s.target) to_target = static_cast<std::int64_t>(r.seq) + 1;
    });

    const auto t0 = std::chrono::steady_clock::now();
    const opt::Result result = optimizer->minimize(s.problem, start, rng);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    if (std::isfinite(best)) {
      rec.metric("best_f", best);
      rec.metric("error", best - s.function.f_opt);
    }
    if (std::isfinite(result.f)) rec.metric("result_f", result.f);
    rec.metric("f_opt", s.function.f_opt);
    rec.metric("target", s.target);
    rec.metric("target_reached", to_target >= 0 ? 1.0 : 0.0);
    if (to_target >= 0) rec.metric("evaluations_to_target", static_cast<double>(to_target));
    rec.metric("evaluations", static_cast<double>(result.evaluations));
    rec.metric("iterations", static_cast<double>(result.iterations));
    rec.metric("failed_evaluations", static_cast<double>(failed));
    rec.metric("wall_s", wall);
    rec.text_metric("optimizer_status", opt::to_string(result.status));
    rec.text_metric("message", result.message);
    rec.text_metric("optimizer", optimizer->name());
  }
};

}  // namespace

std::unique_ptr<StudyKind> make_optimizer_benchmark_kind() {
  return std::make_unique<OptimizerBenchmarkKind>();
}

}  // namespace beamride::studies

// Study kind `pulse_design` (docs/pulse_design.md): an optimizer of the registry on the coupled
// pulse itself. A run evaluates the reference design (the `pulse` case), then minimises the
// objective made of the pulse's results over the design variables (placement, energy, the
// lightcraft's geometry), with the constraints native or as a penalty. Every evaluation is one
// coupled pulse (core/coupling) read from the evaluation cache when it was computed before (this
// run, another variant or study, a killed attempt of this run: replayed), independent ones at once
// on the runner's task pool. An invalid design (inconsistent geometry, a shroud that misses the
// blast, a beam that misses the mirror, a solver error) is a failed evaluation with its reason.
//
// Records: every evaluation (x, f, extras: the objective's quantity, constraint values, the main
// results, cache_hit, replayed, cache_entry, compute_wall_s); metrics of the best and the reference
// design; the best design's and the reference's pulse histories as series best.* and reference.*.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <set>

#include "core/coupling/pulse.hpp"
#include "optimizers/registry.hpp"
#include "studies/contract/kind.hpp"
#include "studies/contract/params.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/study.hpp"
#include "studies/files/vehicle_file.hpp"
#include "studies/kinds/evaluation_row.hpp"
#include "studies/kinds/pulse_design/design_evaluator.hpp"
#include "studies/kinds/pulse_design/design_space.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"

namespace beamride::studies {

namespace {

using nlohmann::json;

// What a cache entry of this kind is: one coupled pulse (the version tag changes with the meaning
// of its inputs or values).
constexpr const char* kCacheKind = "coupled_pulse/1";

// Fields of a case that do not change its result: left out of the cache key.
const char* const kCostFields[] = {"threads", "max_memory_GB", "history_every", "wall_bins"};

// Results recorded with every evaluation and as best./reference. metrics, besides the objective's.
const char* const kMainResults[] = {"impulse_x_Ns",   "impulse_y_Ns", "dU_x_mps",          "dU_y_mps",
                                    "dOmega_z_radps", "kb_NsJ",       "interaction_time_s"};

const char* const kHistories[] = {"Fx_N",   "Fy_N",   "Fz_N",   "Mx_Nm",   "My_Nm",   "Mz_Nm",
                                  "Ux_mps", "Uy_mps", "Uz_mps", "p_radps", "q_radps", "r_radps"};

InputError under(const InputError& e, const std::string& prefix) {
  std::vector<InputIssue> issues = e.issues();
  for (auto& i : issues) i.path = prefix + i.path;
  return InputError(e.source(), std::move(issues));
}

// The parameters of pulse_design.schema.json that the run reads, each default the schema's; the
// design space (design, objective, constraints) is DesignSpace's, the reference pulse a
// single_pulse case.
struct Params {
  json pulse;  // the reference design's pulse case
  json optimizer = {{"kind", "ga"}};
  std::string constraint_handling = "auto", start = "reference";
  bool has_constraints = false;
  double penalty_weight = 100.0;
  bool cache = true;
  int parallel_evaluations = 0, history_samples = 200;
  static Params from_json(const json& p) {
    Params r;
    read(p, "pulse", r.pulse);
    read(p, "optimizer", r.optimizer);
    read(p, "constraint_handling", r.constraint_handling);
    read(p, "start", r.start);
    const json constraints = p.value("constraints", json::array());
    r.has_constraints = !constraints.empty();
    read(p, "penalty_weight", r.penalty_weight);
    read(p, "cache", r.cache);
    read(p, "parallel_evaluations", r.parallel_evaluations);
    read(p, "history_samples", r.history_samples);
    return r;
  }
};

// The history of a pulse at `samples` points (the first and last step always).
json sampled_history(const coupling::PulseResult& r, int samples) {
  json out = json::array();
  const std::size_t n = r.history.size();
  if (n == 0) return out;
  std::vector<std::size_t> steps;
  for (int j = 0; j < samples; ++j) {
    const std::size_t k =
        samples == 1
            ? 0
            : static_cast<std::size_t>(std::llround(static_cast<double>(j) * (n - 1) / (samples - 1)));
    if (steps.empty() || steps.back() != k) steps.push_back(k);
  }
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const coupling::PulseSample& h = r.history[steps[i]];
    const double v[12] = {h.force_N.x(),      h.force_N.y(),     h.force_N.z(),      h.moment_Nm.x(),
                          h.moment_Nm.y(),    h.moment_Nm.z(),   h.velocity_mps.x(), h.velocity_mps.y(),
                          h.velocity_mps.z(), h.rates_radps.x(), h.rates_radps.y(),  h.rates_radps.z()};
    for (int m = 0; m < 12; ++m) out.push_back({kHistories[m], static_cast<std::int64_t>(i), h.t_s, v[m]});
  }
  return out;
}

json failed(const std::string& why, double wall_s) {
  return {{"status", "failed"}, {"message", why}, {"wall_s", wall_s}};
}

class PulseDesignKind final : public StudyKind {
 public:
  std::string name() const override { return "pulse_design"; }
  // The run's cost and cache use, the best design against the reference; "reference." and "best."
  // followed by a design variable, a pulse result (the objective's, the constraints' and
  // kMainResults) or a history of the pulse.
  const db::Quantities& quantities() const override {
    using namespace declare;
    static const db::Quantities q = [] {
      std::vector<db::Quantity> list = {
          text("optimizer", "the optimizer's name"),
          text("optimizer_status", "how the optimizer stopped"),
          text("message", "the optimizer's final message"),
          text("objective_quantity", "the pulse result the objective is made of"),
          text("constraint_handling", "none, native or penalty"),
          number("evaluations", "", "evaluations the optimizer made"),
          number("iterations", "", "the optimizer's iterations"),
          number("failed_evaluations", "", "evaluations that failed"),
          number("computed_evaluations", "", "evaluations computed by this run (not from the cache)"),
          number("cache_hits", "", "evaluations read from the evaluation cache"),
          number("replayed_evaluations", "", "evaluations replayed from an earlier attempt of the run"),
          number("compute_wall_s", "s", "wall time of the computed evaluations"),
          number("seconds_per_computed_evaluation", "s", "compute_wall_s / computed_evaluations"),
          number("reference_objective", "", "the reference design's objective"),
          number("feasible", "", "1 when the best design meets every constraint"),
          number("best_objective", "", "the best design's objective"),
          number("improvement", "", "reference_objective - best_objective"),
          number("best.g{n}", "", "constraint j at the best design (<= 0 feasible)"),
          number("wall_s", "s", "wall time of the run"),
      };
      for (const db::Quantity& p : pulse_summary_quantities())
        if (p.type == db::Quantity::Type::number)
          list.push_back(number("{reference|best}." + p.name, p.unit, p.description + ", of the design"));
      list.push_back(number("{reference|best}.{name}", "", "a design variable's value at the design"));
      for (const db::Quantity& p : pulse_series_quantities())
        list.push_back(series("{reference|best}." + p.name, p.unit, p.description + ", of the design"));
      return db::Quantities(std::move(list));
    }();
    return q;
  }
  const json& schema() const override { return embedded_schema("pulse_design.schema.json"); }

  void check(const RunSpec& spec) const override {
    const std::string source = "study " + spec.study;
    const DesignSpace space(spec.params, source);
    const Params p = Params::from_json(spec.params);
    try {
      opt::check_optimizer_spec(p.optimizer, "/optimizer");
    } catch (const opt::SpecError& e) {
      throw InputError(source, InputIssue{e.path, e.expected, e.found});
    }
    if (p.constraint_handling == "native" && p.has_constraints && !opt::takes_constraints(p.optimizer))
      throw InputError(source, InputIssue{"/constraint_handling",
                                          "\"penalty\" or \"auto\" for an optimizer without "
                                          "constraints (" +
                                              p.optimizer.dump() + ")",
                                          "\"native\""});
    // The reference design must be a valid pulse case.
    try {
      pulse_case_from_params(p.pulse, source);
    } catch (const InputError& e) {
      throw under(e, "/pulse");
    }
  }

  // One design point: its pulse, or the reason it cannot be computed.
  bool starts_tasks() const override { return true; }

  json run_task(const json& task, unsigned threads, const std::function<bool()>& stop) const override {
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    const json& c = task.at("case");
    try {
      if (const std::string why = design_geometry_problem(c.at("geometry")); !why.empty())
        return failed(why, elapsed());
      PulseCase pc = pulse_case_from_params(c, "design point");
      // The pool's share of the cores, unless the case names its flow-solver threads itself.
      if (c.value("threads", 0) == 0) pc.setup.solver.threads = static_cast<int>(threads);
      const coupling::PulseResult r = run_pulse_case(pc, stop);
      json values = json::object();
      for_each_pulse_number(pulse_summary(pc, r), [&](const std::string& n, double v) {
        values[n] = std::isfinite(v) ? json(v) : json(nullptr);
      });
      return {{"status", "ok"},
              {"values", values},
              {"series", sampled_history(r, task.value("history_samples", 200))},
              {"wall_s", elapsed()}};
    } catch (const coupling::PulseStopped&) {
      return {{"interrupted", true}};
    } catch (const InputError& e) {
      std::string why;
      for (const auto& i : e.issues()) why += (why.empty() ? "" : "; ") + i.to_string();
      return failed("invalid design: " + why, elapsed());
    } catch (const std::exception& e) {
      return failed(e.what(), elapsed());
    }
  }

  void execute(const RunSpec& spec, Recorder& rec) const override;
};

void PulseDesignKind::execute(const RunSpec& spec, Recorder& rec) const {
  const auto wall0 = std::chrono::steady_clock::now();
  const Params p = Params::from_json(spec.params);
  const std::string source = "study " + spec.study;
  DesignSpace space(spec.params, source);
  const VehicleFile vehicle = load_vehicle_parameter(p.pulse);
  const std::string vehicle_digest = sha256_hex(vehicle.document.dump());
  const int samples = p.history_samples;
  auto point = [&](const opt::Vector& x) {
    DesignPoint d;
    json c = space.case_at(x);
    d.task = {{"case", c}, {"history_samples", samples}};
    for (const char* f : kCostFields) c.erase(f);
    d.inputs = {{"case", c}, {"vehicle_document_sha256", vehicle_digest}};
    return d;
  };
  DesignEvaluator evaluator(*this, spec, rec, kCacheKind, p.cache,
                            static_cast<unsigned>(p.parallel_evaluations));

  // The reference design, which scales the objective and bounds the constraints.
  const PulseCase reference_case = pulse_case_from_params(p.pulse, source);
  const opt::Vector x_ref = space.reference_point(reference_case.setup.vehicle.pulse.energy_J);
  const PointResult ref = evaluator.evaluate({point(x_ref)}).front();
  if (!ref.ok) throw std::runtime_error("the reference design failed: " + ref.message);
  space.set_reference(ref.values);
  const DesignValues ref_values = space.values(ref.values);

  const json& ospec = p.optimizer;
  std::unique_ptr<opt::Optimizer> optimizer;
  try {
    optimizer = opt::make_optimizer(ospec, "/optimizer");
  } catch (const opt::SpecError& e) {
    throw InputError(source, InputIssue{e.path, e.expected, e.found});
  }
  const std::string& handling = p.constraint_handling;
  const bool native = !space.constraints().empty() &&
                      (handling == "native" || (handling == "auto" && opt::takes_constraints(ospec)));
  const double weight = p.penalty_weight;

  // An evaluation as the optimizer sees it, and everything recorded with it.
  auto evaluation_of = [&](const PointResult& r) {
    opt::Evaluation e;
    e.wall_s = r.source == ResultSource::computed ? r.compute_wall_s : 0.0;
    e.extras = {{"cache_hit", r.source == ResultSource::computed ? 0.0 : 1.0},
                {"replayed", r.source == ResultSource::replay ? 1.0 : 0.0},
                {"compute_wall_s", r.compute_wall_s}};
    if (r.entry_id) e.extras["cache_entry"] = static_cast<double>(r.entry_id);
    if (!r.ok) {
      e.status = opt::EvalStatus::failed;
      e.message = r.message;
      e.f = NAN;
      return e;
    }
    const DesignValues v = space.values(r.values);
    double penalty = 0;
    for (double g : v.constraints) penalty += weight * std::pow(std::max(0.0, g), 2);
    e.f = v.objective + (native ? 0.0 : penalty);
    if (native) e.constraints = v.constraints;
    e.extras["objective"] = v.objective;
    e.extras["quantity"] = v.quantity;
    e.extras["violation"] = v.violation;
    if (!native && !v.constraints.empty()) e.extras["penalty"] = penalty;
    for (std::size_t j = 0; j < v.constraints.size(); ++j)
      e.extras["g" + std::to_string(j)] = v.constraints[j];
    for (const char* q : kMainResults)
      if (r.values.count(q)) e.extras[q] = r.values.at(q);
    return e;
  };

  opt::Problem problem;
  problem.dimension = space.dimension();
  problem.lower = space.lower();
  problem.upper = space.upper();
  problem.constraint_count = native ? space.constraints().size() : 0;
  problem.constraint_tol = 1e-9;
  problem.evaluate_batch = [&](const std::vector<opt::Vector>& xs) {
    std::vector<DesignPoint> points;
    for (const auto& x : xs) points.push_back(point(x));
    std::vector<opt::Evaluation> out;
    for (const auto& r : evaluator.evaluate(points)) out.push_back(evaluation_of(r));
    return out;
  };
  problem.evaluate = [&](const opt::Vector& x) { return problem.evaluate_batch({x}).front(); };

  opt::Vector start(space.dimension());
  const bool centre = p.start == "centre";
  for (std::size_t i = 0; i < start.size(); ++i)
    start[i] = centre ? 0.5 * (problem.lower[i] + problem.upper[i])
                      : std::clamp(x_ref[i], problem.lower[i], problem.upper[i]);

  // The best feasible design (by the objective without penalty); the least infeasible if none.
  struct Best {
    bool have = false, feasible = false;
    double objective = INFINITY, violation = INFINITY;
    opt::Vector x;
  } best;
  std::uint64_t failures = 0;
  optimizer->set_callback([&](const opt::EvaluationRecord& r) {
    if (rec.stop_requested()) throw Interrupted();
    db::EvaluationRow row = evaluation_row(r);
    row.extras = r.eval.extras;
    rec.evaluation(row);
    if (r.eval.status != opt::EvalStatus::ok) {
      ++failures;
      return;
    }
    const double objective = r.eval.extras.at("objective"), violation = r.eval.extras.at("violation");
    const bool feasible = violation <= problem.constraint_tol;
    const bool better = feasible ? (!best.feasible || objective < best.objective)
                                 : (!best.feasible && violation < best.violation);
    if (better) best = {true, feasible, objective, violation, r.x};
  });
  opt::Rng rng(spec.seed);
  const opt::Result result = optimizer->minimize(problem, start, rng);

  // Metrics: the run's cost and cache use, the best design against the reference.
  rec.text_metric("optimizer", optimizer->name());
  rec.text_metric("optimizer_status", opt::to_string(result.status));
  rec.text_metric("message", result.message);
  rec.text_metric("objective_quantity", space.objective_quantity());
  rec.text_metric("constraint_handling", space.constraints().empty() ? "none"
                                         : native                    ? "native"
                                                                     : "penalty");
  rec.metric("evaluations", static_cast<double>(result.evaluations));
  rec.metric("iterations", static_cast<double>(result.iterations));
  rec.metric("failed_evaluations", static_cast<double>(failures));
  rec.metric("computed_evaluations", static_cast<double>(evaluator.computed()));
  rec.metric("cache_hits", static_cast<double>(evaluator.cache_hits()));
  rec.metric("replayed_evaluations", static_cast<double>(evaluator.replayed()));
  rec.metric("compute_wall_s", evaluator.compute_wall_s());
  if (evaluator.computed() > 0)
    rec.metric("seconds_per_computed_evaluation",
               evaluator.compute_wall_s() / static_cast<double>(evaluator.computed()));
  rec.metric("reference_objective", ref_values.objective);
  const auto& vars = space.variables();
  for (std::size_t i = 0; i < vars.size(); ++i) rec.metric("reference." + vars[i].name, x_ref[i]);
  auto record_results = [&](const std::string& prefix, const PointResult& r) {
    std::set<std::string> names(std::begin(kMainResults), std::end(kMainResults));
    names.insert(space.objective_quantity());
    for (const auto& c : space.constraints()) names.insert(c.quantity);
    for (const auto& n : names)
      if (r.values.count(n)) rec.metric(prefix + n, r.values.at(n));
    for (const auto& s : r.series) rec.series(prefix + s.name, s.i, s.t, s.value);
  };
  record_results("reference.", evaluator.with_series(point(x_ref)));
  if (best.have) {
    rec.metric("feasible", best.feasible ? 1.0 : 0.0);
    rec.metric("best_objective", best.objective);
    rec.metric("improvement", ref_values.objective - best.objective);
    for (std::size_t i = 0; i < vars.size(); ++i) rec.metric("best." + vars[i].name, best.x[i]);
    const PointResult b = evaluator.with_series(point(best.x));
    const DesignValues bv = space.values(b.values);
    for (std::size_t j = 0; j < bv.constraints.size(); ++j)
      rec.metric("best.g" + std::to_string(j), bv.constraints[j]);
    record_results("best.", b);
  } else {
    rec.metric("feasible", 0.0);
  }
  rec.metric("wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
}

}  // namespace

std::unique_ptr<StudyKind> make_pulse_design_kind() {
  return std::make_unique<PulseDesignKind>();
}

}  // namespace beamride::studies

// The optimisation interfaces every study kind programs against (docs/optimizers.md).
// A Problem is a plain value: a dimension, bounds and an objective. An Optimizer is
// configured by value and reports what it did; every evaluation can be streamed to a callback.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace beamride::opt {

using Vector = std::vector<double>;
using Rng = std::mt19937_64;

enum class EvalStatus { ok, failed };

// One objective value. A failed evaluation (an exception, NaN, a solver blow-up) carries its
// reason; optimizers treat it their own way (GA: worst fitness, NLopt: forced stop or penalty,
// Ipopt: evaluation failure so it backtracks).
struct Evaluation {
  double f = 0.0;
  EvalStatus status = EvalStatus::ok;
  std::string message;
  std::vector<double> constraints;       // g_j(x) <= 0 (h_k(x) = 0 last), one per Problem::constraint_count
  std::map<std::string, double> extras;  // anything the problem wants recorded with the evaluation
  // Seconds the evaluation took, when the problem measured it itself (evaluate_batch: the points of
  // a batch run at once, so the batch's wall time says nothing of one); < 0: the Evaluator times it.
  double wall_s = -1.0;
};

struct Problem {
  std::size_t dimension = 0;
  Vector lower, upper;
  std::function<Evaluation(const Vector& x)> evaluate;
  // Optional analytic gradient of f; without it gradient-based methods use finite differences.
  std::function<Vector(const Vector& x)> gradient;
  std::size_t constraint_count = 0;  // inequality constraints g_j(x) <= 0, returned by evaluate
  // True when evaluate may be called from several threads at once.
  bool thread_safe = false;
  // The last equality_count of the constraint_count constraints are equalities h_k(x) = 0.
  std::size_t equality_count = 0;
  // Optional: evaluates independent points at once (on threads, on other MPI ranks, from a cache),
  // one Evaluation per point in the order of xs. Optimizers hand it the points they have ready
  // together: the GA's initial population and each generation's children, the points of a
  // finite-difference gradient, dlib's batch. The results must not depend on how the batch is
  // spread, so a run is the same with one worker or many. Per-point failures are failed
  // Evaluations; an exception ends the optimisation (an interrupt).
  std::function<std::vector<Evaluation>(const std::vector<Vector>& xs)> evaluate_batch;
  // A point is feasible when every g_j <= constraint_tol and every |h_k| <= constraint_tol.
  double constraint_tol = 1e-8;
};

// What the callback sees for every objective evaluation, in the order the optimizer made them.
struct EvaluationRecord {
  std::uint64_t seq = 0;  // 0-based
  Vector x;
  Evaluation eval;
  double wall_s = 0.0;
};
using EvaluationCallback = std::function<void(const EvaluationRecord&)>;

struct Budget {
  std::uint64_t max_evaluations = 0;  // 0 = unlimited (the optimizer's own limits apply)
  double max_time_s = 0.0;            // 0 = unlimited
  double target = -std::numeric_limits<double>::infinity();  // stop when f <= target
};

enum class Status { converged, target_reached, max_evaluations, max_iterations, max_time, stopped, failure };
const char* to_string(Status s);

struct Result {
  Vector x;
  double f = std::numeric_limits<double>::infinity();
  std::uint64_t evaluations = 0;
  std::uint64_t iterations = 0;
  Status status = Status::failure;
  std::string message;
};

class Optimizer {
 public:
  virtual ~Optimizer() = default;
  virtual std::string name() const = 0;
  // Minimises problem.evaluate from start (clamped to the bounds). Reproducible bit for bit for a
  // given rng state, whatever the number of threads.
  virtual Result minimize(const Problem& problem, const Vector& start, Rng& rng) = 0;

  void set_budget(const Budget& b) { budget_ = b; }
  const Budget& budget() const { return budget_; }
  void set_callback(EvaluationCallback cb) { callback_ = std::move(cb); }

 protected:
  Budget budget_;
  EvaluationCallback callback_;
};

}  // namespace beamride::opt

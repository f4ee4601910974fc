#include "optimizers/nlopt_adapter.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <stdexcept>

namespace beamride::opt {

std::vector<std::pair<std::string, std::string>> nlopt_algorithms() {
  std::vector<std::pair<std::string, std::string>> out;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
    const auto alg = static_cast<nlopt_algorithm>(a);
    out.emplace_back(nlopt_algorithm_to_string(alg), nlopt_algorithm_name(alg));
  }
  return out;
}

int nlopt_algorithm_id(const std::string& name) {
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a)
    if (name == nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a))) return a;
  std::string valid;
  for (const auto& [n, d] : nlopt_algorithms()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown NLopt algorithm '" + name + "'; valid: " + valid);
}

bool nlopt_algorithm_available(const std::string& name) {
  static const std::vector<bool> available = [] {
    std::vector<bool> v(NLOPT_NUM_ALGORITHMS, false);
    for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
      // x² + y² on [-1, 1]², three evaluations: only a missing algorithm fails to start (2-D
      // because NEWUOA refuses 1-D problems).
      nlopt_opt o = nlopt_create(static_cast<nlopt_algorithm>(a), 2);
      if (!o) continue;
      const double lo[2] = {-1, -1}, hi[2] = {1, 1};
      nlopt_set_lower_bounds(o, lo);
      nlopt_set_upper_bounds(o, hi);
      nlopt_set_xtol_abs1(o, 0.0);
      nlopt_set_min_objective(
          o,
          [](unsigned, const double* x, double* g, void*) {
            if (g) {
              g[0] = 2 * x[0];
              g[1] = 2 * x[1];
            }
            return x[0] * x[0] + x[1] * x[1];
          },
          nullptr);
      nlopt_set_maxeval(o, 3);
      nlopt_opt local = nlopt_create(NLOPT_LN_COBYLA, 2);
      nlopt_set_xtol_abs1(local, 0.0);
      nlopt_set_maxeval(local, 3);
      nlopt_set_local_optimizer(o, local);
      nlopt_destroy(local);
      double x[2] = {0.5, 0.5}, f = 0;
      const nlopt_result r = nlopt_optimize(o, x, &f);
      v[a] = r != NLOPT_INVALID_ARGS;
      nlopt_destroy(o);
    }
    return v;
  }();
  return available[nlopt_algorithm_id(name)];
}

bool nlopt_takes_inequality_constraints(const std::string& algorithm) {
  nlopt_opt o = nlopt_create(static_cast<nlopt_algorithm>(nlopt_algorithm_id(algorithm)), 1);
  if (!o) return false;
  const nlopt_result r = nlopt_add_inequality_constraint(
      o, [](unsigned, const double*, double*, void*) { return 0.0; }, nullptr, 0.0);
  nlopt_destroy(o);
  return r > 0;
}

NloptOptimizer::NloptOptimizer(NloptOptions options) : options_(std::move(options)) {
  for (const std::string* a : {&options_.algorithm, &options_.local_algorithm}) {
    if (a->empty() && a == &options_.local_algorithm) continue;
    if (!nlopt_algorithm_available(*a))
      throw std::invalid_argument("NLopt algorithm " + *a + " is not included in this NLopt build");
  }
}

namespace {

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using OptPtr = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

// State shared by the objective and constraint callbacks. NLopt asks for f and for the
// constraints in separate calls at the same x: the last evaluation (and its difference
// gradients) is cached so that each point costs one evaluation.
struct Context {
  Context(Evaluator& e, const Problem& p, const NloptOptions& opts, nlopt_opt nl)
      : ev(e), problem(p), o(opts), opt(nl) {}
  Evaluator& ev;
  const Problem& problem;
  const NloptOptions& o;
  nlopt_opt opt;
  Vector x;
  Evaluation e;
  bool have = false;
  Vector grad_f;
  std::vector<Vector> grad_g;
  bool have_grad = false;
  double worst_ok = -INFINITY;
  bool budget_stop = false, failure_stop = false;
  std::string failure_message;
  std::exception_ptr error;

  double penalty() const {
    if (!std::isnan(o.failure_value)) return o.failure_value;
    return std::isfinite(worst_ok) ? worst_ok + std::abs(worst_ok) + 1.0 : 1e10;
  }

  // Evaluates x (the objective always does: NLopt may ask twice for the same point and count
  // both; the constraints reuse the objective's evaluation at the same x). False when NLopt must
  // stop.
  bool point(const double* xp, bool need_grad, bool fresh) {
    const std::size_t n = problem.dimension;
    if (fresh || !have || !std::equal(x.begin(), x.end(), xp)) {
      if (ev.out_of_evaluations()) {
        budget_stop = true;
        return false;
      }
      x.assign(xp, xp + n);
      e = ev.evaluate(x).eval;
      have = true;
      have_grad = false;
      if (e.status == EvalStatus::ok) worst_ok = std::max(worst_ok, e.f);
    }
    if (e.status == EvalStatus::failed && o.on_failure == NloptFailure::stop) {
      failure_stop = true;
      failure_message = e.message;
      return false;
    }
    if (need_grad && !have_grad && e.status == EvalStatus::ok) {
      if (problem.gradient && problem.constraint_count == 0) {
        grad_f = problem.gradient(x);
        if (grad_f.size() != n) throw std::runtime_error("problem gradient has the wrong size");
      } else {
        const bool ok = finite_difference(ev, x, e, o.gradient, o.fd_step, grad_f, &grad_g);
        if (problem.gradient) grad_f = problem.gradient(x);
        if (!ok && ev.out_of_evaluations()) {
          budget_stop = true;
          return false;
        }
        if (!ok && o.on_failure == NloptFailure::stop) {
          failure_stop = true;
          failure_message = "a finite-difference point failed";
          return false;
        }
      }
      have_grad = true;
    }
    return true;
  }

  void stop() { nlopt_force_stop(opt); }
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  try {
    if (!c.point(x, grad != nullptr, true)) {
      c.stop();
      if (grad) std::fill(grad, grad + n, 0.0);
      return c.penalty();
    }
    if (c.e.status == EvalStatus::failed) {
      if (grad) std::fill(grad, grad + n, 0.0);
      return c.penalty();
    }
    if (grad) std::copy(c.grad_f.begin(), c.grad_f.end(), grad);
    return c.e.f;
  } catch (...) {  // never let an exception unwind through NLopt's C frames
    c.error = std::current_exception();
    c.stop();
    return HUGE_VAL;
  }
}

// first..first+m of the problem's constraints.
void constraints(Context& c, std::size_t first, unsigned m, double* result, unsigned n, const double* x,
                 double* grad) {
  try {
    const bool go = c.point(x, grad != nullptr, false);
    if (!go) c.stop();
    for (unsigned j = 0; j < m; ++j) {
      const bool ok = go && c.e.status == EvalStatus::ok;
      result[j] = ok ? c.e.constraints[first + j] : c.penalty();
      if (grad)
        for (unsigned i = 0; i < n; ++i) grad[j * n + i] = ok && c.have_grad ? c.grad_g[first + j][i] : 0.0;
    }
  } catch (...) {
    c.error = std::current_exception();
    c.stop();
    std::fill(result, result + m, HUGE_VAL);
  }
}

void inequalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  constraints(*static_cast<Context*>(data), 0, m, result, n, x, grad);
}

void equalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  constraints(c, c.problem.constraint_count - c.problem.equality_count, m, result, n, x, grad);
}

Status map_result(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      return Status::converged;
    case NLOPT_STOPVAL_REACHED:
      return Status::target_reached;
    case NLOPT_MAXEVAL_REACHED:
      return Status::max_evaluations;
    case NLOPT_MAXTIME_REACHED:
      return Status::max_time;
    case NLOPT_FORCED_STOP:
    case NLOPT_ROUNDOFF_LIMITED:
      return Status::stopped;
    default:
      return Status::failure;
  }
}

void check(nlopt_result r, nlopt_opt opt, const std::string& what) {
  if (r < 0) {
    const char* msg = nlopt_get_errmsg(opt);
    throw std::invalid_argument("NLopt " + what + ": " + nlopt_result_to_string(r) +
                                (msg ? std::string(" (") + msg + ")" : ""));
  }
}

}  // namespace

Result NloptOptimizer::minimize(const Problem& problem, const Vector& start, Rng& rng) {
  check_problem(problem);
  const unsigned n = static_cast<unsigned>(problem.dimension);
  const auto alg = static_cast<nlopt_algorithm>(nlopt_algorithm_id(options_.algorithm));
  OptPtr opt(nlopt_create(alg, n));
  if (!opt) throw std::runtime_error("NLopt: cannot create " + options_.algorithm);
  nlopt_opt o = opt.get();

  Evaluator ev(problem, budget_, callback_);
  Context ctx(ev, problem, options_, o);

  if (!problem.lower.empty()) check(nlopt_set_lower_bounds(o, problem.lower.data()), o, "lower bounds");
  if (!problem.upper.empty()) check(nlopt_set_upper_bounds(o, problem.upper.data()), o, "upper bounds");
  check(nlopt_set_min_objective(o, objective, &ctx), o, "objective");
  const std::size_t m_eq = problem.equality_count, m_in = problem.constraint_count - m_eq;
  if (m_in > 0) {
    const std::vector<double> tol(m_in, options_.constraint_tol);
    if (nlopt_add_inequality_mconstraint(o, static_cast<unsigned>(m_in), inequalities, &ctx, tol.data()) < 0)
      throw std::invalid_argument(
          "NLopt " + options_.algorithm +
          " does not take inequality constraints (COBYLA, ISRES, MMA, CCSAQ, SLSQP, AGS, "
          "ORIG_DIRECT and AUGLAG do)");
  }
  if (m_eq > 0) {
    const std::vector<double> tol(m_eq, options_.constraint_tol);
    if (nlopt_add_equality_mconstraint(o, static_cast<unsigned>(m_eq), equalities, &ctx, tol.data()) < 0)
      throw std::invalid_argument("NLopt " + options_.algorithm +
                                  " does not take equality constraints (COBYLA, ISRES, SLSQP and AUGLAG do)");
  }
  if (options_.ftol_rel > 0) check(nlopt_set_ftol_rel(o, options_.ftol_rel), o, "ftol_rel");
  if (options_.ftol_abs > 0) check(nlopt_set_ftol_abs(o, options_.ftol_abs), o, "ftol_abs");
  if (options_.xtol_rel > 0) check(nlopt_set_xtol_rel(o, options_.xtol_rel), o, "xtol_rel");
  // Always set (0 = off, NLopt's default): NLopt 2.7 leaves xtol_abs unallocated until set and then
  // crashes copying it into the subsidiary optimizer of MLSL and AUGLAG (memcpy from NULL in
  // nlopt_set_xtol_abs; reported as SciML/Optimization.jl#344).
  check(nlopt_set_xtol_abs1(o, options_.xtol_abs), o, "xtol_abs");
  const double stopval = std::max(options_.stopval, budget_.target) == -HUGE_VAL
                             ? -HUGE_VAL
                             : std::max(options_.stopval, budget_.target);
  if (stopval > -HUGE_VAL) check(nlopt_set_stopval(o, stopval), o, "stopval");
  if (budget_.max_evaluations > 0)
    check(nlopt_set_maxeval(o, static_cast<int>(std::min<std::uint64_t>(budget_.max_evaluations, INT32_MAX))),
          o, "maxeval");
  if (budget_.max_time_s > 0) check(nlopt_set_maxtime(o, budget_.max_time_s), o, "maxtime");
  if (options_.initial_step > 0) check(nlopt_set_initial_step1(o, options_.initial_step), o, "initial_step");
  if (options_.population > 0) check(nlopt_set_population(o, options_.population), o, "population");

  // MLSL and AUGLAG work through a local optimizer; the G_ and plain AUGLAG ones require one.
  std::string local = options_.local_algorithm;
  const std::string& a = options_.algorithm;
  if (local.empty() && (a == "G_MLSL" || a == "G_MLSL_LDS" || a == "AUGLAG" || a == "AUGLAG_EQ"))
    local = problem.gradient ? "LD_LBFGS" : "LN_BOBYQA";
  if (!local.empty()) {
    OptPtr lo(nlopt_create(static_cast<nlopt_algorithm>(nlopt_algorithm_id(local)), n));
    nlopt_set_xtol_abs1(lo.get(), 0.0);  // as above
    if (options_.local_ftol_rel > 0) nlopt_set_ftol_rel(lo.get(), options_.local_ftol_rel);
    if (options_.local_xtol_rel > 0) nlopt_set_xtol_rel(lo.get(), options_.local_xtol_rel);
    if (options_.local_max_evals > 0) nlopt_set_maxeval(lo.get(), options_.local_max_evals);
    check(nlopt_set_local_optimizer(o, lo.get()), o, "local optimizer " + local);  // NLopt copies it
  }

  Vector x = clamp_start(problem, start);
  nlopt_srand(static_cast<unsigned long>(rng()));
  double minf = HUGE_VAL;
  const nlopt_result r = nlopt_optimize(o, x.data(), &minf);
  if (ctx.error) std::rethrow_exception(ctx.error);

  Result res;
  res.x = x;
  res.f = minf;
  res.evaluations = ev.count();
  res.iterations = static_cast<std::uint64_t>(std::max(0, nlopt_get_numevals(o)));
  res.status = map_result(r);
  res.message = std::string("NLopt ") + nlopt_result_to_string(r);
  if (r < 0 && nlopt_get_errmsg(o)) res.message += std::string(": ") + nlopt_get_errmsg(o);
  if (ctx.budget_stop) {
    res.status = Status::max_evaluations;
    res.message += " (evaluation budget)";
  } else if (ctx.failure_stop) {
    res.status = Status::failure;
    res.message += " (failed evaluation: " + ctx.failure_message + ")";
  }
  if (ev.failures() > 0) res.message += "; " + std::to_string(ev.failures()) + " failed evaluations";
  return res;
}

}  // namespace beamride::opt

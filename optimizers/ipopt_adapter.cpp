#include "optimizers/ipopt_adapter.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>

namespace beamride::opt {

namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr double kInf = 1e19;  // Ipopt's nlp_lower/upper_bound_inf

std::mutex& ipopt_mutex() {
  static std::mutex m;
  return m;
}

class Nlp final : public Ipopt::TNLP {
 public:
  Nlp(Evaluator& ev, const Problem& p, const IpoptOptions& o, Vector start)
      : ev_(ev), p_(p), o_(o), start_(std::move(start)) {}

  // What finalize_solution reported, and why we asked Ipopt to stop, if we did.
  Vector x_final;
  double f_final = INFINITY;
  bool finalized = false;
  Index iterations = 0;
  std::optional<Status> stop_reason;
  std::exception_ptr error;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = static_cast<Index>(p_.dimension);
    m = static_cast<Index>(p_.constraint_count);
    nnz_jac_g = n * m;  // dense
    nnz_h_lag = 0;      // limited-memory Hessian
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = p_.lower.empty() ? -kInf : std::max(p_.lower[i], -kInf);
      x_u[i] = p_.upper.empty() ? kInf : std::min(p_.upper[i], kInf);
    }
    const Index first_eq = m - static_cast<Index>(p_.equality_count);
    for (Index j = 0; j < m; ++j) {
      g_l[j] = j < first_eq ? -kInf : 0.0;
      g_u[j] = 0.0;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (init_z || init_lambda) return false;
    if (init_x) std::copy(start_.begin(), start_.begin() + n, x);
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    return guard([&] {
      if (!point(x)) return false;
      f = e_.f;
      return true;
    });
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    return guard([&] {
      if (!point(x)) return false;
      std::copy(e_.constraints.begin(), e_.constraints.begin() + m, g);
      return true;
    });
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    return guard([&] {
      if (!gradients(x)) return false;
      std::copy(grad_f_.begin(), grad_f_.begin() + n, grad);
      return true;
    });
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* row, Index* col,
                  Number* values) override {
    if (!values) {
      for (Index j = 0, k = 0; j < m; ++j)
        for (Index i = 0; i < n; ++i, ++k) {
          row[k] = j;
          col[k] = i;
        }
      return true;
    }
    return guard([&] {
      if (!gradients(x)) return false;
      for (Index j = 0, k = 0; j < m; ++j)
        for (Index i = 0; i < n; ++i, ++k) values[k] = grad_g_[j][i];
      return true;
    });
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    x_final.assign(x, x + n);
    f_final = obj;
    finalized = true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number inf_pr, Number, Number, Number,
                             Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations = iter;
    if (error) return false;
    if (ev_.out_of_evaluations())
      stop_reason = Status::max_evaluations;
    else if (ev_.out_of_time())
      stop_reason = Status::max_time;
    else if (ev_.target_reached() && inf_pr <= p_.constraint_tol)
      stop_reason = Status::target_reached;
    return !stop_reason;
  }

 private:
  Evaluator& ev_;
  const Problem& p_;
  const IpoptOptions& o_;
  Vector start_;
  Vector x_;
  Evaluation e_;
  bool have_ = false, have_grad_ = false;
  Vector grad_f_;
  std::vector<Vector> grad_g_;

  template <class F>
  bool guard(F&& f) {
    if (error) return false;
    try {
      return f();
    } catch (...) {  // an exception from the callback (e.g. an interrupt) ends the solve
      error = std::current_exception();
      return false;
    }
  }

  // Evaluates x unless it is the cached point; false for a failed evaluation (Ipopt backtracks)
  // or an exhausted budget.
  bool point(const Number* x) {
    if (!have_ || !std::equal(x_.begin(), x_.end(), x)) {
      if (ev_.out_of_evaluations()) {
        stop_reason = Status::max_evaluations;
        return false;
      }
      x_.assign(x, x + p_.dimension);
      e_ = ev_.evaluate(x_).eval;
      have_ = true;
      have_grad_ = false;
    }
    return e_.status == EvalStatus::ok;
  }

  bool gradients(const Number* x) {
    if (!point(x)) return false;
    if (have_grad_) return true;
    if (p_.gradient && p_.constraint_count == 0) {
      grad_f_ = p_.gradient(x_);
      if (grad_f_.size() != p_.dimension) throw std::runtime_error("problem gradient has the wrong size");
    } else {
      if (!finite_difference(ev_, x_, e_, o_.gradient, o_.fd_step, grad_f_, &grad_g_)) {
        if (ev_.out_of_evaluations()) stop_reason = Status::max_evaluations;
        return false;
      }
      if (p_.gradient) grad_f_ = p_.gradient(x_);
    }
    have_grad_ = true;
    return true;
  }
};

Status map_status(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found:
      return Status::converged;
    case Ipopt::Search_Direction_Becomes_Too_Small:
    case Ipopt::User_Requested_Stop:
      return Status::stopped;
    case Ipopt::Maximum_Iterations_Exceeded:
      return Status::max_iterations;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return Status::max_time;
    default:
      return Status::failure;
  }
}

const char* status_text(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "unknown";
}

void set_option(Ipopt::OptionsList& list, const std::string& name, const IpoptValue& v) {
  bool ok = false;
  if (const auto* s = std::get_if<std::string>(&v))
    ok = list.SetStringValue(name, *s);
  else if (const auto* i = std::get_if<std::int64_t>(&v))
    ok = list.SetIntegerValue(name, static_cast<Index>(*i)) ||
         list.SetNumericValue(name, static_cast<double>(*i));
  else
    ok = list.SetNumericValue(name, std::get<double>(v));
  if (!ok)
    throw std::invalid_argument("Ipopt rejects option '" + name +
                                "' (unknown name, wrong type or out of range)");
}

}  // namespace

std::string ipopt_option_problem(const std::string& name, const IpoptValue& value) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(/*create_console_out=*/false);
  try {
    set_option(*app->Options(), name, value);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

IpoptOptimizer::IpoptOptimizer(IpoptOptions options) : options_(std::move(options)) {
  if (options_.max_iter < 0) throw std::invalid_argument("ipopt: max_iter must be >= 0");
  if (!(options_.tol > 0)) throw std::invalid_argument("ipopt: tol must be > 0");
}

Result IpoptOptimizer::minimize(const Problem& problem, const Vector& start, Rng&) {
  check_problem(problem);
  Evaluator ev(problem, budget_, callback_);
  Ipopt::SmartPtr<Nlp> nlp = new Nlp(ev, problem, options_, clamp_start(problem, start));

  std::lock_guard lock(ipopt_mutex());
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(/*create_console_out=*/false);
  Ipopt::OptionsList& opts = *app->Options();
  set_option(opts, "hessian_approximation", std::string("limited-memory"));
  set_option(opts, "max_iter", std::int64_t{options_.max_iter});
  set_option(opts, "tol", options_.tol);
  set_option(opts, "acceptable_tol", options_.acceptable_tol);
  set_option(opts, "print_level", std::int64_t{options_.print_level});
  set_option(opts, "sb", std::string("yes"));  // no banner
  if (budget_.max_time_s > 0) set_option(opts, "max_cpu_time", budget_.max_time_s);
  for (const auto& [name, value] : options_.options) set_option(opts, name, value);
  // An empty file name: no ipopt.opt is read from the working directory.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt: initialisation failed");

  const Ipopt::ApplicationReturnStatus s = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));
  if (nlp->error) std::rethrow_exception(nlp->error);

  Result res;
  res.evaluations = ev.count();
  res.iterations = static_cast<std::uint64_t>(std::max<Index>(0, nlp->iterations));
  res.status = map_status(s);
  if (nlp->stop_reason) res.status = *nlp->stop_reason;  // whatever Ipopt made of the refused evaluation
  res.message = std::string("Ipopt ") + status_text(s);
  if (ev.failures() > 0) res.message += "; " + std::to_string(ev.failures()) + " failed evaluations";
  if (nlp->finalized) {
    res.x = nlp->x_final;
    res.f = nlp->f_final;
  } else if (ev.has_best()) {
    res.x = ev.best_x();
    res.f = ev.best_f();
  }
  return res;
}

}  // namespace beamride::opt

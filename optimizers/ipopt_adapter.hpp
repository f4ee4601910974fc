// Ipopt (interior point, Wächter & Biegler 2006) behind the Optimizer interface: a TNLP with the
// problem's bounds and constraints (g_j <= 0, h_k = 0), finite-difference gradients and
// Jacobian (every difference point an evaluation, recorded), a limited-memory (L-BFGS) Hessian,
// and any Ipopt option passed through. A failed evaluation makes eval_f/eval_g return false, so
// Ipopt cuts the step back. Ipopt writes nothing to the console.
//
// MUMPS, Ipopt's linear solver here, is not thread-safe (coin-or/Ipopt#733; Ipopt 3.14 added its
// own lock, 3.11 has none), so solves are serialised by a process-wide mutex: concurrent runs
// with Ipopt take turns.
#pragma once

#include <map>
#include <string>
#include <variant>

#include "optimizers/evaluator.hpp"

namespace beamride::opt {

using IpoptValue = std::variant<std::string, std::int64_t, double>;

struct IpoptOptions {
  int max_iter = 3000;  // Ipopt's default
  double tol = 1e-8;    // Ipopt's default
  double acceptable_tol = 1e-6;
  FiniteDifference gradient = FiniteDifference::central;
  double fd_step = 0;   // relative; 0 = cbrt(eps) central, sqrt(eps) forward
  int print_level = 0;  // only reaches a journal named by the passed-through output_file
  std::map<std::string, IpoptValue> options;  // anything else, by Ipopt's option name
};

// Empty when Ipopt accepts the option name and value, else the reason it does not.
std::string ipopt_option_problem(const std::string& name, const IpoptValue& value);

class IpoptOptimizer final : public Optimizer {
 public:
  explicit IpoptOptimizer(IpoptOptions options);
  std::string name() const override { return "ipopt"; }
  const IpoptOptions& options() const { return options_; }
  // Deterministic: the rng is not used. An option Ipopt rejects throws std::invalid_argument.
  Result minimize(const Problem& problem, const Vector& start, Rng& rng) override;

 private:
  IpoptOptions options_;
};

}  // namespace beamride::opt

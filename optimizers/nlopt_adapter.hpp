// Every NLopt algorithm behind the Optimizer interface (NLopt's C API: one object, setters,
// nlopt_optimize). The budget maps onto NLopt's own stopping criteria (max_evaluations → maxeval,
// max_time_s → maxtime, target → stopval), so a run is the run NLopt itself would make; gradient
// algorithms (LD_*, GD_*) get finite differences unless the problem has an analytic gradient,
// and each difference point is an evaluation like any other (recorded, counted).
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "optimizers/evaluator.hpp"

namespace beamride::opt {

enum class NloptFailure { penalty, stop };

struct NloptOptions {
  std::string algorithm = "LN_COBYLA";                            // NLopt's name without the NLOPT_ prefix
  double ftol_rel = 0, ftol_abs = 0, xtol_rel = 0, xtol_abs = 0;  // 0 = not used
  double stopval = -HUGE_VAL;   // NLopt's stopval; the budget's target applies too (the lower wins)
  double initial_step = 0;      // absolute, all components; 0 = NLopt's default
  unsigned population = 0;      // stochastic algorithms; 0 = NLopt's default
  std::string local_algorithm;  // MLSL, AUGLAG: "" = NLopt's default (G_MLSL*, AUGLAG: LN_BOBYQA / LD_LBFGS)
  double local_ftol_rel = 1e-8, local_xtol_rel = 1e-6;
  int local_max_evals = 0;  // 0 = unlimited
  FiniteDifference gradient = FiniteDifference::forward;
  double fd_step = 0;  // relative step; 0 = sqrt(eps) forward, cbrt(eps) central
  NloptFailure on_failure = NloptFailure::penalty;
  // Value returned to NLopt for a failed evaluation; NaN = the worst ok value so far plus its
  // magnitude plus 1 (1e10 before any ok value).
  double failure_value = std::numeric_limits<double>::quiet_NaN();
  double constraint_tol = 1e-8;  // tolerance NLopt gives each constraint
};

// All of NLopt's algorithm names ("LN_COBYLA", …) with NLopt's description of each.
std::vector<std::pair<std::string, std::string>> nlopt_algorithms();
// False for algorithms this NLopt build does not include (Debian's 2.7.1 lacks the C++ ones:
// GD_STOGO, GD_STOGO_RAND, GN_AGS; LD_LBFGS_NOCEDAL is never built). Probed once per name.
bool nlopt_algorithm_available(const std::string& algorithm);
// Throws std::invalid_argument listing the valid names when the name is unknown.
int nlopt_algorithm_id(const std::string& algorithm);
// True when NLopt takes inequality constraints for the algorithm (asked of NLopt itself: COBYLA,
// ISRES, MMA, CCSAQ, SLSQP, AGS, the original DIRECTs and the AUGLAGs). Throws as nlopt_algorithm_id.
bool nlopt_takes_inequality_constraints(const std::string& algorithm);

class NloptOptimizer final : public Optimizer {
 public:
  explicit NloptOptimizer(NloptOptions options);  // throws for an unknown algorithm
  std::string name() const override { return "nlopt:" + options_.algorithm; }
  const NloptOptions& options() const { return options_; }
  // NLopt is seeded with nlopt_srand(rng()) (NLopt keeps its generator per thread).
  Result minimize(const Problem& problem, const Vector& start, Rng& rng) override;

 private:
  NloptOptions options_;
};

}  // namespace beamride::opt

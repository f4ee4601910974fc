// The real-coded genetic algorithm of the reference paper (Section II.G;
// docs/models.md#the-optimizer-of-the-paper): BLX-α crossover (Eshelman & Schaffer, FOGA 2, 1993) and Minimal
// Generation Gap alternation (Satoh, Yamamura & Kobayashi, IIZUKA'96, 1996), no mutation by default.
//
// One generation: two distinct parents drawn at random from the population; `children` BLX-α
// children; family = parents + children; the elite of the family and one more chosen by roulette
// from the rest of the family replace the two parents. Stop at the budget's target or after
// `generations` generations. The defaults are the paper's: population 20, 40 children, α = 0.5,
// 100 generations, rank roulette, no mutation.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "optimizers/optimizer.hpp"

namespace beamride::opt {

enum class Roulette { rank, fitness };
enum class Mutation { off, gaussian };
enum class BoundHandling { clamp, reflect };

struct GaOptions {
  std::size_t population = 20;
  std::size_t children = 40;
  double alpha = 0.5;
  std::size_t generations = 100;
  Roulette roulette = Roulette::rank;
  Mutation mutation = Mutation::off;
  double mutation_rate = 0.0;   // per-gene probability; 0 = 1/dimension
  double mutation_sigma = 0.1;  // standard deviation as a fraction of the bound range
  BoundHandling bounds = BoundHandling::clamp;
  std::size_t threads = 0;  // 0 = OpenMP's default; evaluations run in parallel only if thread_safe
};

// One BLX-α child of p1 and p2: gene i uniform in [min − α d, max + α d], d = |p1_i − p2_i|,
// then brought back into [lower, upper] by the bound handling. Exposed for tests.
Vector blx_alpha(const Vector& p1, const Vector& p2, double alpha, const Vector& lower, const Vector& upper,
                 BoundHandling bounds, Rng& rng);

// Brings v into [lo, hi]: clamp, or mirror at the bounds (repeatedly, for far excursions).
double apply_bound(double v, double lo, double hi, BoundHandling bounds);

// How good an individual is, ordered lexicographically (Deb's feasibility rule): feasible points
// (violation 0) by f, infeasible ones by their largest violation; a failed evaluation is
// {inf, inf}, the worst fitness.
struct Fitness {
  double violation = 0.0;
  double f = 0.0;
  bool operator<(const Fitness& o) const {
    return violation < o.violation || (violation == o.violation && f < o.f);
  }
};

// MGG survivor selection over a family: returns {elite, other}, indices into family. The elite
// is the best member (the first on ties); the other is drawn by roulette over the remaining
// members with the uniform u in [0, 1): rank roulette gives rank k (1 = best of the rest, n
// members) weight n + 1 − k; fitness roulette gives feasible members weight f_max − f (f_max the
// worst feasible value among them) and the others 0, uniform when all weights vanish.
// Exposed for tests.
std::pair<std::size_t, std::size_t> mgg_select(const std::vector<Fitness>& family, Roulette roulette,
                                               double u);

// Sees the population after the initial evaluation (generation 0) and after each generation.
using GenerationCallback = std::function<void(std::uint64_t generation, const std::vector<Vector>& population,
                                              const std::vector<Fitness>&)>;

class GeneticAlgorithm final : public Optimizer {
 public:
  explicit GeneticAlgorithm(GaOptions options = {});
  std::string name() const override { return "ga"; }
  const GaOptions& options() const { return options_; }
  void set_generation_callback(GenerationCallback cb) { on_generation_ = std::move(cb); }
  // The start, when given, is the first individual of the initial population; the others are
  // uniform in the bounds (which must be finite).
  Result minimize(const Problem& problem, const Vector& start, Rng& rng) override;

 private:
  GaOptions options_;
  GenerationCallback on_generation_;
};

}  // namespace beamride::opt

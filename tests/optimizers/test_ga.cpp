// The real-coded GA: BLX-α, MGG, reproducibility across thread counts, convergence budgets.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "optimizers/ga.hpp"
#include "optimizers/test_functions.hpp"

namespace beamride::opt {
namespace {

TEST(BlxAlpha, ChildrenLieInTheAlphaExtendedBox) {
  Rng rng(3);
  const Vector lower(3, -100.0), upper(3, 100.0);  // far away: no clamping happens
  const Vector p1{0.0, 1.0, -2.0}, p2{1.0, -1.0, -2.0};
  const double alpha = 0.5;
  int outside_parents = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vector c = blx_alpha(p1, p2, alpha, lower, upper, BoundHandling::clamp, rng);
    for (std::size_t i = 0; i < 3; ++i) {
      const double lo = std::min(p1[i], p2[i]), hi = std::max(p1[i], p2[i]), d = hi - lo;
      ASSERT_GE(c[i], lo - alpha * d);
      ASSERT_LE(c[i], hi + alpha * d);
      if (c[i] < lo || c[i] > hi) ++outside_parents;
    }
  }
  // Genes 0 and 1 are uniform on an interval twice the parents' one: half fall outside it
  // (20000 × 2 × 0.5 = 20000 expected; ±5 % is > 10 standard deviations).
  EXPECT_NEAR(outside_parents, 20000, 1000);
}

TEST(BlxAlpha, BoundHandling) {
  EXPECT_DOUBLE_EQ(apply_bound(1.5, 0, 1, BoundHandling::clamp), 1.0);
  EXPECT_DOUBLE_EQ(apply_bound(1.25, 0, 1, BoundHandling::reflect), 0.75);
  EXPECT_DOUBLE_EQ(apply_bound(-0.25, 0, 1, BoundHandling::reflect), 0.25);
  EXPECT_DOUBLE_EQ(apply_bound(2.25, 0, 1, BoundHandling::reflect), 0.25);  // folded twice
  Rng rng(1);
  for (int k = 0; k < 1000; ++k) {
    const Vector c = blx_alpha({0.9}, {1.0}, 5.0, {0.0}, {1.0}, BoundHandling::reflect, rng);
    ASSERT_GE(c[0], 0.0);
    ASSERT_LE(c[0], 1.0);
  }
}

TEST(Mgg, EliteIsTheBestAndRankRouletteFollowsRanks) {
  const std::vector<Fitness> family{{0, 5.0}, {0, 1.0}, {0, 3.0}, {0, 2.0}, {INFINITY, INFINITY}};
  // The rest after removing the elite (index 1) in rank order: 3 (2.0), 2 (3.0), 0 (5.0), 4 (failed);
  // weights 4, 3, 2, 1 of 10.
  std::vector<int> hits(family.size(), 0);
  const int draws = 10000;
  for (int k = 0; k < draws; ++k) {
    const auto [elite, other] = mgg_select(family, Roulette::rank, (k + 0.5) / draws);
    ASSERT_EQ(elite, 1u);
    ASSERT_NE(other, 1u);
    ++hits[other];
  }
  EXPECT_EQ(hits[3], 4000);
  EXPECT_EQ(hits[2], 3000);
  EXPECT_EQ(hits[0], 2000);
  EXPECT_EQ(hits[4], 1000);
}

TEST(Mgg, FitnessRouletteAndFeasibility) {
  // Infeasible members lose to feasible ones whatever their f (Deb's rule).
  const std::vector<Fitness> family{{0.5, -100.0}, {0, 4.0}, {0, 1.0}, {0, 2.0}};
  std::vector<int> hits(family.size(), 0);
  const int draws = 3000;
  for (int k = 0; k < draws; ++k) {
    const auto [elite, other] = mgg_select(family, Roulette::fitness, (k + 0.5) / draws);
    ASSERT_EQ(elite, 2u);
    ++hits[other];
  }
  // Weights f_max − f over the feasible rest {4.0, 2.0}: 0 and 2; the infeasible one gets 0.
  EXPECT_EQ(hits[3], draws);
}

TEST(Ga, KeepsTheBestAndThePopulationSize) {
  const auto t = make_test_function("rastrigin", 3);
  GaOptions o;
  o.threads = 1;
  GeneticAlgorithm ga(o);
  double best_seen = INFINITY;
  ga.set_callback([&](const EvaluationRecord& r) { best_seen = std::min(best_seen, r.eval.f); });
  std::uint64_t generations = 0;
  double previous_best = INFINITY;
  ga.set_generation_callback(
      [&](std::uint64_t g, const std::vector<Vector>& pop, const std::vector<Fitness>& fit) {
        generations = g;
        ASSERT_EQ(pop.size(), 20u);
        ASSERT_EQ(fit.size(), 20u);
        const double best = std::min_element(fit.begin(), fit.end())->f;
        // The best individual ever evaluated is in the population, so its best never gets worse.
        EXPECT_EQ(best, best_seen);
        EXPECT_LE(best, previous_best);
        previous_best = best;
      });
  Rng rng(11);
  const Result r = ga.minimize(t.problem(), {}, rng);
  EXPECT_EQ(generations, 100u);
  EXPECT_EQ(r.iterations, 100u);
  EXPECT_EQ(r.evaluations, 20u + 100u * 40u);  // the paper's procedure: 20 + 100 × 40
  EXPECT_EQ(r.status, Status::max_iterations);
  EXPECT_EQ(r.f, best_seen);
}

struct History {
  std::vector<Vector> x;
  std::vector<double> f;
  bool operator==(const History&) const = default;
};

History run(std::size_t threads, std::uint64_t seed, Mutation mutation) {
  auto t = make_test_function("ackley", 4);
  Problem p = t.problem();
  EXPECT_TRUE(p.thread_safe);
  GaOptions o;
  o.threads = threads;
  o.generations = 30;
  o.mutation = mutation;
  GeneticAlgorithm ga(o);
  History h;
  ga.set_callback([&](const EvaluationRecord& r) {
    EXPECT_EQ(r.seq, h.f.size());
    h.x.push_back(r.x);
    h.f.push_back(r.eval.f);
  });
  Rng rng(seed);
  ga.minimize(p, {}, rng);
  return h;
}

TEST(Ga, SameSeedSameHistoryWithOneOrTwoThreads) {
  for (Mutation m : {Mutation::off, Mutation::gaussian}) {
    const History one = run(1, 42, m), two = run(2, 42, m), again = run(2, 42, m);
    ASSERT_EQ(one.f.size(), 20u + 30u * 40u);
    EXPECT_TRUE(one == two);  // bit for bit: operator== on doubles
    EXPECT_TRUE(two == again);
    EXPECT_FALSE(one == run(1, 43, m));
  }
}

TEST(Ga, ChildrenAreEvaluatedInParallelWhenAllowed) {
  std::atomic<int> active{0}, most{0};
  Problem p;
  p.dimension = 2;
  p.lower = {-1, -1};
  p.upper = {1, 1};
  p.thread_safe = true;
  p.evaluate = [&](const Vector& x) {
    const int now = ++active;
    int m = most.load();
    while (now > m && !most.compare_exchange_weak(m, now)) {
    }
    volatile double s = 0;
    for (int i = 0; i < 200000; ++i) s = s + 1e-9 * i;  // long enough for the threads to overlap
    --active;
    Evaluation e;
    e.f = x[0] * x[0] + x[1] * x[1];
    return e;
  };
  GaOptions o;
  o.threads = 2;
  o.generations = 3;
  GeneticAlgorithm ga(o);
  Rng rng(1);
  ga.minimize(p, {}, rng);
  EXPECT_EQ(most.load(), 2);
  p.thread_safe = false;
  most = 0;
  ga.minimize(p, {}, rng);
  EXPECT_EQ(most.load(), 1);
}

// Budgets measured over 10 seeds (target 1e-6, default options): sphere 5-D reaches it after
// 7,500 evaluations on average (all seeds), Rastrigin 5-D after 16,400 (9 of 10 seeds). The tests
// allow 400 generations (16,020 evaluations) on the sphere and 1,000 (40,020) on Rastrigin, and
// ask for 8 of 10 and 7 of 10 seeds: a GA that lost the elite or drew biased children would not.
int successes(const std::string& fn, std::size_t generations) {
  int ok = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    GaOptions o;
    o.threads = 1;
    o.generations = generations;
    GeneticAlgorithm ga(o);
    Budget b;
    b.target = 1e-6;
    ga.set_budget(b);
    Rng rng(seed);
    const Result r = ga.minimize(make_test_function(fn, 5).problem(), {}, rng);
    if (r.status == Status::target_reached) {
      EXPECT_LE(r.f, 1e-6);
      ++ok;
    }
  }
  return ok;
}

TEST(Ga, ReachesTheSphereOptimumIn5D) {
  EXPECT_GE(successes("sphere", 400), 8);
}
TEST(Ga, ReachesTheRastriginOptimumIn5D) {
  EXPECT_GE(successes("rastrigin", 1000), 7);
}

TEST(Ga, SurvivesFailedEvaluations) {
  // Fails (throws, or returns NaN) on a third of the box; the optimum (0, 0) is outside it.
  Problem p;
  p.dimension = 2;
  p.lower = {-5, -5};
  p.upper = {5, 5};
  p.evaluate = [](const Vector& x) -> Evaluation {
    if (x[0] > 2) throw std::runtime_error("solver blew up");
    Evaluation e;
    e.f = x[0] < -2 ? std::nan("") : x[0] * x[0] + x[1] * x[1];
    return e;
  };
  GaOptions o;
  o.generations = 200;
  GeneticAlgorithm ga(o);
  int thrown = 0, nan = 0;
  ga.set_callback([&](const EvaluationRecord& r) {
    if (r.eval.status != EvalStatus::failed) return;
    if (r.eval.message == "exception: solver blew up") ++thrown;
    if (r.eval.message == "objective is NaN") ++nan;
  });
  Rng rng(5);
  const Result r = ga.minimize(p, {}, rng);
  EXPECT_GT(thrown, 0);
  EXPECT_GT(nan, 0);
  EXPECT_LT(r.f, 1e-3);
  EXPECT_NE(r.message.find("failed"), std::string::npos);
}

TEST(Ga, StopsAtTheBudget) {
  GeneticAlgorithm ga;
  Budget b;
  b.max_evaluations = 75;  // 20 + 40 + 15: the last generation is cut short
  ga.set_budget(b);
  std::uint64_t n = 0;
  ga.set_callback([&](const EvaluationRecord&) { ++n; });
  Rng rng(1);
  const Result r = ga.minimize(make_test_function("sphere", 2).problem(), {}, rng);
  EXPECT_EQ(r.evaluations, 75u);
  EXPECT_EQ(n, 75u);
  EXPECT_EQ(r.status, Status::max_evaluations);
}

TEST(Ga, StopsAtTheTimeBudget) {
  Problem p = make_test_function("sphere", 2).problem();
  const auto inner = p.evaluate;
  p.evaluate = [inner](const Vector& x) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    return inner(x);
  };
  GaOptions o;
  o.threads = 1;
  GeneticAlgorithm ga(o);
  Budget b;
  b.max_time_s = 0.1;  // the full run would take 4,020 × 0.2 ms = 0.8 s at least
  ga.set_budget(b);
  Rng rng(1);
  const Result r = ga.minimize(p, {}, rng);
  EXPECT_EQ(r.status, Status::max_time);
  EXPECT_LT(r.evaluations, 4020u);
}

TEST(Ga, StartIsTheFirstIndividual) {
  GeneticAlgorithm ga;
  Vector first;
  ga.set_callback([&](const EvaluationRecord& r) {
    if (r.seq == 0) first = r.x;
  });
  Rng rng(1);
  ga.minimize(make_test_function("sphere", 2).problem(), {0.25, 9.0}, rng);
  EXPECT_EQ(first, (Vector{0.25, 5.12}));  // clamped to the bounds
}

TEST(Ga, RejectsUnboundedProblemsAndBadOptions) {
  Problem p = make_test_function("sphere", 2).problem();
  p.upper.clear();
  Rng rng(1);
  GeneticAlgorithm ga;
  EXPECT_THROW(ga.minimize(p, {}, rng), std::invalid_argument);
  GaOptions o;
  o.population = 1;
  EXPECT_THROW(GeneticAlgorithm{o}, std::invalid_argument);
}

}  // namespace
}  // namespace beamride::opt

// The Ipopt adapter: HS071 and Rosenbrock, failures, budgets, options.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "optimizers/ipopt_adapter.hpp"
#include "optimizers/test_functions.hpp"

namespace beamride::opt {
namespace {

TEST(Ipopt, SolvesHs071) {
  const auto t = make_test_function("hs071", 4);
  for (auto fd : {FiniteDifference::central, FiniteDifference::forward}) {
    IpoptOptions o;
    o.gradient = fd;
    IpoptOptimizer ip(o);
    Rng rng(1);
    const Result r = ip.minimize(t.problem(), {1, 5, 5, 1}, rng);  // the Ipopt example's start
    EXPECT_EQ(r.status, Status::converged) << r.message;
    // f* = 17.014017: Ipopt's tol 1e-8 on the KKT error, with difference gradients accurate to
    // ~1e-10 (central) or ~1e-8 (forward), gives f to better than 1e-6.
    EXPECT_NEAR(r.f, 17.014017, 1e-6);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(r.x[i], t.x_opt[i], 1e-4);
  }
}

TEST(Ipopt, ConcurrentSolvesAreSafe) {
  // MUMPS is not thread-safe; the adapter serialises solves. Two threads at once get the
  // results of one alone.
  const auto t = make_test_function("hs071", 4);
  auto solve = [&] {
    IpoptOptimizer ip({});
    Rng rng(1);
    return ip.minimize(t.problem(), {1, 5, 5, 1}, rng);
  };
  const Result alone = solve();
  Result a, b;
  std::thread t1([&] { a = solve(); }), t2([&] { b = solve(); });
  t1.join();
  t2.join();
  EXPECT_EQ(a.x, alone.x);
  EXPECT_EQ(b.x, alone.x);
  EXPECT_EQ(a.evaluations, alone.evaluations);
}

TEST(Ipopt, SolvesRosenbrock) {
  IpoptOptimizer ip({});
  Rng rng(1);
  const Result r = ip.minimize(make_test_function("rosenbrock", 4).problem(), {-1.2, 1.0, -1.2, 1.0}, rng);
  EXPECT_EQ(r.status, Status::converged) << r.message;
  EXPECT_LT(r.f, 1e-10);
  for (double xi : r.x) EXPECT_NEAR(xi, 1.0, 1e-5);
}

TEST(Ipopt, SurvivesFailedEvaluations) {
  // Every point with x0 > 1.3 fails: Ipopt's long first steps land there and must be cut back.
  Problem p = make_test_function("rosenbrock", 2).problem();
  p.evaluate = [](const Vector& x) -> Evaluation {
    if (x[0] > 1.3) throw std::runtime_error("out of the model's range");
    Evaluation e;
    e.f = 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
    return e;
  };
  int failed = 0;
  IpoptOptimizer ip({});
  ip.set_callback([&](const EvaluationRecord& r) { failed += r.eval.status == EvalStatus::failed; });
  Rng rng(1);
  const Result r = ip.minimize(p, {-1.2, 1.0}, rng);
  EXPECT_GT(failed, 0);
  EXPECT_EQ(r.status, Status::converged) << r.message;
  EXPECT_NEAR(r.x[0], 1.0, 1e-5);
}

TEST(Ipopt, BudgetsAndIterationLimit) {
  const auto p = make_test_function("rosenbrock", 4).problem();
  {
    IpoptOptions o;
    o.max_iter = 3;
    IpoptOptimizer ip(o);
    Rng rng(1);
    EXPECT_EQ(ip.minimize(p, {-1.2, 1.0, -1.2, 1.0}, rng).status, Status::max_iterations);
  }
  {
    IpoptOptimizer ip({});
    Budget b;
    b.max_evaluations = 40;
    ip.set_budget(b);
    std::uint64_t n = 0;
    ip.set_callback([&](const EvaluationRecord&) { ++n; });
    Rng rng(1);
    const Result r = ip.minimize(p, {-1.2, 1.0, -1.2, 1.0}, rng);
    EXPECT_EQ(r.status, Status::max_evaluations);
    EXPECT_LE(r.evaluations, 40u);
    EXPECT_EQ(n, r.evaluations);
  }
}

TEST(Ipopt, OptionsPassThrough) {
  IpoptOptions o;
  o.options["mu_strategy"] = std::string("adaptive");
  o.options["max_cpu_time"] = 100.0;
  o.options["limited_memory_max_history"] = std::int64_t{4};
  IpoptOptimizer ip(o);
  Rng rng(1);
  EXPECT_EQ(ip.minimize(make_test_function("sphere", 3).problem(), {1, 2, 3}, rng).status, Status::converged);
  EXPECT_EQ(ipopt_option_problem("mu_strategy", std::string("adaptive")), "");
  EXPECT_NE(ipopt_option_problem("no_such_option", std::int64_t{1}), "");
  EXPECT_NE(ipopt_option_problem("mu_strategy", std::string("sometimes")), "");
  o.options["no_such_option"] = 1.0;
  IpoptOptimizer bad(o);
  EXPECT_THROW(bad.minimize(make_test_function("sphere", 3).problem(), {1, 2, 3}, rng),
               std::invalid_argument);
}

TEST(Ipopt, CallbackExceptionsPropagate) {
  IpoptOptimizer ip({});
  ip.set_callback([](const EvaluationRecord& r) {
    if (r.seq == 5) throw std::runtime_error("interrupted");
  });
  Rng rng(1);
  EXPECT_THROW(ip.minimize(make_test_function("sphere", 3).problem(), {1, 2, 3}, rng), std::runtime_error);
}

}  // namespace
}  // namespace beamride::opt

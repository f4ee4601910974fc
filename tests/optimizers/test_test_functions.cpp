// The test functions: known optima, analytic gradients against differences.
#include <gtest/gtest.h>

#include <cmath>

#include "optimizers/test_functions.hpp"

namespace beamride::opt {
namespace {

TEST(TestFunctions, KnownOptima) {
  for (const auto& name : test_function_names()) {
    SCOPED_TRACE(name);
    const std::size_t n = name == "hs071" ? 4 : 3;
    const auto t = make_test_function(name, n);
    const Evaluation e = t.evaluate(t.x_opt);
    // x_opt is rounded to 10 digits for HS071 and Styblinski–Tang: f agrees to ~1e-9.
    EXPECT_NEAR(e.f, t.f_opt, 1e-8);
    for (double g : e.constraints) EXPECT_LE(std::abs(g), 1e-7);
  }
  EXPECT_NEAR(make_test_function("styblinski_tang", 2).f_opt, -78.33233140754282, 1e-10);
}

TEST(TestFunctions, AnalyticGradientsMatchDifferences) {
  for (const auto& name : test_function_names()) {
    SCOPED_TRACE(name);
    const auto t = make_test_function(name, name == "hs071" ? 4 : 3);
    const Vector x = name == "hs071" ? Vector{1.5, 4.0, 3.5, 1.2} : Vector{0.3, -0.7, 1.1};
    const Vector g = t.gradient(x);
    for (std::size_t i = 0; i < x.size(); ++i) {
      Vector a = x, b = x;
      const double h = 1e-6;
      a[i] += h;
      b[i] -= h;
      const double fd = (t.evaluate(a).f - t.evaluate(b).f) / (2 * h);
      EXPECT_NEAR(g[i], fd, 1e-5 * std::max(1.0, std::abs(fd)));  // central differences: O(h²) + rounding
    }
  }
}

TEST(TestFunctions, UnknownNameAndBadDimension) {
  EXPECT_THROW(make_test_function("himmelblau", 2), std::invalid_argument);
  EXPECT_THROW(make_test_function("hs071", 3), std::invalid_argument);
  EXPECT_THROW(make_test_function("rosenbrock", 1), std::invalid_argument);
}

}  // namespace
}  // namespace beamride::opt

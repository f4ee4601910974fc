// Standard test problems with their known optima, for the optimizer_benchmark study kind and the
// tests. Definitions and optima: Jamil & Yang, "A literature survey of benchmark functions for
// global optimisation problems" (2013); HS071 is problem 71 of Hock & Schittkowski (1981), the
// example problem of the Ipopt documentation.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "optimizers/optimizer.hpp"

namespace beamride::opt {

struct TestFunction {
  std::string name;
  std::size_t dimension = 0;
  Vector lower, upper;  // the customary search domain
  double f_opt = 0.0;   // known global minimum
  Vector x_opt;         // one minimiser
  std::size_t constraint_count = 0, equality_count = 0;
  std::function<Evaluation(const Vector&)> evaluate;  // f and constraints
  std::function<Vector(const Vector&)> gradient;      // analytic gradient of f
  // The problem on the customary domain, thread-safe; analytic_gradient fills Problem::gradient.
  Problem problem(bool analytic_gradient = false) const;
};

// sphere, rosenbrock, rastrigin, ackley, griewank, styblinski_tang (any dimension >= 1;
// rosenbrock >= 2), hs071 (dimension 4, one inequality and one equality constraint).
// Throws std::invalid_argument for an unknown name or a dimension the function does not take.
TestFunction make_test_function(const std::string& name, std::size_t dimension);
std::vector<std::string> test_function_names();

}  // namespace beamride::opt

// The registry: specs to optimizers, errors naming the JSON path, the listing. The generated schema is
// checked against the parsing in tests/studies/test_optimizer_schema.cpp (it needs the validator).
#include <gtest/gtest.h>

#include <cmath>

#include "optimizers/ga.hpp"
#include "optimizers/ipopt_adapter.hpp"
#include "optimizers/nlopt_adapter.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/test_functions.hpp"

namespace beamride::opt {
namespace {

using nlohmann::json;

TEST(Registry, BuildsEachKindWithItsOptionsAndBudget) {
  auto ga = make_optimizer(json::parse(
      R"({"kind": "ga", "population": 30, "children": 10, "alpha": 0.3, "generations": 7,
          "roulette": "fitness", "mutation": "gaussian", "bounds": "reflect", "max_evals": 99, "target": -1})"));
  const auto& g = dynamic_cast<const GeneticAlgorithm&>(*ga).options();
  EXPECT_EQ(g.population, 30u);
  EXPECT_EQ(g.children, 10u);
  EXPECT_EQ(g.alpha, 0.3);
  EXPECT_EQ(g.generations, 7u);
  EXPECT_EQ(g.roulette, Roulette::fitness);
  EXPECT_EQ(g.mutation, Mutation::gaussian);
  EXPECT_EQ(g.bounds, BoundHandling::reflect);
  EXPECT_EQ(ga->budget().max_evaluations, 99u);
  EXPECT_EQ(ga->budget().target, -1.0);

  auto nl = make_optimizer(json::parse(R"({"kind": "nlopt", "algorithm": "LN_COBYLA", "max_evals": 200})"));
  EXPECT_EQ(dynamic_cast<const NloptOptimizer&>(*nl).options().algorithm, "LN_COBYLA");
  EXPECT_EQ(nl->budget().max_evaluations, 200u);

  auto ip = make_optimizer(
      json::parse(R"({"kind": "ipopt", "max_iter": 200, "options": {"mu_strategy": "adaptive"}})"));
  const auto& io = dynamic_cast<const IpoptOptimizer&>(*ip).options();
  EXPECT_EQ(io.max_iter, 200);
  EXPECT_EQ(std::get<std::string>(io.options.at("mu_strategy")), "adaptive");

  // Defaults are the paper's GA.
  const auto def = make_optimizer(json{{"kind", "ga"}});
  const auto& d = dynamic_cast<const GeneticAlgorithm&>(*def).options();
  EXPECT_EQ(d.population, 20u);
  EXPECT_EQ(d.children, 40u);
  EXPECT_EQ(d.alpha, 0.5);
  EXPECT_EQ(d.generations, 100u);
  EXPECT_EQ(d.mutation, Mutation::off);
}

SpecError error_of(const std::string& spec, const std::string& base = "/variants/2/optimizer") {
  try {
    make_optimizer(json::parse(spec), base);
  } catch (const SpecError& e) {
    return e;
  }
  ADD_FAILURE() << "no SpecError for " << spec;
  return SpecError("", "", "");
}

// Which optimizers take constraints themselves (pulse_design's "auto" gives the others a penalty):
// for NLopt, what NLopt itself accepts; the list is its documentation's.
TEST(Registry, TakesConstraintsAsNloptSays) {
  EXPECT_TRUE(takes_constraints(json{{"kind", "ga"}}));
  EXPECT_TRUE(takes_constraints(json{{"kind", "ipopt"}}));
  EXPECT_FALSE(takes_constraints(json{{"kind", "dlib"}}));
  EXPECT_TRUE(takes_constraints(json{{"kind", "nlopt"}}));  // the default algorithm, LN_COBYLA
  for (const char* a : {"LN_COBYLA", "GN_ISRES", "LD_MMA", "LD_CCSAQ", "LD_SLSQP", "GN_ORIG_DIRECT",
                        "GN_ORIG_DIRECT_L", "AUGLAG", "LN_AUGLAG", "LD_AUGLAG_EQ"})
    EXPECT_TRUE(takes_constraints(json{{"kind", "nlopt"}, {"algorithm", a}})) << a;
  for (const char* a :
       {"LN_BOBYQA", "LN_NELDERMEAD", "LN_SBPLX", "GN_DIRECT_L", "GN_CRS2_LM", "LD_LBFGS", "GN_ESCH"})
    EXPECT_FALSE(takes_constraints(json{{"kind", "nlopt"}, {"algorithm", a}})) << a;
}

TEST(Registry, ErrorsNameTheJsonPath) {
  auto e = error_of(R"({"kind": "nlopt", "algorithm": "LN_COBLYA"})");
  EXPECT_EQ(e.path, "/variants/2/optimizer/algorithm");
  EXPECT_NE(e.expected.find("LN_COBYLA"), std::string::npos);  // the valid names are listed
  EXPECT_NE(e.found.find("LN_COBLYA"), std::string::npos);

  e = error_of(R"({"kind": "ga", "populaton": 20})");
  EXPECT_EQ(e.path, "/variants/2/optimizer/populaton");
  EXPECT_NE(e.expected.find("population"), std::string::npos);

  EXPECT_EQ(error_of(R"({"kind": "ga", "population": 1})").path, "/variants/2/optimizer/population");
  EXPECT_EQ(error_of(R"({"kind": "ga", "population": 20.5})").path, "/variants/2/optimizer/population");
  EXPECT_EQ(error_of(R"({"kind": "ga", "roulette": "tournament"})").path, "/variants/2/optimizer/roulette");
  EXPECT_EQ(error_of(R"({"kind": "ga", "alpha": "0.5"})").path, "/variants/2/optimizer/alpha");
  EXPECT_EQ(error_of(R"({"kind": "cmaes"})").path, "/variants/2/optimizer/kind");
  EXPECT_EQ(error_of(R"({"population": 3})").path, "/variants/2/optimizer/kind");
  EXPECT_EQ(error_of(R"([1, 2])").path, "/variants/2/optimizer");
  EXPECT_EQ(error_of(R"({"kind": "nlopt"})").path, "/variants/2/optimizer/algorithm");
  EXPECT_EQ(error_of(R"({"kind": "nlopt", "algorithm": "GD_STOGO"})").path,
            nlopt_algorithm_available("GD_STOGO") ? "" : "/variants/2/optimizer/algorithm");
  EXPECT_EQ(error_of(R"({"kind": "ipopt", "options": {"mu_stratgy": "adaptive"}})").path,
            "/variants/2/optimizer/options/mu_stratgy");
  EXPECT_EQ(error_of(R"({"kind": "ipopt", "options": {"max_iter": 3}})").path,
            "/variants/2/optimizer/options/max_iter");
  EXPECT_EQ(error_of(R"({"kind": "ipopt", "max_iter": -1})", "").path, "/max_iter");
  const std::string what = error_of(R"({"kind": "ga", "alpha": -1})").what();
  EXPECT_EQ(what, "/variants/2/optimizer/alpha: expected a number >= 0, found -1");
}

// An unknown kind, option or algorithm name comes with the nearest known ones.
TEST(Registry, UnknownNamesSuggestTheNearest) {
  EXPECT_NE(error_of(R"({"kind": "nlpot"})").found.find(R"((did you mean "nlopt"?))"), std::string::npos);
  EXPECT_NE(error_of(R"({"kind": "ga", "populaton": 20})").found.find(R"((did you mean "population"?))"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"kind": "nlopt", "algorithm": "LN_COBLYA"})").found.find(R"(did you mean "LN_COBYLA")"),
      std::string::npos);
  EXPECT_EQ(error_of(R"({"kind": "cmaes"})").found.find("did you mean"), std::string::npos);  // none near
}

TEST(Registry, ListingHasEveryOptionWithItsDefault) {
  const auto& kinds = optimizer_kinds();
  ASSERT_EQ(kinds.size(), 4u);  // ga, nlopt, ipopt, dlib
  for (const auto& k : kinds)
    for (const auto& o : k.options) {
      EXPECT_FALSE(o.description.empty()) << k.kind << "." << o.name;
      EXPECT_TRUE(!o.default_value.is_null() || !o.default_text.empty()) << k.kind << "." << o.name;
      // Each default must itself be accepted.
      if (!o.default_value.is_null() && o.name != "kind" && !(o.name == "local_algorithm")) {
        json spec{{"kind", k.kind}, {o.name, o.default_value}};
        if (k.kind == "nlopt") spec["algorithm"] = "LN_COBYLA";
        // dlib needs a budget: the other one when the default of one (0, none) is probed.
        if (k.kind == "dlib") spec[o.name == "max_evals" ? "max_time_s" : "max_evals"] = 10;
        EXPECT_NO_THROW(check_optimizer_spec(spec)) << spec.dump();
      }
    }
}

// Every option of the table reaches the field it is declared for (values chosen unlike the defaults).
TEST(Registry, EveryOptionReachesItsField) {
  auto ga = make_optimizer(json::parse(
      R"({"kind": "ga", "mutation_rate": 0.25, "mutation_sigma": 0.3, "threads": 3, "max_time_s": 7.5})"));
  const auto& g = dynamic_cast<const GeneticAlgorithm&>(*ga).options();
  EXPECT_EQ(g.mutation_rate, 0.25);
  EXPECT_EQ(g.mutation_sigma, 0.3);
  EXPECT_EQ(g.threads, 3u);
  EXPECT_EQ(ga->budget().max_time_s, 7.5);

  auto nl = make_optimizer(json::parse(
      R"({"kind": "nlopt", "algorithm": "GN_MLSL", "ftol_rel": 1e-3, "ftol_abs": 2e-3, "xtol_rel": 3e-3,
          "xtol_abs": 4e-3, "stopval": -5, "initial_step": 0.6, "population": 7, "local_algorithm": "LN_SBPLX",
          "local_ftol_rel": 8e-3, "local_xtol_rel": 9e-3, "local_max_evals": 10, "gradient": "central",
          "fd_step": 1e-4, "on_failure": "stop", "failure_value": 99, "constraint_tol": 1e-5})"));
  const auto& n = dynamic_cast<const NloptOptimizer&>(*nl).options();
  EXPECT_EQ(n.algorithm, "GN_MLSL");
  EXPECT_EQ(n.ftol_rel, 1e-3);
  EXPECT_EQ(n.ftol_abs, 2e-3);
  EXPECT_EQ(n.xtol_rel, 3e-3);
  EXPECT_EQ(n.xtol_abs, 4e-3);
  EXPECT_EQ(n.stopval, -5.0);
  EXPECT_EQ(n.initial_step, 0.6);
  EXPECT_EQ(n.population, 7u);
  EXPECT_EQ(n.local_algorithm, "LN_SBPLX");
  EXPECT_EQ(n.local_ftol_rel, 8e-3);
  EXPECT_EQ(n.local_xtol_rel, 9e-3);
  EXPECT_EQ(n.local_max_evals, 10);
  EXPECT_EQ(n.gradient, FiniteDifference::central);
  EXPECT_EQ(n.fd_step, 1e-4);
  EXPECT_EQ(n.on_failure, NloptFailure::stop);
  EXPECT_EQ(n.failure_value, 99.0);
  EXPECT_EQ(n.constraint_tol, 1e-5);
  // null means "none" where that is the default.
  const auto none = make_optimizer(json::parse(R"({"kind": "nlopt", "algorithm": "LN_SBPLX", "stopval": null,
                                                   "target": null})"));
  EXPECT_EQ(dynamic_cast<const NloptOptimizer&>(*none).options().stopval, -HUGE_VAL);
  EXPECT_EQ(none->budget().target, -HUGE_VAL);

  auto ip = make_optimizer(json::parse(
      R"({"kind": "ipopt", "tol": 1e-5, "acceptable_tol": 1e-3, "gradient": "forward", "fd_step": 1e-6,
          "print_level": 5, "options": {"mu_strategy": "adaptive", "max_soc": 3, "bound_push": 0.02}})"));
  const auto& i = dynamic_cast<const IpoptOptimizer&>(*ip).options();
  EXPECT_EQ(i.tol, 1e-5);
  EXPECT_EQ(i.acceptable_tol, 1e-3);
  EXPECT_EQ(i.gradient, FiniteDifference::forward);
  EXPECT_EQ(i.fd_step, 1e-6);
  EXPECT_EQ(i.print_level, 5);
  EXPECT_EQ(std::get<std::int64_t>(i.options.at("max_soc")), 3);
  EXPECT_EQ(std::get<double>(i.options.at("bound_push")), 0.02);
}

// The listed defaults are the options structs' defaults, which the adapters document.
TEST(Registry, ListedDefaultsAreTheAdaptersDefaults) {
  auto listed = [](const std::string& kind, const std::string& option) {
    for (const auto& k : optimizer_kinds())
      for (const auto& o : k.options)
        if (k.kind == kind && o.name == option) return o;
    ADD_FAILURE() << kind << "." << option << " is not listed";
    return OptionInfo{};
  };
  EXPECT_EQ(listed("ga", "population").default_value, 20);
  EXPECT_EQ(listed("ga", "roulette").default_value, "rank");
  EXPECT_EQ(listed("nlopt", "gradient").default_value, "forward");
  EXPECT_EQ(listed("ipopt", "gradient").default_value, "central");
  EXPECT_EQ(listed("ipopt", "max_iter").default_value, 3000);
  EXPECT_EQ(listed("nlopt", "local_xtol_rel").default_value, 1e-6);
  EXPECT_TRUE(listed("nlopt", "algorithm").required);
  EXPECT_EQ(listed("nlopt", "algorithm").default_text, "required");
  EXPECT_EQ(listed("nlopt", "stopval").default_text, "none");  // -HUGE_VAL is listed as "none"
  EXPECT_TRUE(listed("nlopt", "stopval").default_value.is_null());
  EXPECT_EQ(listed("ga", "mutation_rate").maximum, 1.0);
  EXPECT_TRUE(listed("ipopt", "tol").exclusive_minimum);
}

TEST(Registry, RegistryBuiltNloptMatchesTheAdapter) {
  const auto p = make_test_function("rosenbrock", 3).problem();
  auto a =
      make_optimizer(json::parse(R"({"kind": "nlopt", "algorithm": "LN_NELDERMEAD", "max_evals": 300})"));
  NloptOptions direct;
  direct.algorithm = "LN_NELDERMEAD";
  NloptOptimizer b(direct);
  Budget budget;
  budget.max_evaluations = 300;
  b.set_budget(budget);
  Rng r1(9), r2(9);
  const Result ra = a->minimize(p, {0, 0, 0}, r1), rb = b.minimize(p, {0, 0, 0}, r2);
  EXPECT_EQ(ra.x, rb.x);
  EXPECT_EQ(ra.evaluations, 300u);
}

}  // namespace
}  // namespace beamride::opt

// The optimizer spec's schema is generated from the optimizer table (optimizers/registry.cpp), which
// the parsing reads too: the schema that `beamride validate` applies and the parser must accept the
// same specs and refuse the others at the same JSON path. Probed over every option of every kind.
#include <gtest/gtest.h>

#include "optimizers/nlopt_adapter.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/test_functions.hpp"
#include "studies/contract/kind.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"

using namespace beamride;
using nlohmann::json;

namespace {

// Values an option of the given description might be given: its default, each choice and one
// more, its bounds and beyond them, and values of every other JSON type.
std::vector<json> probes(const opt::OptionInfo& o) {
  std::vector<json> v = {nullptr,        true,          "x",           "", 0, 1, -1, 0.5, 2.5, 13, 1e300,
                         json::object(), json::array(), json{{"a", 1}}};
  if (!o.default_value.is_null()) v.push_back(o.default_value);
  for (const auto& c : o.choices) v.push_back(c);
  for (auto bound : {o.minimum, o.maximum})
    if (bound)
      for (double d : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
        v.push_back(*bound + d);
        if (d == std::floor(d)) v.push_back(static_cast<std::int64_t>(*bound + d));
      }
  return v;
}

// The option a path points at: "/optimizer/alpha" -> "alpha".
std::string option_at(const std::string& path) {
  const std::string prefix = "/optimizer/";
  return path.rfind(prefix, 0) == 0 ? path.substr(prefix.size()) : "";
}

// The spec of kind with option set to value (and the options the kind requires).
json spec_with(const std::string& kind, const std::string& option, const json& value) {
  json s{{"kind", kind}};
  if (kind == "nlopt") s["algorithm"] = "LN_COBYLA";
  // dlib's search never stops by itself: it needs a budget (probed on its own below).
  if (kind == "dlib" && option != "max_evals" && option != "max_time_s") s["max_evals"] = 10;
  s[option] = value;
  return s;
}

}  // namespace

TEST(OptimizerSchema, SchemaAndParserAcceptTheSameSpecs) {
  const json& schema = studies::embedded_schema("optimizer.schema.json");
  EXPECT_EQ(schema, opt::optimizer_spec_schema());
  std::size_t probed = 0, refused = 0;
  auto compare = [&](const json& spec) {
    SCOPED_TRACE(spec.dump());
    ++probed;
    const auto issues = studies::validate(schema, spec, "/optimizer");
    std::string parser_path;
    bool parser_ok = true;
    try {
      opt::check_optimizer_spec(spec, "/optimizer");
    } catch (const opt::SpecError& e) {
      parser_ok = false;
      parser_path = e.path;
    }
    if (parser_ok) {
      // The parser takes null for "none" where that is the default (target, stopval,
      // failure_value); a study file cannot write it: its schema wants a number there.
      if (issues.empty()) return;
      const std::string option = option_at(issues.front().path);
      const bool null_for_none = issues.size() == 1 && spec.contains(option) && spec[option].is_null();
      EXPECT_TRUE(null_for_none) << issues.front().to_string();
      return;
    }
    ++refused;
    if (issues.empty()) {
      // Only what a schema cannot know: an algorithm this NLopt build lacks, Ipopt's own options;
      // and an integer written with a fraction part (20.0), which JSON Schema's "integer" allows and
      // the parser refuses (both run when a study is validated, so the study is refused either way).
      const bool not_built = spec.contains("algorithm") && spec["algorithm"].is_string() &&
                             !opt::nlopt_algorithm_available(spec["algorithm"].get<std::string>());
      const bool local_not_built =
          spec.contains("local_algorithm") && spec["local_algorithm"].is_string() &&
          !spec["local_algorithm"].get<std::string>().empty() &&
          !opt::nlopt_algorithm_available(spec["local_algorithm"].get<std::string>());
      const std::string option = option_at(parser_path);
      const bool integral_float = spec.contains(option) && spec[option].is_number_float();
      EXPECT_TRUE(not_built || local_not_built || integral_float ||
                  parser_path.rfind("/optimizer/options/", 0) == 0)
          << "the parser refuses at " << parser_path << " what the schema accepts";
      return;
    }
    bool same_path = false;
    for (const auto& i : issues) same_path = same_path || i.path == parser_path;
    EXPECT_TRUE(same_path) << "parser: " << parser_path << ", schema: " << issues.front().to_string();
  };
  for (const auto& kind : opt::optimizer_kinds()) {
    for (const auto& kind_value : std::vector<json>{kind.kind, "cmaes", 3, nullptr})
      compare(json{{"kind", kind_value}});
    compare(spec_with(kind.kind, "no_such_option", 1));
    for (const auto& other : opt::optimizer_kinds())
      for (const auto& o : other.options) {
        if (o.name == "kind") continue;
        for (const auto& v : probes(o)) compare(spec_with(kind.kind, o.name, v));
      }
  }
  compare(json{{"kind", "nlopt"}});  // the algorithm is required
  compare(json{{"kind", "dlib"}});   // a budget is required
  compare(json{{"kind", "dlib"}, {"max_evals", 0}});
  compare(json{{"kind", "dlib"}, {"max_time_s", 0}});
  compare(json{{"kind", "dlib"}, {"max_time_s", 5}});
  compare(json::array({1, 2}));
  compare(json{{"kind", "ipopt"}, {"options", {{"mu_strategy", "adaptive"}}}});
  compare(json{{"kind", "ipopt"}, {"options", {{"mu_stratgy", "adaptive"}}}});
  EXPECT_GT(probed, 2000u);
  EXPECT_GT(refused, probed / 2);
}

// The benchmark kind's schema lists exactly the test functions of optimizers/test_functions.cpp.
TEST(OptimizerSchema, BenchmarkFunctionsAreTheTestFunctions) {
  const json& schema = studies::embedded_schema("optimizer_benchmark.schema.json");
  EXPECT_EQ(schema["properties"]["function"]["enum"].get<std::vector<std::string>>(),
            opt::test_function_names());
}

// "Did you mean" through build/beamride, one case per class of name: an unknown study kind, field, enum
// value, optimizer kind and algorithm, vehicle, data-map, map builder, subcommand and flag. Each exits
// with status 2 and its message names the nearest allowed name; nothing is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/cli_helpers.hpp"

using beamride::testing::run_beamride;
using beamride::testing::TempDir;
using beamride::testing::write_file;

namespace {
// A flight study on the given map with the given controller, `extra` added to its top level.
std::string flight(const std::string& map = "studies/vehicles/type200-ray.map.json",
                   const std::string& controller = R"({"kind": "fixed"})", const std::string& extra = "") {
  return R"({"name": "f", "kind": "flight", "vehicle": "type200", "map": ")" + map +
         R"(", "stop": {"duration_s": 1}, "controller": )" + controller + R"(, "seeds": [1])" + extra + "}";
}
}  // namespace

TEST(DidYouMean, EveryClassOfUnknownNameSuggestsTheNearest) {
  struct Case {
    const char* what;
    std::string study;              // written to s.json when not empty
    std::vector<std::string> args;  // the command
    std::string suggestion;
  } cases[] = {
      {"kind", R"({"name": "f", "kind": "fligth"})", {"validate", "s.json"}, R"(did you mean "flight"?)"},
      {"field",
       flight("studies/vehicles/type200-ray.map.json", R"({"kind": "fixed"})", R"(, "seeeds": [1])"),
       {"validate", "s.json"},
       R"(did you mean "seeds"?)"},
      {"enum value",
       flight("studies/vehicles/type200-ray.map.json", R"({"kind": "fixd"})"),
       {"validate", "s.json"},
       R"(did you mean "fixed"?)"},
      {"optimizer kind",
       flight("studies/vehicles/type200-ray.map.json",
              R"({"kind": "optimized", "optimizer": {"kind": "nlpot"}})"),
       {"validate", "s.json"},
       R"(did you mean "nlopt"?)"},
      {"optimizer algorithm",
       flight("studies/vehicles/type200-ray.map.json",
              R"({"kind": "optimized", "optimizer": {"kind": "nlopt", "algorithm": "LN_COBYL"}})"),
       {"validate", "s.json"},
       R"(did you mean "LN_COBYLA"?)"},
      {"optimizer listing", "", {"optimizers", "nlop"}, R"(did you mean "nlopt"?)"},
      {"vehicle",
       R"({"name": "p", "kind": "single_pulse", "vehicle": "type2000"})",
       {"validate", "s.json"},
       R"(did you mean "type200")"},
      {"map",
       flight("studies/vehicles/type200-ray.map.jsn"),
       {"validate", "s.json"},
       R"(did you mean "studies/vehicles/type200-ray.map.json"?)"},
      {"map builder",
       "",
       {"datamap", "build", "--builder", "ray-impuls", "--vehicle", "type200", "-o", "m.json"},
       R"(did you mean "ray-impulse"?)"},
      {"subcommand", "", {"valdiate", "s.json"}, R"(did you mean "validate"?)"},
      {"nested subcommand", "", {"datamap", "buld"}, R"(did you mean "build"?)"},
      {"flag", "", {"run", "s.json", "--jbos", "2"}, R"(did you mean "--jobs"?)"},
  };
  for (const Case& c : cases) {
    TempDir dir;
    if (!c.study.empty()) write_file(dir.path / "s.json", c.study);
    const auto r = run_beamride(c.args, dir.path);
    EXPECT_EQ(r.status, 2) << c.what << "\n" << r.err;
    EXPECT_NE(r.err.find(c.suggestion), std::string::npos) << c.what << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path / "m.json")) << c.what;
    EXPECT_FALSE(std::filesystem::exists(dir.path / "results.db")) << c.what;
  }
}

// A name near nothing gets no suggestion, only the list of what is allowed.
TEST(DidYouMean, NothingNearSuggestsNothing) {
  TempDir dir;
  write_file(dir.path / "s.json", R"({"name": "f", "kind": "zzzzzz"})");
  auto r = run_beamride({"validate", "s.json"}, dir.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("single_pulse"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
  r = run_beamride({"qqqqqqq"}, dir.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
}

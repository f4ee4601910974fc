// The sedov case's `refinement` object through `beamride cfd`: a 2-D run end to end (summary fields of
// the uniform run plus the forest's size), and bad refinement input refused with exit status 2 naming
// the field, nothing written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "tests/support/cli_helpers.hpp"

namespace beamride {
namespace {

namespace fs = std::filesystem;
using testing::run_beamride;
using testing::TempDir;
using testing::write_file;

const std::string kSedov2d =
    R"("case": "sedov", "cells": [64, 64, 1], "box": [[-0.5, 0.5], [-0.5, 0.5], [0, 1]], "energy": 1,
 "rho": 1, "p_ambient": 1e-3, "t_end": 0.02, "cfl": 0.4, "shock_fix": false)";

TEST(AmrCli, SedovWithRefinementWritesTheForestSummary) {
  TempDir d;
  write_file(
      d.path / "case.json",
      "{" + kSedov2d +
          R"(, "refinement": {"max_level": 2, "min_level": 1, "patch": 8, "threshold": 0.2, "regrid_every": 2}})");
  const auto r = run_beamride({"cfd", "case.json", "--out", "out"}, d.path);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const auto s = nlohmann::json::parse(testing::read_file(d.path / "out" / "summary.json"));
  const auto& f = s["refinement"];
  EXPECT_EQ(f["dim"], 2);
  EXPECT_EQ(f["trees"][0], 2);  // 64 = 2 trees x 8 cells x 2^2
  EXPECT_DOUBLE_EQ(f["finest_spacing_m"].get<double>(), 1.0 / 64);
  EXPECT_DOUBLE_EQ(f["uniform_cells"].get<double>(), 64.0 * 64.0);
  EXPECT_GT(f["cells_max"].get<long>(), 0);
  EXPECT_LE(f["cells_max"].get<long>(), 64 * 64);
  EXPECT_LE(f["cells_mean"].get<double>(), f["cells_max"].get<double>());
  EXPECT_NEAR(f["cells_ratio_max"].get<double>(), f["cells_max"].get<double>() / 4096.0, 1e-12);
  EXPECT_NEAR(s["energy_relative_change"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(s["energy_deposited_J"].get<double>(), 1.0, 1e-12);
  EXPECT_GT(s["shock_radius_m"].get<double>(), 0.1);
  EXPECT_LT(s["shock_radius_m"].get<double>(), 0.2);
  EXPECT_TRUE(fs::exists(d.path / "out" / "profile.csv"));
  EXPECT_FALSE(fs::exists(d.path / "out" / "flow.vtk"));
  EXPECT_NE(r.out.find("shock radius"), std::string::npos) << r.out;
}

struct BadRefinement {
  std::string refinement, field;
};

TEST(AmrCli, BadRefinementExitsTwoNamingTheField) {
  const BadRefinement cases[] = {
      {R"({"max_level": 13})", "/refinement/max_level"},
      {R"({"max_level": 1, "min_level": 2})", "/refinement/min_level"},
      {R"({"max_level": 1, "patch": 7})", "/refinement/patch"},
      {R"({"max_level": 1, "patch": 2})", "/refinement/patch"},
      {R"({"max_level": 1, "threshold": 0})", "/refinement/threshold"},
      {R"({"max_level": 1, "threshold": -0.5})", "/refinement/threshold"},
      {R"({"max_level": 3, "patch": 16})", "/cells/0"},  // 64 is not a multiple of 16 x 2^3
      {R"({"max_level": 1, "region": {"center": [0, 0, 0]}})", "/refinement/region"},
      {R"({"max_level": 1, "levels": 2})", "/refinement"},  // an unknown field
  };
  for (const BadRefinement& c : cases) {
    TempDir d;
    write_file(d.path / "case.json", "{" + kSedov2d + ", \"refinement\": " + c.refinement + "}");
    const auto r = run_beamride({"cfd", "case.json", "--out", "out"}, d.path);
    EXPECT_EQ(r.status, 2) << c.refinement << "\n" << r.out << r.err;
    EXPECT_NE((r.out + r.err).find(c.field), std::string::npos) << c.refinement << "\n" << r.out << r.err;
    EXPECT_FALSE(fs::exists(d.path / "out" / "summary.json")) << c.refinement;
  }
  // the shock fix is not built on patches
  TempDir d;
  std::string doc = "{" + kSedov2d + R"(, "refinement": {"max_level": 1}})";
  doc.replace(doc.find("\"shock_fix\": false"), 18, "\"shock_fix\": true");
  write_file(d.path / "case.json", doc);
  auto r = run_beamride({"cfd", "case.json", "--out", "out"}, d.path);
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("/shock_fix"), std::string::npos) << r.out << r.err;
  // a forest whose estimate exceeds --max-memory
  write_file(d.path / "case.json", "{" + kSedov2d + R"(, "refinement": {"max_level": 2, "fill": 1}})");
  r = run_beamride({"cfd", "case.json", "--out", "out", "--max-memory", "65M"}, d.path);
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("/refinement"), std::string::npos) << r.out << r.err;
  EXPECT_FALSE(fs::exists(d.path / "out" / "summary.json"));
}

}  // namespace
}  // namespace beamride

// The sedov case's `refinement` object through `beamride cfd`: a 2-D run end to end (summary fields of
// the uniform run plus the forest's size), the forest's flow.vtk read back (its cells hold the
// summary's mass and energy), the forest pulse's pictures of the flow (`beamride pulse --fields`, and a
// single_pulse study's plane), and bad refinement input refused with exit status 2 naming the field,
// nothing written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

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
  EXPECT_TRUE(fs::exists(d.path / "out" / "flow.vtk"));
  EXPECT_NE(r.out.find("shock radius"), std::string::npos) << r.out;
}

// The far-field cap through the cfd case (`far_field`: distance_m from the regions, the source's sphere
// here): the blast to t = 0.06 (its front at 0.24 m) holds fewer mean cells than without the cap (the
// front beyond 0.05 m of the source kept at level 1: 1792 against 2300), energy to round-off, the shock
// radius within one level-1 cell (1/32 m) of the uncapped run's (measured: 5e-5 m).
TEST(AmrCli, SedovWithAFarFieldCapHoldsFewerCells) {
  const std::string ref =
      R"(, "refinement": {"max_level": 2, "min_level": 1, "threshold": 0.2, "regrid_every": 2)";
  nlohmann::json s[2];
  for (int capped = 0; capped < 2; ++capped) {
    TempDir d;
    std::string sedov = kSedov2d;  // to t = 0.06, the front at 0.24 m
    sedov.replace(sedov.find("\"t_end\": 0.02"), 13, "\"t_end\": 0.06");
    write_file(d.path / "case.json",
               "{" + sedov + ref + (capped ? R"(, "far_field": {"distance_m": 0.05}}})" : "}}"));
    const auto r = run_beamride({"cfd", "case.json", "--out", "out"}, d.path);
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    s[capped] = nlohmann::json::parse(testing::read_file(d.path / "out" / "summary.json"));
  }
  EXPECT_LT(s[1]["refinement"]["cells_mean"].get<double>(), s[0]["refinement"]["cells_mean"].get<double>());
  EXPECT_NEAR(s[1]["energy_relative_change"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(s[1]["shock_radius_m"].get<double>(), s[0]["shock_radius_m"].get<double>(), 1.0 / 32);
}

// A legacy binary UNSTRUCTURED_GRID as the forest writes it: the corner points, the cell types and the
// named cell arrays (big-endian float32 or int32 values after each header line).
struct VtkForest {
  std::string text;
  long cells = 0, points = 0;

  std::size_t after(const std::string& header) const {
    const std::size_t at = text.find(header);
    EXPECT_NE(at, std::string::npos) << header;
    return text.find('\n', at) + 1;
  }
  std::vector<std::uint32_t> words(std::size_t at, long n) const {
    std::vector<std::uint32_t> w(static_cast<std::size_t>(n));
    std::memcpy(w.data(), text.data() + at, 4 * w.size());
    for (auto& u : w)
      if constexpr (std::endian::native == std::endian::little) u = __builtin_bswap32(u);
    return w;
  }
  std::vector<float> floats(std::size_t at, long n) const {
    std::vector<float> f(static_cast<std::size_t>(n));
    const auto w = words(at, n);
    std::memcpy(f.data(), w.data(), 4 * f.size());
    return f;
  }
  std::vector<float> array(const std::string& name, int components = 1) const {
    const std::string header = components == 1 ? "SCALARS " + name : "VECTORS " + name;
    std::size_t at = after(header);
    if (components == 1) at = text.find('\n', at) + 1;  // LOOKUP_TABLE default
    return floats(at, cells * components);
  }
};

VtkForest read_vtk_forest(const fs::path& p) {
  VtkForest v;
  v.text = testing::read_file(p);
  v.points = std::stol(v.text.substr(v.text.find("POINTS ") + 7));
  v.cells = std::stol(v.text.substr(v.text.find("CELL_DATA ") + 10));
  return v;
}

TEST(AmrCli, ForestVtkHoldsTheSummarysMassAndEnergy) {
  TempDir d;
  write_file(
      d.path / "case.json",
      "{" + kSedov2d +
          R"(, "vtk_every": 4, "refinement": {"max_level": 2, "min_level": 1, "patch": 8, "threshold": 0.2, "regrid_every": 2}})");
  const auto r = run_beamride({"cfd", "case.json", "--out", "out"}, d.path);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const auto s = nlohmann::json::parse(testing::read_file(d.path / "out" / "summary.json"));
  EXPECT_TRUE(fs::exists(d.path / "out" / "flow_000004.vtk"));
  const VtkForest v = read_vtk_forest(d.path / "out" / "flow.vtk");
  ASSERT_EQ(v.cells, s["refinement"]["cells_final"].get<long>());
  ASSERT_EQ(v.points, 4 * v.cells);  // pixels, four corners each
  const auto types = v.words(v.after("CELL_TYPES"), v.cells);
  for (std::uint32_t t : types) ASSERT_EQ(t, 8u);  // VTK_PIXEL
  const auto xyz = v.floats(v.after("POINTS"), 3 * v.points);
  const auto rho = v.array("density"), p = v.array("pressure"), level = v.array("level"),
             vel = v.array("velocity", 3);
  // Sum of rho V and (p / (gamma - 1) + rho |v|^2 / 2) V over the pixels (unit depth in z) against the
  // solver's totals: float32 values and corners, so agreement to 1e-5 relative.
  double mass = 0, energy = 0;
  bool levels_in_range = true;
  for (long c = 0; c < v.cells; ++c) {
    const float* q = &xyz[std::size_t(12 * c)];
    const double dx = double(q[3]) - q[0], dy = double(q[7]) - q[1], area = dx * dy;
    ASSERT_GT(area, 0.0);
    const double ke = 0.5 * rho[c] * (vel[3 * c] * vel[3 * c] + vel[3 * c + 1] * vel[3 * c + 1]);
    mass += rho[c] * area;
    energy += (p[c] / 0.4 + ke) * area;
    std::int32_t l;
    std::memcpy(&l, &level[c], 4);
    levels_in_range = levels_in_range && l >= 1 && l <= 2;
  }
  EXPECT_TRUE(levels_in_range);
  EXPECT_NEAR(mass / s["mass_final"].get<double>(), 1.0, 1e-5);
  EXPECT_NEAR(energy / s["energy_final_J"].get<double>(), 1.0, 1e-5);
}

// `beamride pulse --fields N` on the forest: N legacy VTK files of its cells (flow_KKKK.vtk) and their
// file series (flow.vtk.series: the names and times, 0 first, increasing); the first picture is the
// forest after the deposit (its cell count the summary's leaf_cells_initial, the solids' fluid fraction
// 0, the cavity's pressure above the ambient air). And a single_pulse study on the forest records the
// plane's pictures at its four times (the study refused every forest run before: it asked for pictures
// the forest did not take).
TEST(AmrCli, PulseOnTheForestTakesPicturesOfTheFlow) {
  TempDir d;
  const std::string pulse =
      R"("vehicle": "type200", "resolution": 16, "mode": "axisymmetric", "walls": "cut_cell", "threads": 1,
 "max_tstar": 2, "end_quiet_tstar": 1, "refinement": {"max_level": 1})";
  write_file(d.path / "case.json", "{" + pulse + "}");
  auto r = run_beamride({"pulse", "case.json", "--out", "out", "--fields", "3"}, d.path);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const auto s = nlohmann::json::parse(testing::read_file(d.path / "out" / "summary.json"));
  const auto series = nlohmann::json::parse(testing::read_file(d.path / "out" / "flow.vtk.series"));
  EXPECT_EQ(series["file-series-version"], "1.0");
  ASSERT_EQ(series["files"].size(), 3u);
  double previous = -1;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& f = series["files"][k];
    EXPECT_EQ(f["name"], "flow_000" + std::to_string(k) + ".vtk");
    EXPECT_TRUE(fs::exists(d.path / "out" / f["name"].get<std::string>()));
    EXPECT_GT(f["time"].get<double>(), previous);
    previous = f["time"].get<double>();
  }
  EXPECT_EQ(series["files"][0]["time"].get<double>(), 0.0);
  const VtkForest v = read_vtk_forest(d.path / "out" / "flow_0000.vtk");
  EXPECT_EQ(v.cells, s["leaf_cells_initial"].get<long>());
  const auto kappa = v.array("fluid_fraction"), p = v.array("pressure");
  long solid = 0, full = 0;
  float highest = 0;
  for (long c = 0; c < v.cells; ++c) {
    ASSERT_GE(kappa[c], 0.0f);
    ASSERT_LE(kappa[c], 1.0f);
    solid += kappa[c] == 0.0f;
    full += kappa[c] == 1.0f;
    if (kappa[c] > 0.0f) highest = std::max(highest, p[c]);
  }
  EXPECT_GT(solid, 0);
  EXPECT_GT(full, solid);
  EXPECT_GT(highest, 2.0f * 101325.0f);

  write_file(d.path / "study.json", R"({"name": "forest-pulse", "kind": "single_pulse", )" + pulse + "}");
  r = run_beamride({"run", "study.json", "--db", "r.db", "--progress", "none"}, d.path);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const fs::path db = d.path / "r.db";
  EXPECT_EQ(testing::sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 1);
  const long long tiles = testing::sql_int(db, "SELECT count(*) FROM series WHERE name = 'plane_x_m'");
  EXPECT_GT(tiles, 50);
  for (int k = 1; k <= 4; ++k)
    EXPECT_EQ(testing::sql_int(
                  db, "SELECT count(*) FROM series WHERE name = 'plane_p_Pa_" + std::to_string(k) + "'"),
              tiles);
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
      {R"({"max_level": 2, "far_field": {"distance_m": -0.1}})", "/refinement/far_field/distance_m"},
      {R"({"max_level": 2, "far_field": {"distance_m": 0.1, "levels": 0}})", "/refinement/far_field/levels"},
      {R"({"max_level": 2, "far_field": {"distance_radii": 0.1}})", "/refinement/far_field"},
      // below a level-2 patch's diagonal (two trees of 0.5 m: 0.177 m) with two capped levels
      {R"({"max_level": 2, "far_field": {"distance_m": 0.1}})", "/refinement/far_field/distance_m"},
  };
  for (const BadRefinement& c : cases) {
    TempDir d;
    write_file(d.path / "case.json", "{" + kSedov2d + ", \"refinement\": " + c.refinement + "}");
    const auto r = run_beamride({"cfd", "case.json", "--out", "out"}, d.path);
    EXPECT_EQ(r.status, 2) << c.refinement << "\n" << r.out << r.err;
    EXPECT_NE((r.out + r.err).find(c.field), std::string::npos) << c.refinement << "\n" << r.out << r.err;
    EXPECT_FALSE(fs::exists(d.path / "out" / "summary.json")) << c.refinement;
  }
  // a forest whose estimate exceeds --max-memory
  TempDir d;
  write_file(d.path / "case.json", "{" + kSedov2d + R"(, "refinement": {"max_level": 2, "fill": 1}})");
  const auto r = run_beamride({"cfd", "case.json", "--out", "out", "--max-memory", "65M"}, d.path);
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("/refinement"), std::string::npos) << r.out << r.err;
  EXPECT_FALSE(fs::exists(d.path / "out" / "summary.json"));
}

// AUSM-DV's shock fix with refinement: "shock_fix": true,
// and the default, run the forest with it, conservative as without (energy and mass to round-off in
// the closed box), and the fix reaches the forest (its profile is another than with "shock_fix":
// false). That a forest of one level with the fix is the uniform block with it is AmrShockFix's.
TEST(AmrCli, ShockFixWithRefinementRunsOnTheForest) {
  TempDir d;
  std::string base = "{" + kSedov2d +
                     R"(, "boundaries": {"x_lo": "slip-wall", "x_hi": "slip-wall", "y_lo": "slip-wall",
 "y_hi": "slip-wall"}, "refinement": {"max_level": 2, "min_level": 1, "threshold": 0.2, "regrid_every": 2}})";
  std::string with = base, without = base, implied = base;
  with.replace(with.find("\"shock_fix\": false"), 18, "\"shock_fix\": true");
  implied.replace(implied.find(", \"shock_fix\": false"), 20, "");
  std::vector<std::string> profiles;
  for (const auto& [name, doc] :
       {std::pair{"on", with}, std::pair{"default", implied}, std::pair{"off", without}}) {
    write_file(d.path / "case.json", doc);
    const auto r = run_beamride({"cfd", "case.json", "--out", name}, d.path);
    ASSERT_EQ(r.status, 0) << name << "\n" << r.out << r.err;
    const auto s = nlohmann::json::parse(testing::read_file(d.path / name / "summary.json"));
    EXPECT_NEAR(s["energy_relative_change"].get<double>(), 0.0, 1e-12) << name;
    EXPECT_NEAR(s["mass_final"].get<double>() / s["mass_initial"].get<double>(), 1.0, 1e-12) << name;
    profiles.push_back(testing::read_file(d.path / name / "profile.csv"));
  }
  EXPECT_EQ(profiles[0], profiles[1]);  // the default is the fix
  EXPECT_NE(profiles[0], profiles[2]);
}

// An axisymmetric forest in (x, r): the blast on the axis, one radian of it in the box [0, 0.5] in r
// (the axis at y-lower by default), against Sedov-Taylor for the full energy (p_ambient 1e-3 slows
// it a little: within 5 %); bad combinations refused with exit status 2 naming the field.
const std::string kSedovAxi =
    R"("case": "sedov", "cells": [64, 32, 1], "box": [[-0.5, 0.5], [0, 0.5], [-0.5, 0.5]], "energy": 1,
 "rho": 1, "p_ambient": 1e-3, "t_end": 0.02, "cfl": 0.4, "shock_fix": false)";

TEST(AmrCli, AxisymmetricSedovRunsOnTheAxis) {
  TempDir d;
  write_file(d.path / "case.json",
             "{" + kSedovAxi +
                 R"(, "boundaries": {"x_lo": "slip-wall", "x_hi": "slip-wall", "y_hi": "slip-wall"},
 "refinement": {"axisymmetric": true, "max_level": 2, "min_level": 1, "threshold": 0.1, "regrid_every": 2}})");
  const auto r = run_beamride({"cfd", "case.json", "--out", "out"}, d.path);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const auto s = nlohmann::json::parse(testing::read_file(d.path / "out" / "summary.json"));
  const auto& f = s["refinement"];
  EXPECT_EQ(f["dim"], 2);
  EXPECT_EQ(f["axisymmetric"], true);
  EXPECT_EQ(f["trees"][1], 1);                                            // 32 = 1 tree x 8 cells x 2^2
  EXPECT_NEAR(s["energy_deposited_J"].get<double>(), 0.5 / M_PI, 1e-12);  // per radian
  EXPECT_NEAR(s["energy_relative_change"].get<double>(), 0.0, 1e-13);     // closed box
  EXPECT_NEAR(s["mass_final"].get<double>() / s["mass_initial"].get<double>(), 1.0, 1e-13);
  EXPECT_NEAR(s["shock_radius_relative_error"].get<double>(), 0.0, 0.05) << s.dump(1);
  EXPECT_TRUE(fs::exists(d.path / "out" / "profile.csv"));
}

TEST(AmrCli, BadAxisymmetricRefinementExitsTwoNamingTheField) {
  struct Bad {
    std::string doc, field;
  };
  const std::string ref = R"(, "refinement": {"axisymmetric": true, "max_level": 1}})";
  std::string three_d = "{" + kSedovAxi + ref;
  three_d.replace(three_d.find("[64, 32, 1]"), 11, "[64, 32, 32]");
  std::string off_axis = "{" + kSedovAxi + ref;
  off_axis.replace(off_axis.find("[0, 0.5], [-0.5"), 8, "[0.1, 0.5]");
  const Bad cases[] = {
      {three_d, "/refinement/axisymmetric"},
      {off_axis, "/box/1"},
      {"{" + kSedovAxi + R"(, "boundaries": {"y_lo": "symmetry"})" + ref, "/boundaries/y_lo"},
      {"{" + kSedovAxi + R"(, "center": [0, 0.2, 0])" + ref, "/center"},
  };
  for (const Bad& c : cases) {
    TempDir d;
    write_file(d.path / "case.json", c.doc);
    const auto r = run_beamride({"cfd", "case.json", "--out", "out"}, d.path);
    EXPECT_EQ(r.status, 2) << c.doc << "\n" << r.out << r.err;
    EXPECT_NE((r.out + r.err).find(c.field), std::string::npos) << c.doc << "\n" << r.out << r.err;
    EXPECT_FALSE(fs::exists(d.path / "out" / "summary.json")) << c.doc;
  }
}

// The shipped forest pulse (studies/examples/cases/pulse-axis-axisymmetric-amr.json) at 16 cells per
// radius and 3 t*: it runs and writes the forest's summary (its refinement, the leaf cells; cells the mean
// of the leaf cells, fewer than the finest lattice's).
TEST(AmrCli, PulseOnTheForestWritesItsSummary) {
  TempDir d;
  auto doc = nlohmann::json::parse(testing::read_file(
      fs::path(BEAMRIDE_SOURCE_DIR) / "studies/examples/cases/pulse-axis-axisymmetric-amr.json"));
  doc["resolution"] = 16;
  doc["max_tstar"] = 3;
  doc["end_quiet_tstar"] = 1;
  write_file(d.path / "case.json", doc.dump());
  const auto r = run_beamride({"pulse", "case.json", "--out", "out"}, d.path);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("leaf cells"), std::string::npos) << r.out;
  const auto s = nlohmann::json::parse(testing::read_file(d.path / "out" / "summary.json"));
  EXPECT_EQ(s["refinement"]["max_level"], 2);
  EXPECT_EQ(s["mode"], "axisymmetric");
  EXPECT_GT(s["dU_mps"][0].get<double>(), 0.0);
  const double finest = s["grid"][0].get<double>() * s["grid"][1].get<double>();
  EXPECT_EQ(s["grid"][0].get<long>() % 32, 0);  // whole trees of 8 x 2^2 cells
  EXPECT_EQ(s["grid"][1].get<long>() % 32, 0);
  EXPECT_GT(s["leaf_cells_mean"].get<double>(), 0.0);
  EXPECT_LE(s["leaf_cells_max"].get<double>(), finest);
  EXPECT_NEAR(s["cells"].get<double>(), s["leaf_cells_mean"].get<double>(), 0.5);
  // the leaf cells by level, and the share of the updates a march subcycled by level would make
  const double by_level = s["leaf_cells_mean_level_0"].get<double>() +
                          s["leaf_cells_mean_level_1"].get<double>() +
                          s["leaf_cells_mean_level_2"].get<double>();
  EXPECT_NEAR(by_level, s["leaf_cells_mean"].get<double>(), 1e-9 * by_level);
  EXPECT_FALSE(s.contains("leaf_cells_mean_level_3"));
  EXPECT_GT(s["subcycled_update_fraction"].get<double>(), 0.25);
  EXPECT_LE(s["subcycled_update_fraction"].get<double>(), 1.0);
  EXPECT_NE(r.out.find("subcycled by level"), std::string::npos) << r.out;
  EXPECT_GT(s["energy_deposited_J"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(d.path / "out" / "history.csv"));
}

// A convergence study of forest pulses (16, 20 and 24 cells per radius, to 3 t*) runs every pulse and
// stores the forest's metrics with the others: the leaf cells by level and the subcycled march's share
// are declared quantities of the kind (a study once failed every forest run on them, undeclared), and
// `beamride convergence` judges the pulses.
TEST(AmrCli, ConvergenceStudyOfForestPulsesStoresTheLevelsMetrics) {
  TempDir d;
  const nlohmann::json study = {{"name", "forest-conv"},
                                {"kind", "convergence"},
                                {"base_kind", "single_pulse"},
                                {"case",
                                 {{"vehicle", "type200"},
                                  {"mode", "axisymmetric"},
                                  {"walls", "cut_cell"},
                                  {"threads", 1},
                                  {"refinement", {{"max_level", 2}}},
                                  {"max_tstar", 3},
                                  {"end_quiet_tstar", 1}}},
                                {"resolutions", {16, 20, 24}},
                                {"quantities", {"dU_x_mps"}}};
  write_file(d.path / "study.json", study.dump());
  const auto r = run_beamride({"run", "study.json", "--db", "r.db"}, d.path);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const auto q = run_beamride(
      {"query", "--db", "r.db", "--format", "json",
       "SELECT runs.status, m.leaf_cells_mean, leaf_cells_mean_level_0 + leaf_cells_mean_level_1 + "
       "leaf_cells_mean_level_2 AS by_level, subcycled_update_fraction FROM runs JOIN "
       "metrics_wide m ON m.run_id = runs.id"},
      d.path);
  ASSERT_EQ(q.status, 0) << q.out << q.err;
  const auto rows = nlohmann::json::parse(q.out);
  ASSERT_EQ(rows.size(), 3u) << q.out;
  for (const auto& row : rows) {
    EXPECT_EQ(row["status"], "complete") << row;
    EXPECT_NEAR(row["by_level"].get<double>(), row["leaf_cells_mean"].get<double>(),
                1e-9 * row["leaf_cells_mean"].get<double>())
        << row;
    EXPECT_GT(row["subcycled_update_fraction"].get<double>(), 0.25) << row;
    EXPECT_LE(row["subcycled_update_fraction"].get<double>(), 1.0) << row;
  }
  const auto c = run_beamride({"convergence", "--from-study", "forest-conv", "--db", "r.db"}, d.path);
  EXPECT_EQ(c.status, 0) << c.out << c.err;
  EXPECT_NE(c.out.find("dU_x_mps"), std::string::npos) << c.out;
}

// Bad refinement of a pulse, and what the forest does not build with it: exit status 2 naming the field,
// nothing written.
TEST(AmrCli, BadPulseRefinementExitsTwoNamingTheField) {
  struct Bad {
    std::string extra, field;
    std::vector<std::string> args;
  };
  const std::string base = R"({"vehicle": "type200", "resolution": 16, "mode": "axisymmetric", )";
  const Bad cases[] = {
      {R"("walls": "cut_cell", "refinement": {"max_level": -1}})", "/refinement/max_level", {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "min_level": 3}})",
       "/refinement/min_level",
       {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "patch": 5}})", "/refinement/patch", {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "threshold": 0}})",
       "/refinement/threshold",
       {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "coarsen_fraction": 1.5}})",
       "/refinement/coarsen_fraction",
       {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "regrid_every": 0}})",
       "/refinement/regrid_every",
       {}},
      {R"("walls": "cut_cell", "refinement": {"patch": 8}})", "max_level", {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "far_field": {"distance_radii": 0}}})",
       "/refinement/far_field/distance_radii",
       {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "far_field": {"distance_radii": "far"}}})",
       "/refinement/far_field/distance_radii",
       {}},
      // below a level-2 patch's diagonal (8 finest cells: 0.71 radius at 16 cells per radius)
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "far_field": {"distance_radii": 0.5}}})",
       "/refinement/far_field/distance_radii",
       {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "far_field": {"levels": 1}}})",
       "/refinement/far_field",
       {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "far_field": {"distance_radii": 1, "levels": 3}}})",
       "/refinement/far_field/levels",
       {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "far_field": {"distance_radii": 1, "levels": 1.5}}})",
       "/refinement/far_field/levels",
       {}},
      {R"("walls": "cut_cell", "refinement": {"max_level": 2, "far_field": {"distance_radii": 1, "level": 1}}})",
       "/refinement/far_field",
       {}},
      {R"("walls": "staircase", "refinement": {"max_level": 1}})", "/walls", {}},
  };
  for (const Bad& c : cases) {
    TempDir d;
    write_file(d.path / "case.json", base + c.extra);
    std::vector<std::string> args{"pulse", "case.json", "--out", "out"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = run_beamride(args, d.path);
    EXPECT_EQ(r.status, 2) << c.extra << "\n" << r.out << r.err;
    EXPECT_NE((r.out + r.err).find(c.field), std::string::npos) << c.extra << "\n" << r.out << r.err;
    EXPECT_FALSE(fs::exists(d.path / "out")) << c.extra;  // nothing written, not even the directory
  }
}

}  // namespace
}  // namespace beamride

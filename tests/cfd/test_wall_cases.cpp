// The wall verification cases of `beamride cfd` (docs/cfd.md, "Wall verification cases") against
// their references: the exact supersonic vortex between concentric arcs (Aftosmis, Gaitonde &
// Tavares, AIAA J. 33(11), 1995), Billig's bow-shock stand-off (J. Spacecraft Rockets 4(6), 1967) and
// the theta-beta-M relation of the oblique shock on a 30-degree ramp. Each immersed-wall model is
// judged beside the body-fitted block, whose walls are exact; the tests for the cut-cell walls run
// when the case files accept `"walls": "cut_cell"` (wall_models() in studies/cfd/cfd_case.cpp) and
// are skipped, saying so, until then.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "core/cfd/exact_flows.hpp"
#include "studies/cfd/cfd_case.hpp"
#include "studies/cfd/wall_cases.hpp"
#include "studies/files/input_error.hpp"

namespace {

namespace fs = std::filesystem;
using beamride::studies::CfdCase;
using beamride::studies::InputError;
using nlohmann::json;

constexpr double kDeg = std::numbers::pi / 180.0;

CfdCase parse(const json& doc) {
  return beamride::studies::parse_cfd_case(doc, "test.json");
}

json run(const json& doc) {
  const fs::path d = fs::temp_directory_path() / ("beamride_test_wall_" + std::to_string(::getpid()));
  const json s = beamride::studies::run_wall_case(parse(doc), d.string());
  fs::remove_all(d);
  return s;
}

// The path of the first issue of a case the parser refuses ("" when it accepts it).
std::string refused_at(const json& doc) {
  try {
    parse(doc);
  } catch (const InputError& e) {
    return e.issues().empty() ? "(no issue)" : e.issues().front().path;
  }
  return "";
}

// The LU-SGS march of the tests: CFL 20 (measured: the vortex, the cylinder and the ramp converge to
// 1e-6 of their peak residuals in 250-2400 iterations at the tests' resolutions).
json lusgs(long max_iterations, double tolerance = 1e-6) {
  return {{"method", "lu-sgs"}, {"cfl", 20}, {"max_iterations", max_iterations}, {"tolerance", tolerance}};
}

json vortex(int cells_across, bool body_fitted, const std::string& walls = "staircase") {
  // 1200 iterations at 32 cells: the L1 error is that of 6000 to 3 % (staircase: 1.450 against
  // 1.497) or to all printed digits (body-fitted), while the residuals stall at 1e-3 and 2e-4
  json j = {{"case", "supersonic_vortex"},
            {"cells_across", cells_across},
            {"vtk", false},
            {"body_fitted", body_fitted},
            {"steady", lusgs(cells_across >= 32 ? 1200 : 3000)}};
  if (!body_fitted) j["walls"] = walls;
  return j;
}

double order(double coarse, double fine, double ratio) {
  return std::log(coarse / fine) / std::log(ratio);
}

// L1 density errors of the vortex at the given resolutions, recorded in the test's XML output.
std::vector<double> vortex_errors(const std::vector<int>& cells, bool body_fitted, const std::string& walls) {
  std::vector<double> l1;
  for (int n : cells) {
    const json s = run(vortex(n, body_fitted, walls));
    l1.push_back(s["l1_density_error"].get<double>());
    ::testing::Test::RecordProperty("l1_" + std::to_string(n), std::to_string(l1.back()));
  }
  return l1;
}

}  // namespace

TEST(ExactFlows, VortexBalancesRadialMomentumWithUniformEnthalpy) {
  const beamride::cfd::IsentropicVortex
      v;  // Aftosmis et al.'s: r_i = 1, M_i = 2.25, rho_i = 1, p_i = 1/gamma
  for (double r : {1.0, 1.1, 1.25, 1.384}) {
    // dp/dr = rho u^2 / r by central differences (step 1e-5: truncation ~1e-10, round-off ~1e-11)
    const double e = 1e-5, dpdr = (v.pressure(r + e) - v.pressure(r - e)) / (2 * e);
    EXPECT_NEAR(dpdr, v.density(r) * v.speed(r) * v.speed(r) / r, 1e-8 * dpdr) << r;
    // h + u^2/2 = gamma/(gamma-1) p/rho + u^2/2 the same on every arc (round-off)
    const double h0 = 3.5 * v.pressure(r) / v.density(r) + 0.5 * v.speed(r) * v.speed(r);
    EXPECT_NEAR(h0, 3.5 / 1.4 + 0.5 * 2.25 * 2.25, 1e-12 * h0) << r;
  }
  EXPECT_DOUBLE_EQ(v.mach(1.0), 2.25);
  EXPECT_GT(v.mach(1.384), 1.0);  // supersonic across the gap: 1.3346
}

TEST(ExactFlows, ThetaBetaMachAndBillig) {
  using namespace beamride::cfd;
  // the relation's round trip, and the textbook values (NACA Report 1135's charts; Anderson, Modern
  // Compressible Flow, example 4.1: M = 2, theta = 10 deg, beta = 39.3 deg)
  EXPECT_NEAR(oblique_deflection(3.0, oblique_shock_angle(3.0, 30 * kDeg, 1.4), 1.4), 30 * kDeg, 1e-12);
  EXPECT_NEAR(oblique_shock_angle(2.0, 10 * kDeg, 1.4) / kDeg, 39.31, 0.01);
  EXPECT_NEAR(oblique_shock_angle(3.0, 30 * kDeg, 1.4) / kDeg, 52.01, 0.01);
  EXPECT_NEAR(max_deflection(3.0, 1.4) / kDeg, 34.07, 0.01);
  EXPECT_THROW(oblique_shock_angle(3.0, 35 * kDeg, 1.4), std::invalid_argument);  // detached
  EXPECT_NEAR(billig_standoff_cylinder(3.0), 0.386 * std::exp(4.67 / 9), 1e-15);
  EXPECT_NEAR(shock_pressure_ratio(3.0, 1.4), 10.3333333333333, 1e-12);  // 1 + 2.8/2.4 * 8
}

// With its arcs as the block's sides the solver converges at about second order (minmod): the
// exact solution and the per-face inflow profile are right, so what the immersed walls add is theirs.
// Measured L1 4.04e-2, 2.09e-2, 1.27e-2 at 8, 12, 16 cells across: orders 1.63 and 1.74 (1.82 from 16
// to 32, 3.60e-3), below 2 by minmod's clipping.
TEST(SupersonicVortex, BodyFittedConvergesAtSecondOrder) {
  const std::vector<double> l1 = vortex_errors({8, 12, 16}, true, "");
  EXPECT_GT(order(l1[0], l1[1], 1.5), 1.5);
  EXPECT_GT(order(l1[1], l1[2], 16.0 / 12.0), 1.5);
  EXPECT_LT(l1[2], 0.02);
}

// The staircase: slip reflection about the cell faces makes every step a forward-facing step in a
// Mach 1.3-2.25 stream; the total-pressure loss of each does not shrink as the steps multiply, and
// the passage chokes (rho 3.2 against 1 on the inner arc at 16 cells). Measured L1 2.31, 1.92 and 1.45
// at 8, 16 and 32 cells across: orders 0.27 and 0.41 (1.86 at 12: not even monotone), 150 times the
// body-fitted error at 16. The bounds hold what the staircase gives: an error that falls, at well
// under first order, and stays at least ten times the body-fitted block's.
TEST(SupersonicVortex, StaircaseErrorFallsSlowerThanFirstOrder) {
  const std::vector<double> l1 = vortex_errors({8, 16, 32}, false, "staircase");
  for (int m = 0; m < 2; ++m) {
    EXPECT_GT(order(l1[m], l1[m + 1], 2.0), 0.1) << m;
    EXPECT_LT(order(l1[m], l1[m + 1], 2.0), 0.8) << m;
  }
  EXPECT_GT(l1[1], 10 * 0.0127);
}

// The cut cells' claim: second order on the curved walls (Aftosmis et al. measure about 2 for linear
// reconstruction). The body-fitted block gives 1.82 from 16 to 32 cells (1.68 from 8 to 16), so the
// order >= 1.8 is asked where exact walls reach it.
TEST(SupersonicVortex, CutCellConvergesAtSecondOrder) {
  const std::vector<double> l1 = vortex_errors({8, 16, 32}, false, "cut_cell");
  EXPECT_GT(order(l1[0], l1[1], 2.0), 1.5);
  EXPECT_GE(order(l1[1], l1[2], 2.0), 1.8);
}

namespace {
// The vortex on a forest (docs/cfd.md, "Adaptive refinement", the supersonic vortex on the forest): 16
// cells across, marched in time with the global step until the density residual has fallen by 1e-6 from
// its peak, with the widened-range redistribution (the default linear form keeps its small cells
// flickering under the time march: its residual stays near 5 % of its peak). One level against levels
// 0..1, whose coarse level at 16 cells lies in the solid alone (the body's band holds the whole gap):
// the same fluid to the bit with fewer cells. The L1 error beside the cut-cell block's steady solution
// on the same cells (7.89e-3 at 16 cells, LU-SGS to 1e-6, CutCellConvergesAtSecondOrder's middle run):
// the forest's 8.86e-3 is the time march's fixed point, in which the redistribution after each stage
// takes part (the block's steady march applies none), so the two agree to 15 %, not to round-off.
json forest_vortex(int min_level) {
  return {{"case", "supersonic_vortex"},
          {"cells_across", 16},
          {"walls", "cut_cell"},
          {"redistribution", "linear_wall_bounds"},
          {"vtk", false},
          {"threads", 1},
          {"t_end", 10},
          {"refinement", {{"max_level", 1}, {"min_level", min_level}, {"patch", 8}}}};
}
}  // namespace

TEST(SupersonicVortex, ForestMarchesToTheSteadyVortex) {
  const json one = run(forest_vortex(1)), two = run(forest_vortex(0));
  std::printf(
      "forest vortex, 16 across: one level %ld cells, L1 %.4e, %ld steps; levels 0..1 %ld cells, L1 %.4e\n",
      one["cells"].get<long>(), one["l1_density_error"].get<double>(), one["iterations"].get<long>(),
      two["cells"].get<long>(), two["l1_density_error"].get<double>());
  for (const json* r : {&one, &two}) {
    EXPECT_TRUE((*r)["converged"].get<bool>());
    EXPECT_LE((*r)["residual_drop"].get<double>(), 1e-6);
    EXPECT_NEAR((*r)["l1_density_error"].get<double>(), 7.89e-3, 0.15 * 7.89e-3);
  }
  EXPECT_LT(two["cells"].get<long>(), one["cells"].get<long>());
  EXPECT_EQ(two["refinement"]["fluid_cells_per_level"][0].get<long>(), 0);
  EXPECT_GT(two["refinement"]["cells_per_level"][0].get<long>(), 0);
  EXPECT_EQ(one["fluid_cells"], two["fluid_cells"]);
  EXPECT_EQ(one["iterations"], two["iterations"]);
  EXPECT_EQ(one["l1_density_error"].get<double>(), two["l1_density_error"].get<double>());
  EXPECT_EQ(one["linf_density_error"].get<double>(), two["linf_density_error"].get<double>());
}

namespace {
json cylinder(int cells_per_radius, bool body_fitted, const std::string& walls = "staircase") {
  json j = {{"case", "bow_shock"},
            {"cells_per_radius", cells_per_radius},
            {"vtk", false},
            {"body_fitted", body_fitted},
            {"steady", lusgs(3000, 1e-5)}};
  if (!body_fitted) j["walls"] = walls;
  return j;
}
}  // namespace

// Mach 3 cylinder. Body-fitted, the stand-off converges to 0.699 R (0.7038, 0.6999, 0.6990 at 10, 20
// and 40 cells per radius): +7.8 % above Billig's correlation, an experimental fit, whatever the
// resolution, so the test allows Billig +-10 % and asserts the grid convergence within a tenth of a
// cell. The staircase's front is blunter (a flat face of several cells at the nose): +42.8 % at 10 and
// +31.1 % at 20 cells per radius; bounded at +40 % at 20.
TEST(BowShock, CylinderStandOffBesideBillig) {
  const json bf = run(cylinder(20, true));
  const double billig = bf["billig_standoff_m"], d_bf = bf["shock_standoff_m"];
  EXPECT_NEAR(billig, 0.386 * std::exp(4.67 / 9.0), 1e-12);
  EXPECT_NEAR(d_bf / billig - 1.0, 0.0, 0.10);
  EXPECT_NEAR(d_bf, 0.6990, 0.1 / 20);  // the 40-cells-per-radius value, within a tenth of a cell
  const json st = run(cylinder(20, false));
  RecordProperty("staircase_standoff_error", std::to_string(st["standoff_error"].get<double>()));
  EXPECT_GT(st["shock_standoff_m"].get<double>(), d_bf);
  EXPECT_LT(st["standoff_error"].get<double>(), 0.40);
  // the stagnation pressure behind the shock, beside Rayleigh's pitot formula (12.06 p_inf): the
  // cell next to the wall is half a cell from the stagnation point, within 3 %
  EXPECT_NEAR(bf["stagnation_pressure_ratio"].get<double>() / bf["pitot_pressure_ratio"].get<double>(), 1.0,
              0.03);
}

// The cut cells' target: 3 % of the body-fitted stand-off at 20 cells per radius (the Euler
// solution's, since Billig's correlation differs from it by 7.8 %).
TEST(BowShock, CutCellStandOffWithinThreePercent) {
  const double d_bf = run(cylinder(20, true))["shock_standoff_m"];
  const double d_cc = run(cylinder(20, false, "cut_cell"))["shock_standoff_m"];
  EXPECT_NEAR(d_cc / d_bf, 1.0, 0.03);
}

namespace {
json ramp(int cells_per_length, bool body_fitted, const std::string& walls = "staircase") {
  json j = {{"case", "wedge"},
            {"cells_per_length", cells_per_length},
            {"vtk", false},
            {"body_fitted", body_fitted},
            {"steady", lusgs(3000)}};
  if (!body_fitted) j["walls"] = walls;
  return j;
}
}  // namespace

// Mach 3 over a 30-degree ramp: beta = 52.01 deg exact. The angle is that of the line from the corner
// to the shock at the farthest station (x = 0.8875 m at 40 cells per length), so one cell of shock
// position there is h cos^2(beta) / x = 0.61 deg: the tolerance. Body-fitted: 52.42, 52.24 and 52.12
// deg at 20, 40 and 80 cells (the error halving: first order, the captured shock's smearing), the
// shock leaving the corner (offset 1.4 mm at 40). The staircase ramp stops the flow along it (|u| 0.03
// against 1.98 at the wall) and the stagnant layer lifts the shock: offset 0.49, 0.32 and 0.20 m,
// angle 62.25, 59.14 and 57.25 deg, 8, 11 and 17 one-cells off; only the slope of the shock line, 52.78 deg
// at 40, stays near the body-fitted one. So "within one cell of the body-fitted angle" is asserted
// for the cut cells only (below); what the staircase gives is bounded here.
TEST(Wedge, ShockAngleBodyFittedAndStaircase) {
  const json bf = run(ramp(40, true));
  const double exact = bf["exact_shock_angle_deg"], one_cell = bf["one_cell_angle_deg"];
  EXPECT_NEAR(exact, 52.0138, 1e-3);
  EXPECT_NEAR(one_cell, 1.0 / 40 * std::pow(std::cos(exact * kDeg), 2) / 0.8875 / kDeg, 1e-9);
  EXPECT_NEAR(bf["shock_angle_deg"].get<double>(), exact, one_cell);
  EXPECT_NEAR(bf["shock_offset_m"].get<double>(), 0.0, 0.1 / 40);  // a tenth of a cell
  const json st = run(ramp(40, false));
  const double st_angle = st["shock_angle_deg"];
  RecordProperty("staircase_angle_deg", std::to_string(st_angle));
  EXPECT_GT(st_angle, bf["shock_angle_deg"].get<double>());  // lifted by the stagnant layer
  EXPECT_LT(st_angle - exact, 10.0);                         // measured 7.13 deg
  // the slope of the staircase's shock line: 0.57 deg from the body-fitted one (two cells allowed)
  EXPECT_NEAR(st["shock_line_angle_deg"].get<double>(), bf["shock_line_angle_deg"].get<double>(),
              2 * one_cell);
}

TEST(Wedge, CutCellShockAngleWithinOneCellOfBodyFitted) {
  const json bf = run(ramp(40, true)), cc = run(ramp(40, false, "cut_cell"));
  EXPECT_NEAR(cc["shock_angle_deg"].get<double>(), bf["shock_angle_deg"].get<double>(),
              bf["one_cell_angle_deg"].get<double>());
}

TEST(WallCases, BadInputNamesTheField) {
  EXPECT_EQ(refused_at({{"case", "supersonic_vortex"}, {"cells_across", 8}, {"walls", "stairs"}}), "/walls");
  EXPECT_EQ(refused_at({{"case", "supersonic_vortex"}, {"cells_across", 8}, {"r_outer", 0.9}}), "/r_outer");
  // r_inner above the default r_outer, r_outer not given: the field named is the one written (this threw
  // json out_of_range before, found by the fuzzer)
  EXPECT_EQ(refused_at({{"case", "supersonic_vortex"}, {"cells_across", 8}, {"r_inner", 2.0}}), "/r_inner");
  EXPECT_EQ(refused_at({{"case", "supersonic_vortex"}, {"cells_across", 8}, {"mach_inner", 1.05}}),
            "/mach_inner");  // subsonic at the outer arc
  EXPECT_EQ(refused_at({{"case", "supersonic_vortex"}, {"cells_across", 2}}), "/cells_across");
  EXPECT_EQ(refused_at({{"case", "supersonic_vortex"}, {"cells_across", 8}, {"extra", 1}}), "/extra");
  EXPECT_EQ(refused_at({{"case", "supersonic_vortex"},
                        {"cells_across", 8},
                        {"body_fitted", true},
                        {"walls", "staircase"}}),
            "/walls");
  EXPECT_EQ(refused_at({{"case", "wedge"}, {"cells_per_length", 20}, {"angle_deg", 35}}), "/angle_deg");
  EXPECT_EQ(
      refused_at(
          {{"case", "wedge"}, {"cells_per_length", 20}, {"steady", {{"method", "explicit"}, {"cfl", 5}}}}),
      "/steady/cfl");
  EXPECT_EQ(refused_at({{"case", "wedge"}, {"cells_per_length", "20"}}), "/cells_per_length");
  EXPECT_EQ(refused_at(
                {{"case", "bow_shock"}, {"cells_per_radius", 10}, {"body", "sphere"}, {"body_fitted", true}}),
            "/body_fitted");
  EXPECT_EQ(refused_at({{"case", "bow_shock"}, {"cells_per_radius", 10}, {"mach", std::nan("")}}), "/mach");
  EXPECT_EQ(refused_at({{"case", "bow_shock"}, {"cells_per_radius", 10}}), "");
  // the vortex on a forest: cut cells, the explicit march, a fixed forest; t_end only there
  const json forest = {{"case", "supersonic_vortex"},
                       {"cells_across", 16},
                       {"walls", "cut_cell"},
                       {"refinement", {{"max_level", 1}}}};
  EXPECT_EQ(refused_at(forest), "");
  json staircase_forest = forest, implicit_forest = forest, tagged_forest = forest, fitted_forest = forest;
  staircase_forest.erase("walls");
  implicit_forest["steady"] = {{"method", "lu-sgs"}};
  tagged_forest["refinement"]["threshold"] = 0.1;
  fitted_forest.erase("walls");
  fitted_forest["body_fitted"] = true;
  EXPECT_EQ(refused_at(staircase_forest), "/walls");
  EXPECT_EQ(refused_at(implicit_forest), "/steady/method");
  EXPECT_EQ(refused_at(tagged_forest), "/refinement/threshold");
  EXPECT_EQ(refused_at(fitted_forest), "/body_fitted");
  json fast_forest = forest;  // one issue for an explicit march's CFL above 1, not two
  fast_forest["steady"] = {{"method", "explicit"}, {"cfl", 2}};
  try {
    parse(fast_forest);
    ADD_FAILURE() << "accepted cfl 2";
  } catch (const InputError& e) {
    ASSERT_EQ(e.issues().size(), 1u);
    EXPECT_EQ(e.issues().front().path, "/steady/cfl");
  }
  fast_forest["steady"] = {{"cfl", 2}};
  EXPECT_EQ(refused_at(fast_forest), "/steady/cfl");
  EXPECT_EQ(parse(forest).steady.max_iterations, 10'000'000);  // t_end decides
  EXPECT_EQ(refused_at({{"case", "supersonic_vortex"}, {"cells_across", 16}, {"t_end", 2}}), "/t_end");
  json levels = forest;
  levels["refinement"]["min_level"] = 2;
  EXPECT_EQ(refused_at(levels), "/refinement/min_level");
  json trees = forest;
  trees["cells_across"] = 1024;
  trees["refinement"] = {{"max_level", 0}, {"patch", 4}};
  EXPECT_EQ(refused_at(trees), "/refinement/max_level");
  // the small cut cells' redistribution: a known name, and only with cut-cell walls
  const json vortex_cut = {{"case", "supersonic_vortex"}, {"cells_across", 8}, {"walls", "cut_cell"}};
  json bad_name = vortex_cut, on_staircase = vortex_cut, on_body_fitted = vortex_cut, weighted = vortex_cut;
  bad_name["redistribution"] = "weightd";
  on_staircase["walls"] = "staircase";
  on_staircase["redistribution"] = "weighted";
  on_body_fitted.erase("walls");
  on_body_fitted["body_fitted"] = true;
  on_body_fitted["redistribution"] = "linear";
  weighted["redistribution"] = "weighted";
  EXPECT_EQ(refused_at(bad_name), "/redistribution");
  EXPECT_EQ(refused_at(on_staircase), "/redistribution");
  EXPECT_EQ(refused_at(on_body_fitted), "/redistribution");
  EXPECT_EQ(parse(weighted).options.redistribution, beamride::cfd::Redistribution::weighted);
  EXPECT_EQ(parse(vortex_cut).options.redistribution, beamride::cfd::Redistribution::linear);
  // the message names the accepted models and the near one
  try {
    parse({{"case", "wedge"}, {"cells_per_length", 20}, {"walls", "staircas"}});
    ADD_FAILURE() << "accepted walls = staircas";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("staircase"), std::string::npos) << e.what();
  }
}

TEST(WallCases, ShippedExamplesParse) {
  for (const char* name : {"cfd-supersonic-vortex.json", "cfd-bow-shock.json", "cfd-wedge.json",
                           "cfd-supersonic-vortex-body-fitted.json", "cfd-bow-shock-body-fitted.json",
                           "cfd-wedge-body-fitted.json", "cfd-supersonic-vortex-amr.json"}) {
    const fs::path p = fs::path(BEAMRIDE_SOURCE_DIR) / "studies/examples/cases" / name;
    EXPECT_NO_THROW(beamride::studies::load_cfd_case(p.string())) << p;
  }
}

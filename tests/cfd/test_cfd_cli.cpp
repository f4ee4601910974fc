// `beamride cfd` end to end: the issue's shock_tube case into a temporary directory, its summary and
// profile checked against the exact solution; bad input exits with status 2 naming the JSON path.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/cfd/exact_riemann.hpp"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status;
  std::string output;
};

CliRun run(const std::string& args, const fs::path& dir) {
  const fs::path log = dir / "log.txt";
  const std::string cmd = std::string(BEAMRIDE_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream f(log);
  std::stringstream ss;
  ss << f.rdbuf();
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str()};
}

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("beamride_test_cfd_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(CfdCli, ShockTubeAlongYWritesSummaryAndProfile) {
  const fs::path d = temp_dir("tube");
  std::ofstream(d / "case.json")
      << R"({"case": "shock_tube", "axis": "y", "cells": 400, "gamma": 1.4, "x0": 0.5, "t_end": 0.2,
 "left": {"rho": 1.0, "u": 0.0, "p": 1.0}, "right": {"rho": 0.125, "u": 0.0, "p": 0.1},
 "flux": "ausmdv", "reconstruction": "muscl-characteristic", "limiter": "minmod",
 "time": "ssp-rk2", "cfl": 0.5})";
  const CliRun r = run("cfd " + (d / "case.json").string() + " --out " + (d / "out").string(), d);
  ASSERT_EQ(r.status, 0) << r.output;
  nlohmann::json s;
  std::ifstream(d / "out" / "summary.json") >> s;
  EXPECT_EQ(s["cells"], 400);
  EXPECT_GT(s["steps"].get<int>(), 100);
  EXPECT_GT(s["wall_s"].get<double>(), 0.0);
  EXPECT_GT(s["cell_updates_per_s"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(s["time_s"].get<double>(), 0.2);
  EXPECT_NEAR(s["energy_relative_change"].get<double>(), 0.0, 1e-12);  // closed tube before the waves arrive
  // profile: header and one row per cell, L1 density error against the exact solution as in
  // test_shock_tube (400 cells: 2.4e-3 measured; ceiling 3.05e-3)
  std::ifstream p(d / "out" / "profile.csv");
  std::string line;
  std::getline(p, line);
  EXPECT_EQ(line, "x,rho,u,v,w,p");
  const beamride::cfd::test::ExactRiemann exact({1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, 1.4);
  int rows = 0;
  double l1 = 0.0;
  while (std::getline(p, line)) {
    double x, rho, u, v, w, pr;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &x, &rho, &u, &v, &w, &pr), 6) << line;
    l1 += std::fabs(rho - exact.sample((x - 0.5) / 0.2).rho) / 400;
    EXPECT_EQ(u, 0.0);  // the tube is along y: only v moves
    ++rows;
  }
  EXPECT_EQ(rows, 400);
  EXPECT_LT(l1, 3.05e-3);
  EXPECT_TRUE(fs::exists(d / "out" / "flow.vtk"));
  fs::remove_all(d);
}

TEST(CfdCli, BadInputExitsWithStatus2NamingThePath) {
  const fs::path d = temp_dir("bad");
  std::ofstream(d / "case.json")
      << R"({"case": "sedov", "cells": [8, 8, 8], "box": [[0, 1], [0, 1], [0, 1]], "energy": -1, "rho": 1,
             "p_ambient": 1, "steps": 2, "flux": "roe", "extra": true})";
  const CliRun r = run("cfd " + (d / "case.json").string() + " --out " + (d / "out").string(), d);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("/energy"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/flux"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/extra"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out" / "summary.json"));
  fs::remove_all(d);
}

TEST(CfdCli, AnInvertedBoxIsBadInputNamingTheBox) {
  // Was exit 1 with "key 'center' not found": the default centre of an inverted box lies outside it,
  // and the error for it looked up the absent "center" field.
  const fs::path d = temp_dir("box");
  std::ofstream(d / "case.json")
      << R"({"case": "sedov", "cells": [8, 8, 8], "box": [[0.5, -0.5], [-0.5, 0.5], [-0.5, 0.5]],
             "energy": 1, "rho": 1, "p_ambient": 1e-5, "steps": 2})";
  const CliRun r = run("cfd " + (d / "case.json").string() + " --out " + (d / "out").string(), d);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("/box/0"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("center"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST(CfdCli, WallCaseBadInputExitsWithStatus2AndTheShippedWedgeRuns) {
  const fs::path d = temp_dir("walls");
  std::ofstream(d / "case.json")
      << R"({"case": "supersonic_vortex", "cells_across": 8, "walls": "stairs", "r_outer": 0.5})";
  CliRun r = run("cfd " + (d / "case.json").string() + " --out " + (d / "out").string(), d);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("/walls"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("staircase"), std::string::npos) << r.output;  // what it accepts
  EXPECT_NE(r.output.find("/r_outer"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
  // an unknown redistribution of the cut cells
  std::ofstream(d / "srd.json")
      << R"({"case": "supersonic_vortex", "cells_across": 8, "walls": "cut_cell", "redistribution": "wsrd"})";
  r = run("cfd " + (d / "srd.json").string() + " --out " + (d / "out").string(), d);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("/redistribution"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
  // a block too big for --max-memory is refused at the field that sets its size
  std::ofstream(d / "big.json") << R"({"case": "supersonic_vortex", "cells_across": 1024})";
  r = run("cfd " + (d / "big.json").string() + " --out " + (d / "big").string() + " --max-memory 100M", d);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("/cells_across"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "big"));
  // the shipped staircase wedge (1.5 s): its summary and the shock's stations
  r = run("cfd " + std::string(BEAMRIDE_SOURCE_DIR) + "/studies/examples/cases/cfd-wedge.json --out " +
              (d / "w").string(),
          d);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("shock angle"), std::string::npos) << r.output;
  nlohmann::json s;
  std::ifstream(d / "w" / "summary.json") >> s;
  EXPECT_EQ(s["walls"], "staircase");
  EXPECT_NEAR(s["exact_shock_angle_deg"].get<double>(), 52.0138, 1e-3);
  EXPECT_NEAR(s["shock_angle_deg"].get<double>(), 59.14, 0.05);  // measured 59.1423 (docs/cfd.md)
  EXPECT_TRUE(fs::exists(d / "w" / "shock.csv"));
  EXPECT_TRUE(fs::exists(d / "w" / "profile.csv"));
  fs::remove_all(d);
}

// The supersonic vortex on a forest end to end (docs/cfd.md, "Adaptive refinement", the supersonic
// vortex on the forest): 8 cells across, t_end 0.5, its summary, profile.csv along the 45-degree ray
// and residual.csv; a refinement field the vortex refuses is exit 2 naming it, nothing written.
TEST(CfdCli, SupersonicVortexOnAForest) {
  const fs::path d = temp_dir("vortex_forest");
  std::ofstream(d / "bad.json") << R"({"case": "supersonic_vortex", "cells_across": 8, "walls": "cut_cell",
    "refinement": {"max_level": 1, "regrid_every": 2}})";
  CliRun r = run("cfd " + (d / "bad.json").string() + " --out " + (d / "out").string(), d);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("/refinement/regrid_every"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
  std::ofstream(d / "case.json") << R"({"case": "supersonic_vortex", "cells_across": 8, "walls": "cut_cell",
    "t_end": 0.5, "refinement": {"max_level": 1, "patch": 4}})";
  r = run("cfd " + (d / "case.json").string() + " --out " + (d / "out").string(), d);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("time march to t = 0.5"), std::string::npos) << r.output;
  nlohmann::json s;
  std::ifstream(d / "out" / "summary.json") >> s;
  EXPECT_EQ(s["time_s"].get<double>(), 0.5);
  EXPECT_EQ(s["refinement"]["max_level"], 1);
  EXPECT_EQ(s["refinement"]["patch"], 4);
  EXPECT_LT(s["l1_density_error"].get<double>(), 0.05);  // the block's at 8 cells: 2.5e-2 (docs/cfd.md)
  EXPECT_GT(s["fluid_cells"].get<long>(), 0);
  EXPECT_TRUE(fs::exists(d / "out" / "flow.vtk"));
  std::ifstream profile(d / "out" / "profile.csv"), residual(d / "out" / "residual.csv");
  std::string header;
  std::getline(profile, header);
  EXPECT_EQ(header, "x,rho,u,v,w,p");
  std::getline(residual, header);
  EXPECT_EQ(header, "step,t,density_residual");
  fs::remove_all(d);
}

TEST(CfdCli, SedovStepsAndBlastBodyForces) {
  const fs::path d = temp_dir("blast");
  std::ofstream(d / "sedov.json")
      << R"({"case": "sedov", "cells": [16, 16, 16], "box": [[-0.5, 0.5], [-0.5, 0.5], [-0.5, 0.5]],
    "energy": 1.0, "rho": 1.0, "p_ambient": 1e-5, "steps": 10, "source_radius_cells": 1.5, "vtk": false})";
  CliRun r = run("cfd " + (d / "sedov.json").string() + " --out " + (d / "s").string(), d);
  ASSERT_EQ(r.status, 0) << r.output;
  nlohmann::json s;
  std::ifstream(d / "s" / "summary.json") >> s;
  EXPECT_EQ(s["steps"], 10);
  EXPECT_GT(s["shock_radius_m"].get<double>(), 0.0);
  // at CFL 0.5 no signal has travelled more than 5 of the 6.5 cells to the boundary: energy exact
  EXPECT_NEAR(s["energy_relative_change"].get<double>(), 0.0, 1e-12);
  std::ofstream(d / "body.json")
      << R"({"case": "blast_body", "cells": [24, 16, 16], "box": [[-0.6, 0.6], [-0.4, 0.4], [-0.4, 0.4]],
    "energy": 1.0, "rho": 1.0, "p_ambient": 0.01, "blast_center": [-0.3, 0, 0], "source_radius_m": 0.1,
    "body": {"shape": "sphere", "center": [0.15, 0, 0], "radius_m": 0.18}, "t_end": 0.05, "vtk": false})";
  r = run("cfd " + (d / "body.json").string() + " --out " + (d / "b").string(), d);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream(d / "b" / "summary.json") >> s;
  EXPECT_GT(s["impulse_Ns"][0].get<double>(), 0.0);  // pushed away from the blast along +x
  EXPECT_LT(std::fabs(s["impulse_Ns"][1].get<double>()), 1e-6 * s["impulse_Ns"][0].get<double>());
  EXPECT_TRUE(fs::exists(d / "b" / "forces.csv"));
  fs::remove_all(d);
}

}  // namespace

// Every case bounded, end to end through build/beamride: a study's run count is its kinds' expanded
// count, checked before anything is expanded or run; memory limits within the machine's; pulses and
// aero flows whose step count is estimated before they start and bounded while they run; physical
// inputs within the models' ranges (README, "Commands" and "Limits"; docs/coupling.md, docs/aero.md).
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "tests/support/cli_helpers.hpp"

using beamride::testing::CommandResult;
using beamride::testing::run_beamride;
using beamride::testing::TempDir;
using beamride::testing::write_file;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

void expect_bad_input(const CommandResult& r, const std::string& where) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
}

// n values from 0 in steps of 1 cm: no two nodes related by a mirror
json steps_cm(int n) {
  json v = json::array();
  for (int k = 0; k < n; ++k) v.push_back(0.01 * k);
  return v;
}

json datamap_study(const json& axes, const std::string& symmetry = "none") {
  return {{"name", "map"}, {"kind", "datamap"},    {"vehicle", "type200"}, {"resolution", 6},
          {"threads", 1},  {"symmetry", symmetry}, {"axes", axes}};
}

json aero_study(const json& mach, const json& alpha) {
  return {{"name", "aero"}, {"kind", "aero"}, {"vehicle", "type200"}, {"resolution", 4},
          {"threads", 1},   {"mach", mach},   {"alpha_deg", alpha}};
}

}  // namespace

// A datamap study of 20 x 20 x 4 nodes under --max-runs 10 was one run when counted, so it ran 301
// runs before being stopped: the count is the kind's expansion, and the refusal comes before the
// database is touched.
TEST(BoundsCli, MaxRunsCountsTheDatamapNodes) {
  TempDir t;
  write_file(
      t.path / "map.json",
      datamap_study({{"y_m", steps_cm(20)}, {"z_m", steps_cm(20)}, {"tilt_deg", {0, 1, 2, 3}}}).dump());
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"validate", "map.json", "--max-runs", "10"},
        std::vector<std::string>{"run", "map.json", "--max-runs", "10", "--db", "r.db"}}) {
    const auto r = run_beamride(args, t.path);
    expect_bad_input(r, "at most 10 runs");
    EXPECT_NE(r.err.find("1600 runs"), std::string::npos) << r.err;  // symmetry none: every node
  }
  EXPECT_FALSE(fs::exists(t.path / "r.db"));
}

// aero: 2 Mach numbers x 2 angles are 4 runs (it ran all 4 under --max-runs 1); two variants of a
// 2-node map are 4 runs (reported as "found 2 runs").
TEST(BoundsCli, MaxRunsCountsAeroPointsAndVariantsTimesNodes) {
  TempDir t;
  write_file(t.path / "aero.json", aero_study({0.3, 0.5}, {0, 4}).dump());
  auto r = run_beamride({"run", "aero.json", "--max-runs", "1", "--db", "r.db"}, t.path);
  expect_bad_input(r, "at most 1 runs");
  EXPECT_NE(r.err.find("4 runs"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "r.db"));

  json map = datamap_study({{"y_m", {0.0, 0.01}}, {"z_m", {0.0}}, {"tilt_deg", {0}}});
  map["variants"] = {{{"name", "rays"}, {"source", "rays"}}, {{"name", "point"}, {"source", "max_point"}}};
  write_file(t.path / "variants.json", map.dump());
  r = run_beamride({"validate", "variants.json", "--max-runs", "3"}, t.path);
  expect_bad_input(r, "at most 3 runs");
  EXPECT_NE(r.err.find("found 4 runs"), std::string::npos) << r.err;
  r = run_beamride({"validate", "variants.json", "--max-runs", "4"}, t.path);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(", 4 runs"), std::string::npos) << r.out;
}

// A 201 x 201 x 81-node map took over 120 s to validate (every node expanded, then checked with a
// ray trace of 12 ms): the count refuses it at once, with the count after the symmetries. A quarter
// of it in each lateral direction here (101 x 101 x 41 nodes: over 40 minutes before).
TEST(BoundsCli, AHugeMapIsCountedNotExpanded) {
  TempDir t;
  json y = json::array(), tilt = json::array();
  for (int k = 0; k <= 100; ++k) y.push_back(-0.1 + 0.002 * k);
  for (int k = 0; k <= 40; ++k) tilt.push_back(0.2 * k);
  write_file(t.path / "huge.json",
             datamap_study({{"y_m", y}, {"z_m", y}, {"tilt_deg", tilt}}, "exact").dump());
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_beamride({"validate", "huge.json"}, t.path);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expect_bad_input(r, "at most 100000 runs");
  EXPECT_NE(r.err.find("expanded by kind datamap"), std::string::npos) << r.err;
  EXPECT_LT(seconds, 20.0);  // 0.3 s of CPU: generous for the sanitizer build on a loaded machine
}

namespace {

// The smallest coupled pulse: 4 cells per radius, axisymmetric, 5 t* (well under a second).
json tiny_pulse() {
  return {{"vehicle", "type200"}, {"resolution", 4},      {"mode", "axisymmetric"},
          {"max_tstar", 5},       {"end_quiet_tstar", 1}, {"threads", 1}};
}

// Two points at 4 cells per radius on a small box, a short time-accurate run each.
json tiny_aero() {
  return {{"vehicle", "type200"},
          {"mach", 0.3},
          {"alpha_deg", 0},
          {"resolution", 4},
          {"domain", {{"lateral", 2}, {"upstream", 2}, {"downstream", 4}}},
          {"duration_lengths", 3},
          {"average_lengths", 1},
          {"threads", 1}};
}

json with(json j, const json& changes) {
  for (const auto& [k, v] : changes.items()) j[k] = v;
  return j;
}

// Runs `beamride pulse` (or aero) on a case; nothing may be written when it is refused.
CommandResult run_case(const std::string& command, const fs::path& dir, const json& c) {
  write_file(dir / "case.json", c.dump());
  return run_beamride({command, "case.json", "--out", "out"}, dir);
}

// BEAMRIDE_ALLOW_OVERCOMMIT=1 for the commands run in this scope.
struct AllowOvercommit {
  AllowOvercommit() { setenv("BEAMRIDE_ALLOW_OVERCOMMIT", "1", 1); }
  ~AllowOvercommit() { unsetenv("BEAMRIDE_ALLOW_OVERCOMMIT"); }
};

}  // namespace

// max_memory_GB had no upper limit: 1e9 GB passed and the block was allocated until bad_alloc. Above
// the machine's memory it is refused before anything is allocated, unless the documented override
// is set.
TEST(BoundsCli, MemoryLimitsAboveTheMachineAreRefused) {
  TempDir t;
  auto r = run_case("pulse", t.path, with(tiny_pulse(), {{"max_memory_GB", 1e9}}));
  expect_bad_input(r, "/max_memory_GB");
  EXPECT_NE(r.err.find("BEAMRIDE_ALLOW_OVERCOMMIT=1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "out"));
  r = run_case("aero", t.path, with(tiny_aero(), {{"max_memory_GB", 1e9}}));
  expect_bad_input(r, "/max_memory_GB");
  EXPECT_FALSE(fs::exists(t.path / "out"));
  write_file(t.path / "sedov.json",
             R"({"case": "sedov", "cells": [8, 8, 8], "box": [[-0.5, 0.5], [-0.5, 0.5], [-0.5, 0.5]],
                "energy": 1.0, "rho": 1.0, "p_ambient": 1e-05, "t_end": 0.05})");
  r = run_beamride({"cfd", "sedov.json", "--out", "out", "--max-memory", "1000000T"}, t.path);
  expect_bad_input(r, "--max-memory");
  EXPECT_FALSE(fs::exists(t.path / "out"));

  // a datamap study at 1024 cells per radius with 1e9 GB passed validate and died of bad_alloc
  json map = datamap_study({{"y_m", {0.0}}, {"z_m", {0.0}}, {"tilt_deg", {0}}});
  map["resolution"] = 1024;
  map["max_memory_GB"] = 1e9;
  write_file(t.path / "map.json", map.dump());
  expect_bad_input(run_beamride({"validate", "map.json"}, t.path), "/max_memory_GB");
  json sp = with(tiny_pulse(), {{"name", "sp"}, {"kind", "single_pulse"}, {"max_memory_GB", 1e9}});
  write_file(t.path / "sp.json", sp.dump());
  expect_bad_input(run_beamride({"run", "sp.json", "--db", "r.db"}, t.path), "/max_memory_GB");
  EXPECT_FALSE(fs::exists(t.path / "r.db"));

  // the override lets the study through; the block's own estimate still bounds the 1024 map
  AllowOvercommit allow;
  EXPECT_EQ(run_beamride({"validate", "sp.json"}, t.path).status, 0);
}

// P1 with energy_J 1e-30 or cfl 1e-300, a pulse_design over 1e-30...1e-29 J and aero at Mach 1e-300
// stepped for ever: the schema's minimums refuse them, naming the field.
TEST(BoundsCli, InputsThatWouldStepForeverAreRefused) {
  TempDir t;
  expect_bad_input(run_case("pulse", t.path, with(tiny_pulse(), {{"energy_J", 1e-30}})), "/energy_J");
  expect_bad_input(run_case("pulse", t.path, with(tiny_pulse(), {{"cfl", 1e-300}})), "/cfl");
  expect_bad_input(run_case("aero", t.path, with(tiny_aero(), {{"mach", 1e-300}})), "/mach");
  expect_bad_input(
      run_case("aero", t.path, with(tiny_aero(), {{"mach", 1e-9}, {"duration_lengths", 100000}})), "/mach");
  EXPECT_FALSE(fs::exists(t.path / "out"));
  const json design = {{"name", "pd"},
                       {"kind", "pulse_design"},
                       {"pulse", tiny_pulse()},
                       {"design", {{{"name", "energy_J"}, {"lower", 1e-30}, {"upper", 1e-29}}}},
                       {"objective", {{"quantity", "dU_x_mps"}, {"goal", "maximize"}}},
                       {"optimizer", {{"kind", "ga"}}}};
  write_file(t.path / "pd.json", design.dump());
  const auto r = run_beamride({"validate", "pd.json"}, t.path);
  expect_bad_input(r, "/design/0");
  EXPECT_NE(r.err.find("energy bounds within"), std::string::npos) << r.err;
}

// Within the schema's ranges a case can still take too many steps: mach 0.01 over 100,000 passage
// times, a 1-mJ pulse under a small max_steps. The estimate (a lower bound: the time over the CFL
// step in still air) refuses them before anything is allocated, naming max_steps; steps x cells over
// the cost bound is refused at /resolution.
TEST(BoundsCli, TheStepEstimateRefusesCasesOverMaxSteps) {
  TempDir t;
  auto r = run_case("aero", t.path, with(tiny_aero(), {{"mach", 0.01}, {"duration_lengths", 100000}}));
  expect_bad_input(r, "/max_steps");
  EXPECT_NE(r.err.find("duration_lengths 100000"), std::string::npos) << r.err;
  r = run_case("pulse", t.path, with(tiny_pulse(), {{"energy_J", 0.001}, {"max_steps", 1000}}));
  expect_bad_input(r, "/max_steps");
  EXPECT_NE(r.err.find("max_tstar 5"), std::string::npos) << r.err;
  // within max_steps, but 1.5e8 steps of 129,024 cells: over the 1e13 cell updates of the cost bound
  r = run_case("pulse", t.path,
               {{"vehicle", "type200"},
                {"resolution", 16},
                {"mode", "3d"},
                {"energy_J", 0.001},
                {"cfl", 0.05},
                {"max_tstar", 2000},
                {"max_steps", 1000000000},
                {"threads", 1}});
  expect_bad_input(r, "/resolution");
  EXPECT_NE(r.err.find("at most 1e+13 cell updates"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "out"));
}

// A pulse or flow that reaches max_steps before it ends used to stop silently ("time_limit", or the
// aero point's reached_end = 0) with exit 0: it is a failure (exit 1) that says so.
TEST(BoundsCli, ReachingMaxStepsIsAFailure) {
  TempDir t;
  // the tiny pulse takes 54 steps (its estimate: at least 15), the aero point 384 (at least 208)
  auto r = run_case("pulse", t.path, with(tiny_pulse(), {{"max_steps", 20}}));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("max_steps: the pulse took 20 flow steps"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "out" / "summary.json"));
  r = run_case("aero", t.path, with(tiny_aero(), {{"max_steps", 300}}));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("max_steps: the flow took 300 steps"), std::string::npos) << r.err;
}

// energy_J 1e30, mass_kg 1e30 and altitude_m 86000 were accepted and failed at the first step: they
// are refused at validation, for a case file and a study alike.
TEST(BoundsCli, PhysicalInputsOutsideTheModelsRangesAreRefused) {
  TempDir t;
  for (const auto& [field, value] : std::vector<std::pair<std::string, double>>{
           {"energy_J", 1e30}, {"mass_kg", 1e30}, {"altitude_m", 86000}}) {
    expect_bad_input(run_case("pulse", t.path, with(tiny_pulse(), {{field, value}})), "/" + field);
    json sp = with(tiny_pulse(), {{"name", "sp"}, {"kind", "single_pulse"}, {field, value}});
    write_file(t.path / "sp.json", sp.dump());
    expect_bad_input(run_beamride({"validate", "sp.json"}, t.path), "/" + field);
  }
  expect_bad_input(run_case("aero", t.path, with(tiny_aero(), {{"mass_kg", 1e30}})), "/mass_kg");
  EXPECT_FALSE(fs::exists(t.path / "out"));
}

// A database of a newer schema was exit 1 from run and 2 from merge; both are 2 now (an input this
// version cannot use), and neither writes to it.
TEST(BoundsCli, ANewerDatabaseIsBadInputForRunAndMerge) {
  TempDir t;
  write_file(t.path / "q.json", beamride::testing::many_masses_study(2, "q"));
  ASSERT_EQ(run_beamride({"run", "q.json", "--db", "new.db", "--progress", "none"}, t.path).status, 0);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((t.path / "new.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA user_version = 999", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  auto r = run_beamride({"run", "q.json", "--db", "new.db", "--progress", "none"}, t.path);
  expect_bad_input(r, "newer than this beamride");
  r = run_beamride({"merge", "out.db", "new.db"}, t.path);
  expect_bad_input(r, "newer");
  EXPECT_EQ(beamride::testing::sql_int(t.path / "new.db", "PRAGMA user_version"), 999);
}

// --fresh while another live process runs the study is refused (it would delete that process's
// runs): bad usage, exit 2 naming --fresh (it was 1).
TEST(BoundsCli, FreshDuringAnotherRunIsBadUsage) {
  TempDir t;
  write_file(t.path / "flights.json", beamride::testing::ga_flights_study(40));
  const pid_t other = beamride::testing::spawn_beamride(
      {"run", "flights.json", "--db", "r.db", "--jobs", "1", "--progress", "none"}, t.path);
  beamride::testing::wait_for_complete_runs(t.path / "r.db", 1, other);
  const auto r =
      run_beamride({"run", "flights.json", "--db", "r.db", "--fresh", "--progress", "none"}, t.path);
  kill(other, SIGKILL);
  beamride::testing::wait_for_exit(other);
  expect_bad_input(r, "--fresh");
  EXPECT_NE(r.err.find("is being run by another process"), std::string::npos) << r.err;
}

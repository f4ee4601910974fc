// End to end: a tiny CFD data-map (6 cells per reference radius, a 24 x 32 ray pattern, 3 t*) built
// through the study runner (`beamride run` a datamap study, `beamride datamap build --builder cfd
// --from-study`): killed in the middle and resumed it gives the same map as an uninterrupted build,
// --jobs 1 and --jobs 2 the same map, a node the symmetries give equals the node computed explicitly,
// the on-axis node equals `beamride pulse` of the same case, and a flight on the map is deterministic.
// (MPI: tests/studies/test_mpi.cpp.)
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tests/support/cli_helpers.hpp"

using namespace beamride::testing;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// The pulse of every node: small and quick (about 0.2 s of CPU a node in 3-D with its symmetry plane).
const json kCase = {{"vehicle", "type200"}, {"resolution", 6}, {"max_tstar", 3}, {"end_quiet_tstar", 1},
                    {"rings", 24},          {"azimuths", 32},  {"threads", 1}};

json study(const std::string& name, const json& axes, const std::string& symmetry = "exact") {
  json s = kCase;
  s["name"] = name;
  s["kind"] = "datamap";
  s["axes"] = axes;
  s["symmetry"] = symmetry;
  return s;
}

// y = -3, 0, 3 cm (beyond the uniform beam's 1.9-cm dead band), z = 0, tilt 0 and 2 deg: 6 nodes, 5
// pulses (at tilt 0 the y -> -y mirror gives y = -3 cm).
const json kTinyAxes = {{"y_m", {-0.03, 0.0, 0.03}}, {"z_m", {0.0}}, {"tilt_deg", {0, 2}}};

json load(const fs::path& p) {
  return json::parse(read_file(p));
}

// Builds the map of `name` from db into out (relative to dir); returns the file's JSON.
json build_map(const fs::path& dir, const std::string& db, const std::string& name, const std::string& out) {
  const auto r = run_beamride(
      {"datamap", "build", "--builder", "cfd", "--from-study", name, "--db", db, "-o", out}, dir);
  EXPECT_EQ(r.status, 0) << r.err;
  return r.status == 0 ? load(dir / out) : json();
}

double max_abs(const json& values) {
  double m = 0;
  for (const char* k : {"dU_mps", "dOmega_radps"})
    for (const auto& t : values.at(k))
      for (const auto& x : t) m = std::max(m, std::abs(x.get<double>()));
  return m;
}

}  // namespace

// The nodes are pulse cases: `walls` reaches them. A name that is not a wall model is refused at /walls
// with the nearest one when the study is read; cut cells at 8 cells per radius reach the node's pulse,
// whose 3-D block the solver refuses (4 cells split by the 3-mm shroud, too much to cover): the node
// fails naming /walls, where staircase walls run.
TEST(DatamapCli, NodesTakeTheWallsOfThePulseCase) {
  TempDir t;
  json s = study("walls", {{"y_m", {0.03}}, {"z_m", {0.0}}, {"tilt_deg", {2}}});
  s["resolution"] = 8;
  s["walls"] = "cutcel";
  write_file(t.path / "bad.json", s.dump());
  auto r = run_beamride({"validate", "bad.json"}, t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("/walls"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cut_cell"), std::string::npos) << r.err;
  s["walls"] = "cut_cell";
  write_file(t.path / "cut.json", s.dump());
  r = run_beamride({"run", "cut.json", "--db", "w.db", "--progress", "none"}, t.path);
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(sql_int(t.path / "w.db", "SELECT COUNT(*) FROM runs WHERE status = 'failed'"), 1);
  const std::string error = sql_text(t.path / "w.db", "SELECT error FROM runs");
  EXPECT_NE(error.find("/walls"), std::string::npos) << error;
}

TEST(DatamapCli, KilledBuildResumesToTheSameMapAndJobsDoNotMatter) {
  TempDir t;
  write_file(t.path / "tiny.json", study("tiny", kTinyAxes).dump());

  // uninterrupted, two worker threads
  auto r = run_beamride({"run", "tiny.json", "--db", "a.db", "--jobs", "2", "--progress", "none"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(sql_int(t.path / "a.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 5);
  const json a = build_map(t.path, "a.db", "tiny", "a.map.json");
  ASSERT_FALSE(a.is_null());
  EXPECT_EQ(a["builder"], "cfd");
  EXPECT_EQ(a["resolution"]["computed_nodes"], 5);
  EXPECT_EQ(a["resolution"]["cells_per_radius"], 6);

  // one thread, killed (SIGKILL) after two nodes, then resumed
  const pid_t pid =
      spawn_beamride({"run", "tiny.json", "--db", "b.db", "--jobs", "1", "--progress", "none"}, t.path);
  wait_for_complete_runs(t.path / "b.db", 2, pid);
  kill(pid, SIGKILL);
  const int status = wait_for_exit(pid);
  ASSERT_FALSE(HasFatalFailure()) << read_file(t.path / ".bg.err");
  ASSERT_EQ(status, 128 + SIGKILL);
  const long long done = sql_int(t.path / "b.db", "SELECT count(*) FROM runs WHERE status = 'complete'");
  ASSERT_LT(done, 5) << "the kill came too late to test anything";
  // an incomplete study is no map: exit 2 naming a missing node, nothing written
  r = run_beamride(
      {"datamap", "build", "--builder", "cfd", "--from-study", "tiny", "--db", "b.db", "-o", "b.map.json"},
      t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("node (y, z) = ("), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "b.map.json"));

  const auto complete_runs = [&] {
    const auto q =
        run_beamride({"query", "SELECT id, run_key, finished_at, wall_s FROM runs WHERE status = 'complete'",
                      "--db", "b.db", "--format", "csv"},
                     t.path);
    EXPECT_EQ(q.status, 0) << q.err;
    std::vector<std::string> lines;
    std::istringstream in(q.out);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  };
  const std::vector<std::string> before = complete_runs();
  ASSERT_EQ(before.size(), static_cast<std::size_t>(done) + 1);  // and the header

  r = run_beamride({"run", "tiny.json", "--db", "b.db", "--jobs", "1", "--progress", "none"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(sql_int(t.path / "b.db", "SELECT count(*) FROM runs"), 5);
  EXPECT_EQ(sql_int(t.path / "b.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 5);
  // the nodes complete before the kill were kept, not computed again
  const std::vector<std::string> after = complete_runs();
  for (const std::string& l : before) EXPECT_NE(std::find(after.begin(), after.end(), l), after.end()) << l;
  const json b = build_map(t.path, "b.db", "tiny", "b.map.json");
  ASSERT_FALSE(b.is_null());
  // bitwise: the JSON numbers round-trip
  EXPECT_EQ(a["axes"], b["axes"]);
  EXPECT_EQ(a["values"], b["values"]);
  EXPECT_GT(max_abs(a["values"]), 0.1);
}

TEST(DatamapCli, MirroredNodesEqualTheNodesComputedExplicitly) {
  TempDir t;
  // y = +-3 cm, z = +-2 cm, tilt 0 and 2 deg: 8 nodes. exact computes 3 of them (at tilt 0 the four
  // are mirror images; at tilt 2 the z -> -z mirror), none all 8.
  const json axes = {{"y_m", {-0.03, 0.03}}, {"z_m", {-0.02, 0.02}}, {"tilt_deg", {0, 2}}};
  write_file(t.path / "exact.json", study("exact", axes).dump());
  write_file(t.path / "none.json", study("none", axes, "none").dump());
  for (const char* s : {"exact.json", "none.json"}) {
    const auto r = run_beamride({"run", s, "--db", "r.db", "--jobs", "2", "--progress", "none"}, t.path);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const json e = build_map(t.path, "r.db", "exact", "exact.map.json");
  const json n = build_map(t.path, "r.db", "none", "none.map.json");
  ASSERT_FALSE(e.is_null());
  ASSERT_FALSE(n.is_null());
  EXPECT_EQ(e["resolution"]["computed_nodes"], 3);
  EXPECT_EQ(n["resolution"]["computed_nodes"], 8);
  const double scale = max_abs(n["values"]);
  ASSERT_GT(scale, 0.1);
  // The mirrors map the grid and the ray pattern onto themselves: round-off only (the sums of the
  // deposition and the loads run in a different order), far below the discretisation error.
  for (const char* k : {"dU_mps", "dOmega_radps"})
    for (std::size_t i = 0; i < 8; ++i)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(e["values"][k][i][c].get<double>(), n["values"][k][i][c].get<double>(), 1e-9 * scale)
            << k << " node " << i << " component " << c;
  // and the mirrored values are not trivially equal: the lateral response changes sign
  // (nodes 1 and 3: y = -3 cm, tilt 2 deg, z = -2 and +2 cm)
  EXPECT_LT(n["values"]["dU_mps"][1][2].get<double>() * n["values"]["dU_mps"][3][2].get<double>(), 0.0);
}

TEST(DatamapCli, OnAxisNodeIsThePulseAndFlightsOnTheMapAreDeterministic) {
  TempDir t;
  write_file(t.path / "tiny.json", study("tiny", kTinyAxes).dump());
  auto r = run_beamride({"run", "tiny.json", "--db", "r.db", "--jobs", "2", "--progress", "none"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json m = build_map(t.path, "r.db", "tiny", "tiny.map.json");
  ASSERT_FALSE(m.is_null());

  // The same case as a single pulse (3-D with its symmetry plane, as the node): the same increments.
  json c = kCase;
  c["mode"] = "3d";
  c["history_every"] = 20;
  write_file(t.path / "axis.json", c.dump());
  r = run_beamride({"pulse", "axis.json", "--out", "axis"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json s = load(t.path / "axis" / "summary.json");
  const std::size_t on_axis = 1 * 2 + 0;  // (iy = 1, iz = 0, it = 0): y slowest, tilt fastest
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(m["values"]["dU_mps"][on_axis][k].get<double>(), s["dU_mps"][k].get<double>()) << k;
    EXPECT_EQ(m["values"]["dOmega_radps"][on_axis][k].get<double>(), s["dOmega_radps"][k].get<double>()) << k;
  }
  const double dU = s["dU_mps"][0].get<double>();
  EXPECT_GT(dU, 0.5);                                            // about 0.9 m/s at this resolution
  EXPECT_LT(std::abs(s["dU_mps"][1].get<double>()), 1e-9 * dU);  // on the axis: no lateral response
  EXPECT_LT(std::abs(s["dOmega_radps"][2].get<double>()), 1e-9 * dU);

  // A flight on the map, twice in two databases: identical trajectories.
  const json flight = {{"name", "on-cfd"},
                       {"kind", "flight"},
                       {"vehicle", "type200"},
                       {"map", (t.path / "tiny.map.json").string()},
                       {"initial_offset_m", {0.0, 0.025, 0.0}},
                       {"stop", {{"duration_s", 2.0}}},
                       {"controller", {{"kind", "tracking"}}},
                       {"seeds", {1}}};
  write_file(t.path / "flight.json", flight.dump());
  std::string trajectories[2];
  for (int i = 0; i < 2; ++i) {
    const std::string db = "f" + std::to_string(i) + ".db";
    r = run_beamride({"run", "flight.json", "--db", db, "--progress", "none"}, t.path);
    ASSERT_EQ(r.status, 0) << r.err;
    r = run_beamride(
        {"query",
         "SELECT pulse, t_s, x_m, y_m, z_m, vx_mps, vy_mps, vz_mps, p_radps, q_radps, r_radps, qw, qx, "
         "qy, qz, beam_y_m, beam_z_m FROM trajectory ORDER BY pulse",
         "--db", db, "--format", "csv"},
        t.path);
    ASSERT_EQ(r.status, 0) << r.err;
    trajectories[i] = r.out;
  }
  EXPECT_GT(std::count(trajectories[0].begin(), trajectories[0].end(), '\n'), 20);
  EXPECT_EQ(trajectories[0], trajectories[1]);
}

TEST(DatamapCli, CompareAndCrossValidation) {
  TempDir t;
  // Two linear tables that differ only in dR per unit offset (-100 and -200 rad/s per m): the
  // difference at y = 2 cm is 2 rad/s, everything else equal.
  for (const char* k : {"100", "200"}) {
    const auto r =
        run_beamride({"datamap", "build", "--builder", "table", "-o", std::string("t") + k + ".json",
                      "--option", std::string("angular_per_offset_radps_per_m=-") + k, "--y-m",
                      "-0.02:0.02:5", "--z-m", "0:0:1", "--tilt-deg", "0:4:3"},
                     t.path);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  auto r = run_beamride(
      {"datamap", "compare", "t100.json", "t200.json", "--format", "json", "--report", "cmp.html"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json c = json::parse(r.out);
  EXPECT_EQ(c["common_points"], 5);
  EXPECT_NEAR(c["max_abs_difference"]["dR_radps"].get<double>(), 2.0, 1e-12);
  for (const char* k : {"dU_mps", "dV_mps", "dW_mps", "dP_radps", "dQ_radps"})
    EXPECT_EQ(c["max_abs_difference"][k].get<double>(), 0.0) << k;
  EXPECT_NEAR(c["rows"][4]["dR_radps_A"].get<double>(), -100 * 0.02, 1e-12);
  const std::string html = read_file(t.path / "cmp.html");
  EXPECT_NE(html.find("vega-lite"), std::string::npos);
  EXPECT_NE(html.find("Angular-velocity increments"), std::string::npos);
  r = run_beamride({"datamap", "compare", "t100.json", "t100.json"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("dR_radps 0\n"), std::string::npos) << r.out;

  // the linear table is linear along y: no cross-validation error
  r = run_beamride({"datamap", "crossval", "t100.json", "--format", "json"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json cv = json::parse(r.out);
  ASSERT_FALSE(cv.empty());
  for (const auto& row : cv) {
    EXPECT_LT(row["trilinear_max"].get<double>(), 1e-12) << row.dump();
    EXPECT_LT(row["cubic_max"].get<double>(), 1e-12) << row.dump();
  }
  // a cubic map: the file says so
  r = run_beamride(
      {"datamap", "build", "--builder", "table", "-o", "cubic.json", "--interpolation", "monotone_cubic"},
      t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(load(t.path / "cubic.json")["interpolation"], "monotone_cubic");

  // bad input: exit 2 naming what was wrong, nothing written
  struct Bad {
    std::vector<std::string> args;
    const char* named;
  } bad[] = {{{"datamap", "compare", "t100.json", "missing.json"}, "missing.json"},
             {{"datamap", "compare", "t100.json", "t200.json", "--format", "xml"}, "--format"},
             {{"datamap", "compare", "t100.json", "t200.json", "--tilt-deg", "nan"}, "--tilt-deg"},
             {{"datamap", "compare", "t100.json", "t200.json", "--report", "no/dir/r.html"}, "--report"},
             {{"datamap", "crossval", "missing.json"}, "missing.json"},
             {{"datamap", "build", "--builder", "table", "-o", "x.json", "--interpolation", "spline"},
              "--interpolation"}};
  for (const Bad& b : bad) {
    r = run_beamride(b.args, t.path);
    EXPECT_EQ(r.status, 2) << b.named << ": " << r.err;
    EXPECT_NE(r.err.find(b.named), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(t.path / "x.json"));
}

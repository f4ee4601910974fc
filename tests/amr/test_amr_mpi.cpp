// A forest partitioned over MPI ranks through `mpirun beamride cfd` (docs/cfd.md, "Adaptive
// refinement"): small Sedov blasts with regrids that move the partition, 2-D, 3-D and axisymmetric, give
// under `mpirun -n 1`, `-n 2` and `-n 3` the plain one-process summary.json bit for bit (every number but
// the run's timing and its ranks) and byte-identical flow.vtk and profile.csv; the summary reports the
// ranks and their leaves (really split). An error on rank 0 alone (no shell to measure) ends every rank
// with the one-process exit status 1 and writes nothing (a blast too weak to measure); bad input exits 2
// naming the field.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <numeric>
#include <string>

#include "tests/support/cli_helpers.hpp"

namespace beamride {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::read_file;
using testing::run_beamride;
using testing::TempDir;
using testing::write_file;

// Exit status of `mpirun -n ranks beamride COMMAND case.json --out out` in dir (124: it hung), its output
// in log. The guard against a hang is 300 s: the 32-cell pulse on 3 oversubscribed ranks took 115 s with
// the 2 cores loaded (load average 7), so 120 s was a flake, not a hang.
int mpirun_cfd(const fs::path& dir, int ranks, const std::string& out, std::string& log,
               const std::string& command = "cfd") {
  const std::string cmd = "cd " + dir.string() +
                          " && timeout 300 mpirun --allow-run-as-root --oversubscribe -n " +
                          std::to_string(ranks) + " " + BEAMRIDE_BINARY + " " + command +
                          " case.json --out " + out + " >" + out + ".log 2>&1";
  const int raw = std::system(cmd.c_str());
  log = read_file(dir / (out + ".log"));
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// The summary without what depends on the run's timing and ranks.
json comparable(json s) {
  for (const char* k : {"wall_s", "cell_updates_per_s", "threads"}) s.erase(k);
  for (const char* k : {"ranks", "leaves_per_rank_initial", "leaves_per_rank_final"})
    s["refinement"].erase(k);
  return s;
}

// The plain run against mpirun -n 1, 2, 3.
void expect_same_on_ranks(const std::string& case_json) {
  TempDir d;
  write_file(d.path / "case.json", case_json);
  const auto plain = run_beamride({"cfd", "case.json", "--out", "plain"}, d.path);
  ASSERT_EQ(plain.status, 0) << plain.out << plain.err;
  const json one = json::parse(read_file(d.path / "plain" / "summary.json"));
  EXPECT_EQ(one["refinement"]["ranks"], 1);
  const std::string vtk = read_file(d.path / "plain" / "flow.vtk"),
                    profile = read_file(d.path / "plain" / "profile.csv");
  ASSERT_GT(vtk.size(), 1000u);
  for (int n : {1, 2, 3}) {
    const std::string out = "n" + std::to_string(n);
    std::string log;
    ASSERT_EQ(mpirun_cfd(d.path, n, out, log), 0) << n << " ranks: " << log;
    EXPECT_NE(log.find("shock radius"), std::string::npos) << log;
    // rank 0 alone prints its line
    EXPECT_EQ(log.find("results in"), log.rfind("results in")) << log;
    const json s = json::parse(read_file(d.path / out / "summary.json"));
    EXPECT_EQ(comparable(s), comparable(one)) << n << " ranks";
    EXPECT_TRUE(read_file(d.path / out / "flow.vtk") == vtk) << n << " ranks: flow.vtk differs";
    EXPECT_TRUE(read_file(d.path / out / "profile.csv") == profile) << n << " ranks: profile.csv differs";
    // the leaves really split, and the regrids moved the partition
    const json& f = s["refinement"];
    EXPECT_EQ(f["ranks"], n);
    for (const char* k : {"leaves_per_rank_initial", "leaves_per_rank_final"}) {
      const auto per = f[k].get<std::vector<long>>();
      ASSERT_EQ(per.size(), std::size_t(n)) << k;
      for (long l : per) EXPECT_GT(l, 0) << k << " on " << n << " ranks";
    }
    const auto final_leaves = f["leaves_per_rank_final"].get<std::vector<long>>();
    EXPECT_EQ(std::accumulate(final_leaves.begin(), final_leaves.end(), 0L), f["leaves_final"].get<long>());
    if (n > 1) {
      EXPECT_NE(f["leaves_per_rank_initial"], f["leaves_per_rank_final"]);
    }
  }
}

// 40 leaves to 88 over 32 steps (levels 1-3 of 4^2 patches)
TEST(AmrMpi, Sedov2dSameOnOneTwoThreeRanks) {
  expect_same_on_ranks(
      R"({"case": "sedov", "cells": [64, 64, 1], "box": [[-0.5, 0.5], [-0.5, 0.5], [0, 1]], "energy": 1,
 "rho": 1, "p_ambient": 1e-3, "t_end": 0.01, "cfl": 0.4,
 "refinement": {"max_level": 3, "min_level": 1, "patch": 4, "threshold": 0.1, "regrid_every": 2}})");
}

// the octant, symmetry planes: 71 leaves to 92 over 33 steps (levels 1-2 of 4^3 patches)
TEST(AmrMpi, Sedov3dSameOnOneTwoThreeRanks) {
  expect_same_on_ranks(
      R"({"case": "sedov", "cells": [32, 32, 32], "box": [[0, 0.5], [0, 0.5], [0, 0.5]], "center": [0, 0, 0],
 "boundaries": {"x_lo": "symmetry", "y_lo": "symmetry", "z_lo": "symmetry"},
 "energy": 1.0, "rho": 1.0, "p_ambient": 1e-5, "t_end": 0.002, "cfl": 0.4,
 "refinement": {"max_level": 2, "min_level": 1, "patch": 4, "threshold": 0.2, "regrid_every": 2}})");
}

// on the axis: 38 leaves to 50 over 42 steps (levels 1-2 of 4^2 patches)
TEST(AmrMpi, AxisymmetricSedovSameOnOneTwoThreeRanks) {
  expect_same_on_ranks(
      R"({"case": "sedov", "cells": [64, 32, 1], "box": [[-0.5, 0.5], [0, 0.5], [-0.5, 0.5]],
 "energy": 1.0, "rho": 1.0, "p_ambient": 1e-5, "t_end": 0.004, "cfl": 0.4,
 "boundaries": {"x_lo": "slip-wall", "x_hi": "slip-wall", "y_hi": "slip-wall"},
 "refinement": {"axisymmetric": true, "max_level": 2, "min_level": 1, "patch": 4, "threshold": 0.05,
                "regrid_every": 2}})");
}

// A blast too weak to compress a shell, so the shock radius (measured on rank 0 from the gathered cells)
// fails there alone: every rank ends, with the one-process status 1 and message, nothing written. Bad
// input: exit 2 naming the field on every rank, nothing written.
TEST(AmrMpi, AnErrorOnOneRankEndsThemAllAndBadInputExitsTwo) {
  TempDir d;
  write_file(
      d.path / "case.json",
      R"({"case": "sedov", "cells": [32, 32, 1], "box": [[-0.5, 0.5], [-0.5, 0.5], [0, 1]], "energy": 1e-9,
 "rho": 1, "p_ambient": 1e-3, "t_end": 0.001, "cfl": 0.4,
 "refinement": {"max_level": 1, "min_level": 0, "patch": 8, "threshold": 0.1, "regrid_every": 2}})");
  const auto plain = run_beamride({"cfd", "case.json", "--out", "plain"}, d.path);
  ASSERT_EQ(plain.status, 1) << plain.out << plain.err;
  ASSERT_NE(plain.err.find("no compressed shell"), std::string::npos) << plain.err;
  std::string log;
  EXPECT_EQ(mpirun_cfd(d.path, 2, "n2", log), 1) << log;
  EXPECT_NE(log.find("no compressed shell"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d.path / "n2" / "summary.json"));
  EXPECT_FALSE(fs::exists(d.path / "n2" / "flow.vtk"));

  write_file(
      d.path / "case.json",
      R"({"case": "sedov", "cells": [64, 64, 1], "box": [[-0.5, 0.5], [-0.5, 0.5], [0, 1]], "energy": 1,
 "rho": 1, "p_ambient": 1e-3, "t_end": 0.01, "cfl": 0.4,
 "refinement": {"max_level": 3, "min_level": 1, "patch": 5, "threshold": 0.1, "regrid_every": 2}})");
  EXPECT_EQ(mpirun_cfd(d.path, 2, "bad", log), 2) << log;
  EXPECT_NE(log.find("patch"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d.path / "bad"));
}

// One coupled pulse over the ranks (`mpirun beamride pulse` with `refinement`, docs/coupling.md "The pulse
// on the forest"): on 1, 2 and 3 ranks the one-process history.csv byte for byte, its summary (but the
// timing) and its pictures of the flow (--fields 3: the forest's cells gathered to rank 0); the forest has
// coarse-fine faces (levels 0-2 at 32 cells per radius) and regrids every 4 steps, so the partition moves. A
// case on the uniform block exits 2 naming /refinement and writes nothing.
TEST(AmrMpi, APulseOverOneTwoThreeRanksIsTheOneProcessPulse) {
  TempDir d;
  write_file(d.path / "case.json",
             R"({"vehicle": "type200", "resolution": 32, "mode": "axisymmetric", "walls": "cut_cell",
 "threads": 1, "refinement": {"max_level": 2, "min_level": 0, "patch": 8, "regrid_every": 4}})");
  const auto plain = run_beamride({"pulse", "case.json", "--out", "plain", "--fields", "3"}, d.path);
  ASSERT_EQ(plain.status, 0) << plain.out << plain.err;
  const std::string history = read_file(d.path / "plain" / "history.csv");
  const auto pictures = [&](const std::string& out) {  // the series and the three VTK files
    std::string all = read_file(d.path / out / "flow.vtk.series");
    for (int k = 0; k < 3; ++k) all += read_file(d.path / out / ("flow_000" + std::to_string(k) + ".vtk"));
    return all;
  };
  const std::string plain_pictures = pictures("plain");
  ASSERT_GT(plain_pictures.size(), 3000u);
  json summary = json::parse(read_file(d.path / "plain" / "summary.json"));
  const auto timeless = [](json s) {
    for (const char* k : {"wall_s", "flow_wall_s", "setup_wall_s", "source_wall_s", "cell_updates_per_s"})
      s.erase(k);
    return s;
  };
  // levels in use: the leaf cells below the finest lattice's (grid), and changing over the pulse, so
  // coarse-fine faces and regrids are in play
  const double lattice = summary["grid"][0].get<double>() * summary["grid"][1].get<double>();
  ASSERT_LT(summary["leaf_cells_initial"].get<double>(), 0.9 * lattice);
  ASSERT_NE(summary["leaf_cells_mean"].get<double>(), summary["leaf_cells_initial"].get<double>());
  for (int n = 1; n <= 3; ++n) {
    std::string log;
    const std::string out = "n" + std::to_string(n);
    ASSERT_EQ(mpirun_cfd(d.path, n, out, log, "pulse --fields 3"), 0) << n << " ranks: " << log;
    EXPECT_EQ(read_file(d.path / out / "history.csv"), history) << n << " ranks";
    EXPECT_TRUE(pictures(out) == plain_pictures) << n << " ranks: the pictures differ";
    EXPECT_EQ(timeless(json::parse(read_file(d.path / out / "summary.json"))), timeless(summary)) << n;
    if (n > 1) {
      EXPECT_NE(log.find("over " + std::to_string(n) + " MPI ranks"), std::string::npos) << log;
    }
  }

  write_file(d.path / "uniform.json", R"({"vehicle": "type200", "resolution": 16, "mode": "axisymmetric"})");
  fs::rename(d.path / "uniform.json", d.path / "case.json");
  std::string log;
  EXPECT_EQ(mpirun_cfd(d.path, 2, "uniform", log, "pulse"), 2) << log;
  EXPECT_NE(log.find("/refinement"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d.path / "uniform"));
}

}  // namespace
}  // namespace beamride

// The forest's embedded body partitioned over MPI ranks (docs/cfd.md, "Adaptive refinement", cut-cell
// walls on several ranks): the cut-cell cases of test_amr_cut.cpp run by amr_body_worker under
// `mpirun -n 1`, `-n 2` and `-n 3` give the one-process run bit for bit: every step's wall load (force
// and moment) and leaf count, the conserved totals before and after, and every cell's state and fluid
// fraction at the end. The cases: the 2-D cylinder with two pressure bumps and regrids (patches of 8:
// windows two ghost layers deep), a sphere on the axis of an axisymmetric forest in a stream with bumps
// (patches of 4: three layers) and a small 3-D sphere (patches of 4). The refusals raise on every rank
// the one-process error, type and message, without a hang, and the forest runs on without the body.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <string>

#include "tests/support/cli_helpers.hpp"

namespace beamride {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::TempDir;

// Exit status of amr_body_worker on the case (under `mpirun -n ranks` if ranks > 0, else plain; 124: it
// hung), its output in log.
int run_worker(const fs::path& dir, const std::string& name, int ranks, const std::string& out,
               std::string& log) {
  const std::string launch =
      ranks > 0 ? "timeout 300 mpirun --allow-run-as-root --oversubscribe -n " + std::to_string(ranks) + " "
                : "timeout 300 ";
  const std::string cmd = "cd " + dir.string() + " && " + launch + AMR_BODY_WORKER + " " + name + " " + out +
                          " >" + out + ".log 2>&1";
  const int raw = std::system(cmd.c_str());
  log = read_file(dir / (out + ".log"));
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// The worker's text report as key -> value.
std::map<std::string, std::string> report(const fs::path& file) {
  std::map<std::string, std::string> r;
  std::istringstream in(read_file(file));
  for (std::string line; std::getline(in, line);) {
    const auto sp = line.find(' ');
    r[line.substr(0, sp)] = sp == std::string::npos ? "" : line.substr(sp + 1);
  }
  return r;
}

std::vector<long> longs(const std::string& s) {
  std::vector<long> v;
  std::istringstream in(s);
  for (long x; in >> x;) v.push_back(x);
  return v;
}

void expect_same_on_ranks(const std::string& name) {
  TempDir d;
  std::string log;
  ASSERT_EQ(run_worker(d.path, name, 0, "plain", log), 0) << log;
  const std::string one = read_file(d.path / "plain.bin");
  auto base = report(d.path / "plain.txt");
  ASSERT_GT(one.size(), 1000u);
  ASSERT_GT(std::stol(base["cut_cells"]), 10) << "the body has cut cells";
  std::printf("%s, one process: %s cut cells, %s leaves (initial %s), %s s (loaded machine)\n", name.c_str(),
              base["cut_cells"].c_str(), base["leaves_final"].c_str(), base["leaves_initial"].c_str(),
              base["wall_s"].c_str());
  for (int n : {1, 2, 3}) {
    const std::string out = "n" + std::to_string(n);
    ASSERT_EQ(run_worker(d.path, name, n, out, log), 0) << n << " ranks: " << log;
    EXPECT_TRUE(read_file(d.path / (out + ".bin")) == one) << n << " ranks: the state or the loads differ";
    auto r = report(d.path / (out + ".txt"));
    EXPECT_EQ(r["ranks"], std::to_string(n));
    for (const char* k :
         {"cut_cells", "small_cells", "solid_cells", "cut_patches", "leaves_initial", "leaves_final"})
      EXPECT_EQ(r[k], base[k]) << k << " on " << n << " ranks";
    // the leaves really split over the ranks
    for (const char* k : {"per_rank_initial", "per_rank_final"}) {
      const std::vector<long> per = longs(r[k]);
      ASSERT_EQ(per.size(), std::size_t(n)) << k;
      for (const long l : per) EXPECT_GT(l, 0) << k << " on " << n << " ranks";
      EXPECT_EQ(std::accumulate(per.begin(), per.end(), 0L),
                std::stol(base[std::string(k) == "per_rank_initial" ? "leaves_initial" : "leaves_final"]));
    }
    std::printf("%s, %d ranks: leaves per rank %s -> %s, %s s (loaded machine)\n", name.c_str(), n,
                r["per_rank_initial"].c_str(), r["per_rank_final"].c_str(), r["wall_s"].c_str());
  }
}

// The wall impulse of the bumps and the regrids are checked for physics in AmrCutCell.* (one process);
// here that every number is the one process's.
TEST(AmrMpiBody, CylinderWithBumpsAndRegridsSameOnOneTwoThreeRanks) {
  expect_same_on_ranks("cylinder");
}
TEST(AmrMpiBody, AxisymmetricSphereOnTheAxisSameOnOneTwoThreeRanks) {
  expect_same_on_ranks("axisphere");
}
TEST(AmrMpiBody, Sphere3dSameOnOneTwoThreeRanks) {
  expect_same_on_ranks("sphere3d");
}

// A distance 100 times too large (the body's tag misses patches a window reads) and a plate thinner
// than the cell: on 2 and 3 ranks every rank raises the one-process std::invalid_argument with its
// message, and steps on without the body (a rank left waiting would time out).
TEST(AmrMpiBody, RefusalsRaiseTheSameErrorOnEveryRank) {
  for (const std::string name : {"steep", "plate"}) {
    TempDir d;
    std::string log;
    ASSERT_EQ(run_worker(d.path, name, 0, "plain", log), 0) << log;
    const std::string one = read_file(d.path / "plain.rank0.err");
    ASSERT_EQ(one.rfind("invalid_argument: AmrSolver::set_body", 0), 0u) << one;
    EXPECT_NE(one.find(name == "steep" ? "max_level" : "thinner than the cell"), std::string::npos) << one;
    for (int n : {2, 3}) {
      const std::string out = "n" + std::to_string(n);
      ASSERT_EQ(run_worker(d.path, name, n, out, log), 0) << name << " on " << n << " ranks: " << log;
      for (int r = 0; r < n; ++r)
        EXPECT_EQ(read_file(d.path / (out + ".rank" + std::to_string(r) + ".err")), one)
            << name << ", rank " << r << " of " << n;
    }
  }
}

}  // namespace
}  // namespace beamride

// Distributed runs: `mpirun -n 3 beamride run` gives the same results as the thread executor,
// with rank 0 the only writer and the runs executed by the worker ranks; a rank that dies loses
// no completed run.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/support/cli_helpers.hpp"

using namespace beamride::testing;
using nlohmann::json;

TEST(Mpi, SameResultsAsTheThreadExecutor) {
  TempDir t;
  const std::string study = BEAMRIDE_SOURCE_DIR "/studies/examples/quickstart.json";
  ASSERT_EQ(run_beamride({"run", study, "--db", "threads.db", "--progress", "none"}, t.path).status, 0);
  const std::string cmd = "cd " + t.path.string() + " && mpirun --allow-run-as-root --oversubscribe -n 3 " +
                          BEAMRIDE_BINARY + " run " + study + " --db mpi.db --progress none >mpi.out 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(t.path / "mpi.out");
  const auto a =
      run_beamride({"metrics", "--study", "quickstart", "--db", "threads.db", "--format", "json"}, t.path);
  const auto b =
      run_beamride({"metrics", "--study", "quickstart", "--db", "mpi.db", "--format", "json"}, t.path);
  EXPECT_EQ(json::parse(a.out), json::parse(b.out));
  EXPECT_EQ(sql_int(t.path / "mpi.db",
                    "SELECT count(*) FROM runs WHERE status = 'complete' AND worker LIKE '%/rank%'"),
            3);
  EXPECT_EQ(sql_int(t.path / "mpi.db", "SELECT count(*) FROM runs WHERE worker LIKE '%/rank0'"), 0);
  // Resume under MPI: nothing left to do.
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(t.path / "mpi.out");
  EXPECT_EQ(sql_int(t.path / "mpi.db", "SELECT count(*) FROM runs"), 3);
}

// Rank 0's database on a full disk (BEAMRIDE_SQLITE_FAIL_AT, docs/database.md): the job ends with
// exit 1 naming the database, and progress calls complete only the runs the file has complete.
// Before: the workers waited for rank 0 forever (the job hung) and progress had printed every run
// complete whose status the disk then refused.
TEST(Mpi, RankZerosFullDiskEndsTheJobWithExit1) {
  TempDir t;
  const std::string study = BEAMRIDE_SOURCE_DIR "/studies/examples/quickstart.json";
  for (int n : {1, 30, 85, 95, 105}) {
    for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(t.path / (std::string("m.db") + s));
    const std::string cmd =
        "cd " + t.path.string() + " && BEAMRIDE_SQLITE_FAIL_AT=" + std::to_string(n) +
        " timeout 60 mpirun --allow-run-as-root --oversubscribe -x BEAMRIDE_SQLITE_FAIL_AT -n 3 " +
        BEAMRIDE_BINARY + " run " + study + " --db m.db --progress plain >mpi.out 2>&1";
    const int raw = std::system(cmd.c_str());
    const int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    const std::string out = read_file(t.path / "mpi.out");
    ASSERT_NE(status, 124) << "N = " << n << ": the job hung\n" << out;
    if (status == 0) continue;
    EXPECT_EQ(status, 1) << "N = " << n << ": " << out;
    EXPECT_NE(out.find("m.db"), std::string::npos) << "N = " << n << ": " << out;
    long long printed = 0;
    for (std::size_t p = 0; (p = out.find("] complete ", p)) != std::string::npos; ++p) ++printed;
    const long long complete =
        std::filesystem::exists(t.path / "m.db")
            ? sql_int(t.path / "m.db", "SELECT count(*) FROM runs WHERE status = 'complete'")
            : 0;
    EXPECT_EQ(printed, complete) << "N = " << n << ": " << out;
  }
}

// pulse_design under mpirun: its runs execute on rank 0, every evaluation (a coupled pulse) on a
// worker rank (studies/run/mpi_runner.cpp). The GA's batches over 2 worker ranks give the history of
// the thread pool bit for bit, each point computed once, and a rerun computes nothing.
// A GA shroud-length design on tiny axisymmetric pulses (0.1 s each at 6 cells per radius).
json pulse_design_study(int population, int children, int generations) {
  return {
      {"name", "pd"},
      {"description", "pulse_design over MPI ranks"},
      {"kind", "pulse_design"},
      {"pulse",
       {{"vehicle", "type200"},
        {"resolution", 6},
        {"mode", "axisymmetric"},
        {"max_tstar", 8},
        {"rings", 12},
        {"azimuths", 16}}},
      {"design", json::array({{{"name", "shroud_length_m"}, {"lower", 0.012}, {"upper", 0.03}}})},
      {"objective", {{"quantity", "dU_x_mps"}, {"goal", "maximize"}}},
      {"optimizer",
       {{"kind", "ga"}, {"population", population}, {"children", children}, {"generations", generations}}},
      {"seeds", {1}}};
}

// Every evaluation of the database, exactly: seq, x, f, status.
const char* const kHistory =
    "SELECT group_concat(e.seq || ':' || printf('%.17g', x.value) || '=' || ifnull(printf('%.17g', e.f), "
    "'null') || "
    "e.status, ';') FROM evaluations e JOIN evaluation_x x ON x.run_id = e.run_id AND x.seq = e.seq ORDER BY "
    "e.seq";

TEST(Mpi, PulseDesignOverRanksGivesTheThreadHistory) {
  TempDir t;
  write_file(t.path / "pd.json", pulse_design_study(4, 2, 2).dump());
  ASSERT_EQ(
      run_beamride({"run", "pd.json", "--db", "threads.db", "--progress", "none", "--cores", "2"}, t.path)
          .status,
      0);
  const std::string cmd =
      "cd " + t.path.string() + " && timeout 300 mpirun --allow-run-as-root --oversubscribe -n 3 " +
      BEAMRIDE_BINARY + " run pd.json --db mpi.db --progress none --cores 3 >mpi.out 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(t.path / "mpi.out");
  // Every pulse ran on a worker rank with the rank's 3 flow-solver threads (rank 0's thread pool
  // would have split 3 cores 2 + 1 between a GA batch's two pulses).
  EXPECT_EQ(sql_int(t.path / "mpi.db",
                    "SELECT count(*) FROM evaluation_cache_values WHERE name = 'threads' AND value != 3"),
            0);
  EXPECT_GT(sql_int(t.path / "mpi.db", "SELECT count(*) FROM evaluation_cache_values WHERE name = 'threads'"),
            0);
  const char* history = kHistory;
  EXPECT_EQ(sql_text(t.path / "mpi.db", history), sql_text(t.path / "threads.db", history));
  EXPECT_EQ(sql_int(t.path / "mpi.db", "SELECT count(*) FROM evaluations"), 8);
  EXPECT_EQ(sql_int(t.path / "mpi.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 1);
  const long long computed = sql_int(t.path / "threads.db", "SELECT count(*) FROM evaluation_cache");
  EXPECT_EQ(sql_int(t.path / "mpi.db", "SELECT count(*) FROM evaluation_cache"), computed);
  // The best design and its value are the thread run's.
  const char* best =
      "SELECT group_concat(m.name || '=' || printf('%.17g', m.value), ';') FROM metrics m "
      "WHERE m.name LIKE 'best%' ORDER BY m.name";
  EXPECT_EQ(sql_text(t.path / "mpi.db", best), sql_text(t.path / "threads.db", best));
  // A fresh run of the study over MPI reads every point from the cache: no new entry.
  const std::string again =
      "cd " + t.path.string() + " && timeout 300 mpirun --allow-run-as-root --oversubscribe -n 3 " +
      BEAMRIDE_BINARY + " run pd.json --db mpi.db --fresh --progress none --cores 1 >mpi.out 2>&1";
  ASSERT_EQ(std::system(again.c_str()), 0) << read_file(t.path / "mpi.out");
  EXPECT_EQ(sql_int(t.path / "mpi.db", "SELECT count(*) FROM evaluation_cache"), computed);
  EXPECT_EQ(sql_text(t.path / "mpi.db", history), sql_text(t.path / "threads.db", history));
}

// A study rank 0 refuses (another definition under the study's name) ends the job with exit status 2,
// in both schedules (runs handed to ranks; evaluations handed to ranks), instead of leaving the
// worker ranks waiting for a first message that never comes.
TEST(Mpi, AStudyRefusedOnRankZeroEndsTheJobWithStatus2) {
  TempDir t;
  // The names "sp" and "pd" recorded with other definitions (a scaling study is instant).
  write_file(t.path / "sp2.json", many_masses_study(2, "sp"));
  write_file(t.path / "pd-other.json", many_masses_study(1, "pd"));
  for (const char* f : {"sp2.json", "pd-other.json"})
    ASSERT_EQ(run_beamride({"run", f, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  write_file(t.path / "sp3.json", many_masses_study(3, "sp"));
  write_file(t.path / "pd.json", pulse_design_study(4, 2, 2).dump());
  for (const char* f : {"sp3.json", "pd.json"}) {
    const std::string cmd =
        "cd " + t.path.string() + " && timeout 120 mpirun --allow-run-as-root --oversubscribe -n 2 " +
        BEAMRIDE_BINARY + " run " + f + " --db r.db --progress none --cores 1 >mpi.out 2>&1";
    const int rc = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(rc)) << f;
    EXPECT_EQ(WEXITSTATUS(rc), 2) << f << "\n" << read_file(t.path / "mpi.out");  // 124: timed out
    EXPECT_NE(read_file(t.path / "mpi.out").find("--fresh"), std::string::npos)
        << read_file(t.path / "mpi.out");
  }
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs"), 3);  // nothing added
}

namespace {

// The pid of the process with MPI rank `rank` whose command line mentions `marker` (0 when none).
pid_t find_rank(int rank, const std::string& marker) {
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream cmd(entry.path() / "cmdline"), env(entry.path() / "environ");
    std::string cmdline((std::istreambuf_iterator<char>(cmd)), {}),
        environ((std::istreambuf_iterator<char>(env)), {});
    if (cmdline.find(marker) == std::string::npos || cmdline.find("mpirun") != std::string::npos) continue;
    if (environ.find(std::string("OMPI_COMM_WORLD_RANK=") + std::to_string(rank) + '\0') != std::string::npos)
      return static_cast<pid_t>(std::stol(name));
  }
  return 0;
}

// Waits (up to 60 s) until `count_sql` on dir/db gives at least `at_least`, then SIGKILLs MPI rank 1
// of the job writing db. Returns the count seen (below at_least: it never got there, nothing killed).
long long kill_rank1_once(const std::filesystem::path& dir, const std::string& db,
                          const std::string& count_sql, long long at_least) {
  long long seen = 0;
  for (int i = 0; i < 6000 && seen < at_least; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    try {
      if (std::filesystem::exists(dir / db)) seen = sql_int(dir / db, count_sql);
    } catch (const std::exception&) {
    }
  }
  if (seen < at_least) return seen;
  const pid_t rank1 = find_rank(1, db);
  if (rank1 > 0) kill(rank1, SIGKILL);
  return rank1 > 0 ? seen : -1;
}

}  // namespace

TEST(Mpi, AWorkerThatDiesLosesNoCompletedRun) {
  TempDir t;
  write_file(t.path / "flights.json", ga_flights_study(16));
  const std::string db = "dying-rank.db";
  const std::string cmd = "cd " + t.path.string() + " && mpirun --allow-run-as-root --oversubscribe -n 3 " +
                          BEAMRIDE_BINARY + " run flights.json --db " + db +
                          " --progress plain >mpi.out 2>&1";
  std::thread job([&] { std::system(cmd.c_str()); });
  // Once some runs are complete, rank 1 dies (SIGKILL) with a run in flight.
  const long long before =
      kill_rank1_once(t.path, db, "SELECT count(*) FROM runs WHERE status = 'complete'", 2);
  if (before < 2) job.join();
  ASSERT_GE(before, 2) << "no run completed in 60 s, or no rank 1 found (-1): "
                       << read_file(t.path / "mpi.out");
  job.join();  // mpirun sends the other ranks SIGTERM, then SIGKILL
  const std::string log = read_file(t.path / "mpi.out");
  // Every run complete before the death is still complete; rank 0 got SIGTERM in time to record
  // the runs in flight as interrupted, so none is left 'running'.
  EXPECT_GE(sql_int(t.path / db, "SELECT count(*) FROM runs WHERE status = 'complete'"), before) << log;
  EXPECT_LT(sql_int(t.path / db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 16) << log;
  EXPECT_EQ(sql_int(t.path / db, "SELECT count(*) FROM runs WHERE status = 'running'"), 0) << log;
  EXPECT_EQ(sql_int(t.path / db,
                    "SELECT count(*) FROM runs WHERE status = 'interrupted' AND error LIKE '%MPI job%' AND "
                    "worker LIKE '%/rank1'"),
            1)
      << log;
  EXPECT_EQ(sql_int(t.path / db, "SELECT status = 'interrupted' FROM studies"), 1) << log;
  // The next run (threads here) redoes only what was not complete.
  const char* kept = "SELECT id, run_key, finished_at FROM runs WHERE status = 'complete' ORDER BY id";
  const auto complete = sql_rows(t.path / db, kept);
  const auto r = run_beamride({"run", "flights.json", "--db", db, "--progress", "none"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(sql_int(t.path / db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 16);
  EXPECT_EQ(sql_int(t.path / db, "SELECT count(*) FROM runs"), 16);
  auto after = sql_rows(t.path / db, kept);
  std::vector<std::string> still;
  for (const auto& row : complete)
    if (std::find(after.begin(), after.end(), row) != after.end()) still.push_back(row);
  EXPECT_EQ(still, complete);  // the runs completed under MPI were not redone
}

// pulse_design over MPI when a worker rank dies in the middle of the optimisation: rank 0 records the
// run interrupted, every evaluation that came back stays in the cache, and the next `beamride run`
// (threads) replays them, computes only the rest and ends with the uninterrupted run's history.
TEST(Mpi, PulseDesignWhoseWorkerDiesResumesFromItsCache) {
  TempDir t;
  write_file(t.path / "pd.json", pulse_design_study(6, 4, 6).dump());  // 6 + 6 x 4 points
  ASSERT_EQ(run_beamride({"run", "pd.json", "--db", "whole.db", "--progress", "none", "--cores", "2"}, t.path)
                .status,
            0);
  const long long computed = sql_int(t.path / "whole.db", "SELECT count(*) FROM evaluation_cache");
  const std::string db = "pd-dying-rank.db";
  const std::string cmd = "cd " + t.path.string() + " && mpirun --allow-run-as-root --oversubscribe -n 3 " +
                          BEAMRIDE_BINARY + " run pd.json --db " + db +
                          " --cores 1 --progress none >mpi.out 2>&1";
  std::thread job([&] { std::system(cmd.c_str()); });
  const long long before = kill_rank1_once(t.path, db, "SELECT count(*) FROM evaluation_cache", 4);
  if (before < 4) job.join();
  ASSERT_GE(before, 4) << "no evaluation in 60 s, or no rank 1 found (-1): " << read_file(t.path / "mpi.out");
  job.join();
  const std::string log = read_file(t.path / "mpi.out");
  const long long kept = sql_int(t.path / db, "SELECT count(*) FROM evaluation_cache");
  EXPECT_GE(kept, before) << log;
  EXPECT_LT(kept, computed) << log;  // killed in the middle
  EXPECT_EQ(sql_text(t.path / db, "SELECT group_concat(status || ': ' || ifnull(error, ''), '; ') FROM runs"),
            "interrupted: interrupted (SIGINT or SIGTERM)")
      << log;
  // The rerun replays the kept evaluations and computes the others, each point once.
  const auto r = run_beamride({"run", "pd.json", "--db", db, "--progress", "none", "--cores", "2"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(sql_text(t.path / db, kHistory), sql_text(t.path / "whole.db", kHistory));
  EXPECT_EQ(sql_int(t.path / db, "SELECT count(*) FROM evaluation_cache"), computed);
  EXPECT_EQ(
      sql_int(t.path / db,
              "SELECT value FROM metrics m JOIN runs r ON r.id = m.run_id WHERE r.status = 'complete' AND "
              "m.name = 'computed_evaluations'"),
      computed - kept);
}

// A tiny CFD data-map (studies of kind datamap: one coupled pulse per node, docs/datamap.md) over MPI
// ranks gives the same map as the thread executor, bitwise.
TEST(Mpi, DatamapBuildEqualsTheThreadBuild) {
  TempDir t;
  const json study = {
      {"name", "tiny"},       {"kind", "datamap"},
      {"vehicle", "type200"}, {"resolution", 6},
      {"max_tstar", 3},       {"end_quiet_tstar", 1},
      {"rings", 24},          {"azimuths", 32},
      {"threads", 1},         {"axes", {{"y_m", {-0.03, 0.0, 0.03}}, {"z_m", {0.0}}, {"tilt_deg", {0, 2}}}}};
  write_file(t.path / "tiny.json", study.dump());
  ASSERT_EQ(
      run_beamride({"run", "tiny.json", "--db", "threads.db", "--jobs", "2", "--progress", "none"}, t.path)
          .status,
      0);
  const std::string cmd = "cd " + t.path.string() + " && mpirun --allow-run-as-root --oversubscribe -n 3 " +
                          BEAMRIDE_BINARY + " run tiny.json --db mpi.db --progress none >mpi.out 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(t.path / "mpi.out");
  EXPECT_EQ(sql_int(t.path / "mpi.db",
                    "SELECT count(*) FROM runs WHERE status = 'complete' AND worker LIKE '%/rank%'"),
            5);
  json maps[2];
  for (int i = 0; i < 2; ++i) {
    const std::string db = i == 0 ? "threads.db" : "mpi.db", out = "m" + std::to_string(i) + ".json";
    const auto r = run_beamride(
        {"datamap", "build", "--builder", "cfd", "--from-study", "tiny", "--db", db, "-o", out}, t.path);
    ASSERT_EQ(r.status, 0) << r.err;
    maps[i] = json::parse(read_file(t.path / out));
  }
  EXPECT_EQ(maps[0]["values"], maps[1]["values"]);
  EXPECT_EQ(maps[0]["axes"], maps[1]["axes"]);
}

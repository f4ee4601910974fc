// Studies at scale through the command line (docs/database.md#shards-and-merging): shards for job arrays
// merged into what one process writes, a killed 30,000-run study resumed, two processes sharing one study on
// one database, and merge's refusals.
#include <gtest/gtest.h>
#include <signal.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <set>
#include <thread>

#include "tests/support/cli_helpers.hpp"

using namespace beamride::testing;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// A study's rows in a form free of ids, times, hosts and measured wall times: what two databases
// holding the same results have in common. Ordered by run key.
std::vector<std::string> results(const fs::path& db) {
  std::vector<std::string> out;
  auto add = [&](const std::string& sql) {
    for (auto& row : sql_rows(db, sql)) out.push_back(std::move(row));
  };
  add("SELECT s.name, s.kind, s.file_sha256, s.definition, s.runs_expected, s.status FROM studies s ORDER BY "
      "s.name");
  add("SELECT r.run_key, r.run_index, r.variant, r.seed, r.params, r.status, r.error, r.study_sha256 FROM "
      "runs r "
      "ORDER BY r.run_key");
  add("SELECT r.run_key, p.name, p.in_matrix, p.value, p.text FROM run_params p JOIN runs r ON r.id = "
      "p.run_id ORDER "
      "BY r.run_key, p.name");
  add("SELECT r.run_key, m.name, m.value, m.text, m.seq FROM metrics m JOIN runs r ON r.id = m.run_id WHERE "
      "m.name "
      "NOT LIKE '%wall%' ORDER BY r.run_key, m.name");
  add("SELECT r.run_key, e.seq, e.pulse, e.f, e.status, e.message, e.nx, e.x0, e.x1, e.x2, e.x3 FROM "
      "evaluations e "
      "JOIN runs r ON r.id = e.run_id ORDER BY r.run_key, e.seq");
  add("SELECT r.run_key, x.seq, x.i, x.value FROM evaluation_x_rest x JOIN runs r ON r.id = x.run_id ORDER "
      "BY "
      "r.run_key, x.seq, x.i");
  add("SELECT r.run_key, x.seq, x.name, x.value FROM evaluation_extras x JOIN runs r ON r.id = x.run_id "
      "ORDER BY "
      "r.run_key, x.seq, x.name");
  return out;
}

// optimizer_benchmark runs with every kind of evaluation row: x of 4 components (all in columns)
// and of 6 (two in evaluation_x_rest), constraint extras (hs071), several seeds.
const char* kBenchmark = R"({"name": "bench", "kind": "optimizer_benchmark",
  "variants": [
    {"name": "hs071-cobyla", "function": "hs071", "dimension": 4,
     "optimizer": {"kind": "nlopt", "algorithm": "LN_COBYLA", "max_evals": 60}},
    {"name": "sphere6-cobyla", "function": "sphere", "dimension": 6,
     "optimizer": {"kind": "nlopt", "algorithm": "LN_COBYLA", "max_evals": 60}},
    {"name": "sphere6-ga", "function": "sphere", "dimension": 6, "optimizer": {"kind": "ga", "generations": 3}}],
  "seeds": [1, 2, 3]})";

}  // namespace

TEST(Shards, TheShardsOfAStudyMergeIntoWhatOneProcessWrites) {
  TempDir t;
  const int n = 6000;
  write_file(t.path / "many.json", many_masses_study(n));
  ASSERT_EQ(run_beamride({"run", "many.json", "--db", "single.db", "--progress", "none"}, t.path).status, 0);
  // Three array tasks at once; the second is killed part-way and rerun alone.
  std::vector<pid_t> tasks;
  for (int k = 0; k < 3; ++k)
    tasks.push_back(spawn_beamride({"run", "many.json", "--shard", std::to_string(k) + "/3", "--db",
                                    "shard-" + std::to_string(k) + ".db", "--progress", "none"},
                                   t.path, "task" + std::to_string(k)));
  wait_for_complete_runs(t.path / "shard-1.db", 50, tasks[1]);
  kill(tasks[1], SIGKILL);
  EXPECT_EQ(wait_for_exit(tasks[1]), 128 + SIGKILL);
  EXPECT_EQ(wait_for_exit(tasks[0]), 0);
  EXPECT_EQ(wait_for_exit(tasks[2]), 0);
  const long long partial =
      sql_int(t.path / "shard-1.db", "SELECT count(*) FROM runs WHERE status = 'complete'");
  const long long slice = sql_int(t.path / "single.db", "SELECT count(*) FROM runs") -
                          sql_int(t.path / "shard-0.db", "SELECT count(*) FROM runs") -
                          sql_int(t.path / "shard-2.db", "SELECT count(*) FROM runs");
  EXPECT_LT(partial, slice) << "the kill came too late to test anything";
  // Merging now gives an incomplete study; the rerun task completes it; merging again fills it in.
  ASSERT_EQ(run_beamride({"merge", "merged.db", "shard-0.db", "shard-1.db", "shard-2.db"}, t.path).status, 0);
  EXPECT_EQ(sql_int(t.path / "merged.db", "SELECT status = 'interrupted' FROM studies"), 1);
  ASSERT_EQ(
      run_beamride({"run", "many.json", "--shard", "1/3", "--db", "shard-1.db", "--progress", "none"}, t.path)
          .status,
      0);
  ASSERT_EQ(run_beamride({"merge", "merged.db", "shard-0.db", "shard-1.db", "shard-2.db"}, t.path).status, 0);
  // Disjoint slices of about a third each, together the whole study.
  for (int k = 0; k < 3; ++k) {
    const long long m = sql_int(t.path / ("shard-" + std::to_string(k) + ".db"), "SELECT count(*) FROM runs");
    EXPECT_GT(m, n / 3 - 200);
    EXPECT_LT(m, n / 3 + 200);
  }
  EXPECT_EQ(results(t.path / "merged.db"), results(t.path / "single.db"));
  EXPECT_EQ(sql_int(t.path / "merged.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), n);
  expect_consistent(t.path / "merged.db");
  // Idempotent: merging the same shards again changes nothing.
  const auto before = results(t.path / "merged.db");
  ASSERT_EQ(run_beamride({"merge", "merged.db", "shard-2.db", "shard-0.db", "shard-1.db"}, t.path).status, 0);
  EXPECT_EQ(results(t.path / "merged.db"), before);
  // A shard is stable: it is the same slice whatever has completed.
  EXPECT_EQ(sql_rows(t.path / "shard-1.db", "SELECT run_key FROM runs ORDER BY run_key").size(),
            static_cast<std::size_t>(slice));
}

TEST(Shards, EvaluationsExtrasAndWideXMergeExactly) {
  TempDir t;
  write_file(t.path / "bench.json", kBenchmark);
  ASSERT_EQ(run_beamride({"run", "bench.json", "--db", "single.db", "--progress", "none"}, t.path).status, 0);
  for (const char* k : {"0/2", "1/2"})
    ASSERT_EQ(run_beamride({"run", "bench.json", "--shard", k, "--db", std::string("shard-") + k[0] + ".db",
                            "--progress", "none"},
                           t.path)
                  .status,
              0);
  ASSERT_EQ(run_beamride({"merge", "merged.db", "shard-0.db", "shard-1.db"}, t.path).status, 0);
  EXPECT_EQ(results(t.path / "merged.db"), results(t.path / "single.db"));
  EXPECT_GT(sql_int(t.path / "merged.db", "SELECT count(*) FROM evaluation_extras"), 0);
  EXPECT_GT(sql_int(t.path / "merged.db", "SELECT count(*) FROM evaluation_x_rest"), 0);
  EXPECT_EQ(sql_int(t.path / "merged.db", "SELECT count(*) FROM evaluation_x"),
            sql_int(t.path / "merged.db", "SELECT sum(nx) FROM evaluations"));
  EXPECT_EQ(sql_int(t.path / "merged.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 9);
}

TEST(Shards, MergeRefusesAnotherStudyFileOrInputThatIsNotADatabase) {
  TempDir t;
  write_file(t.path / "a.json", many_masses_study(5, "same"));
  write_file(t.path / "b.json", many_masses_study(6, "same"));  // same name, another file
  ASSERT_EQ(run_beamride({"run", "a.json", "--db", "a.db", "--progress", "none"}, t.path).status, 0);
  ASSERT_EQ(run_beamride({"run", "b.json", "--db", "b.db", "--progress", "none"}, t.path).status, 0);
  auto r = run_beamride({"merge", "out.db", "a.db", "b.db"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("same study file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "out.db"));
  write_file(t.path / "junk.db", "not a database");
  r = run_beamride({"merge", "out.db", "a.db", "junk.db"}, t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "out.db"));
  r = run_beamride({"merge", "out.db", "missing.db"}, t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("missing.db"), std::string::npos) << r.err;
  for (const char* bad : {"3/3", "1/0", "x/2", "1", "-1/2"}) {
    r = run_beamride({"run", "a.json", "--shard", bad, "--db", "c.db"}, t.path);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_NE(r.err.find("--shard"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(t.path / "c.db"));
}

TEST(Scale, AKilledStudyOf30000RunsResumesToEveryRunExactlyOnce) {
  TempDir t;
  const int n = 30000;
  write_file(t.path / "many.json", many_masses_study(n));
  const pid_t pid = spawn_beamride({"run", "many.json", "--db", "r.db", "--progress", "none"}, t.path);
  wait_for_complete_runs(t.path / "r.db", 1000, pid);
  kill(pid, SIGKILL);
  ASSERT_EQ(wait_for_exit(pid), 128 + SIGKILL);
  const long long done = sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'complete'");
  EXPECT_LT(done, n) << "the kill came too late to test anything";
  expect_consistent(t.path / "r.db");
  const char* kept = "SELECT id, run_key, finished_at FROM runs WHERE status = 'complete' ORDER BY id";
  const auto complete = sql_rows(t.path / "r.db", kept);
  const long long open = sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status != 'complete'");
  const auto r = run_beamride({"run", "many.json", "--db", "r.db", "--progress", "none"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), n);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs"), n);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM metrics"), 20LL * n);
  EXPECT_EQ(
      sql_int(t.path / "r.db",
              "SELECT count(*) FROM (SELECT run_id FROM metrics GROUP BY run_id HAVING count(*) != 20)"),
      0);
  // The runs completed before the kill were not redone.
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE attempts = 1"),
            n - (sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE attempts > 1")));
  EXPECT_GE(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE attempts = 1"), done);
  // ... row for row: every run complete before the kill is still there, unchanged, and only the runs
  // left open by the kill were attempted again.
  const auto after = sql_rows(t.path / "r.db", kept);
  const std::set<std::string> now(after.begin(), after.end());
  EXPECT_EQ(std::count_if(complete.begin(), complete.end(),
                          [&](const std::string& row) { return now.count(row) == 1; }),
            static_cast<std::ptrdiff_t>(complete.size()));
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE attempts > 1"), open);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT status = 'complete' FROM studies"), 1);
  expect_consistent(t.path / "r.db");
}

TEST(Claiming, TwoProcessesOnOneStudyCompleteItExactlyOnce) {
  TempDir t;
  // Flights of a few hundred milliseconds (seconds under the sanitizers): each process claims a run or
  // two at a time.
  write_file(t.path / "flights.json", ga_flights_study(6));
  const pid_t a = spawn_beamride({"run", "flights.json", "--db", "r.db", "--jobs", "1", "--progress", "none"},
                                 t.path, "a");
  const pid_t b = spawn_beamride({"run", "flights.json", "--db", "r.db", "--jobs", "1", "--progress", "none"},
                                 t.path, "b");
  EXPECT_EQ(wait_for_exit(a), 0) << read_file(t.path / "a.err");
  EXPECT_EQ(wait_for_exit(b), 0) << read_file(t.path / "b.err");
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs"), 6);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'complete' AND attempts = 1"),
            6);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(DISTINCT holder) FROM runs"), 2)
      << "both processes ran some";
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM holders"), 0);  // both unregistered
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT status = 'complete' FROM studies"), 1);
  expect_consistent(t.path / "r.db");
}

TEST(Claiming, WhenOneOfTwoProcessesDiesTheOtherTakesItsRunsOver) {
  TempDir t;
  write_file(t.path / "flights.json", ga_flights_study(5));
  const pid_t a = spawn_beamride({"run", "flights.json", "--db", "r.db", "--jobs", "1", "--progress", "none"},
                                 t.path, "a");
  wait_for_complete_runs(t.path / "r.db", 1, a);
  const pid_t b = spawn_beamride({"run", "flights.json", "--db", "r.db", "--jobs", "1", "--progress", "none"},
                                 t.path, "b");
  // Kill a while it holds a run in flight (and maybe one claimed ahead).
  const std::string held =
      "SELECT count(*) FROM runs r JOIN holders h ON h.id = r.holder WHERE r.status = 'running' AND h.pid "
      "= " +
      std::to_string(a);
  long long holding = 0;
  for (int i = 0; i < 3000 && holding == 0; ++i) {
    holding = sql_int(t.path / "r.db", held);
    if (holding == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(holding, 1) << "a never held a run in flight";
  kill(a, SIGKILL);
  EXPECT_EQ(wait_for_exit(a), 128 + SIGKILL);
  EXPECT_EQ(wait_for_exit(b), 0) << read_file(t.path / "b.err");
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs"), 5);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 5);
  EXPECT_GE(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE attempts > 1"), 1)
      << "b took over a's run";
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT status = 'complete' FROM studies"), 1);
  expect_consistent(t.path / "r.db");
}

TEST(Shards, TheSlurmArrayScriptRunsEveryTaskAndMerges) {
  // Without Slurm: a stand-in sbatch that runs the array's tasks one after the other, then the
  // merge, as Slurm would (it records how it was called).
  TempDir t;
  write_file(t.path / "many.json", many_masses_study(300));
  ASSERT_EQ(run_beamride({"run", "many.json", "--db", "single.db", "--progress", "none"}, t.path).status, 0);
  fs::create_directories(t.path / "bin");
  write_file(t.path / "bin" / "sbatch", R"(#!/usr/bin/env bash
echo "$@" >> "$(dirname "$0")/calls"
array=""; script=""
for a in "$@"; do
  case $a in --array=*) array=${a#--array=} ;; --*) ;; *) script=$a ;; esac
done
if [[ -n $array ]]; then
  for k in $(seq "${array%-*}" "${array#*-}"); do SLURM_ARRAY_TASK_ID=$k bash "$script" >/dev/null 2>&1; done
  echo 1001
else
  bash "$script" >/dev/null 2>&1
  echo 1002
fi
)");
  fs::permissions(t.path / "bin" / "sbatch", fs::perms::owner_all);
  const std::string cmd = "cd " + t.path.string() + " && PATH=" + (t.path / "bin").string() + ":$PATH bash " +
                          BEAMRIDE_SOURCE_DIR "/scripts/slurm-array.sh --beamride " BEAMRIDE_BINARY
                                              " many.json 4 merged.db -- --time=00:10:00 >script.out 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(t.path / "script.out");
  const std::string calls = read_file(t.path / "bin" / "calls");
  EXPECT_NE(calls.find("--array=0-3 --time=00:10:00"), std::string::npos) << calls;
  EXPECT_NE(calls.find("--dependency=afterany:1001 --time=00:10:00"), std::string::npos) << calls;
  for (int k = 0; k < 4; ++k)
    EXPECT_TRUE(fs::exists(t.path / "merged.shards" / ("shard-" + std::to_string(k) + ".db")));
  EXPECT_EQ(results(t.path / "merged.db"), results(t.path / "single.db"));
  // Bad input is refused before anything is submitted.
  write_file(t.path / "bin" / "calls", "");
  write_file(t.path / "bad.json", R"({"name": "bad", "kind": "scaling_theory"})");
  const std::string bad = "cd " + t.path.string() + " && PATH=" + (t.path / "bin").string() + ":$PATH bash " +
                          BEAMRIDE_SOURCE_DIR "/scripts/slurm-array.sh --beamride " BEAMRIDE_BINARY
                                              " bad.json 4 bad.db >bad.out 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  EXPECT_EQ(read_file(t.path / "bin" / "calls"), "");
}

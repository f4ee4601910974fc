// Outputs on a full disk, outputs over inputs, read-only media and merge's evaluation cache, through
// build/beamride. The full disk is made by the testing seams of docs/architecture.md ("Output
// files"): BEAMRIDE_FAIL_OUTPUT_AT=N fails the Nth write/fsync/close/rename of an output file with
// ENOSPC, BEAMRIDE_SQLITE_FAIL_AT=N fails the Nth SQLite write or sync and all after it with
// SQLITE_FULL. Each command is run for N = 1, 2, 3, … until it succeeds.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "tests/support/cli_helpers.hpp"

using beamride::testing::CommandResult;
using beamride::testing::read_file;
using beamride::testing::run_beamride;
using beamride::testing::sql_int;
using beamride::testing::sql_text;
using beamride::testing::TempDir;
using beamride::testing::write_file;
namespace fs = std::filesystem;

namespace {

const std::string kQuickstart = BEAMRIDE_SOURCE_DIR "/studies/examples/quickstart.json";
const std::string kPulse =
    R"({"vehicle":"type200","resolution":4,"mode":"axisymmetric","max_tstar":5,"end_quiet_tstar":1,"threads":1})";

// Sets an environment variable for the commands started while it lives.
struct ScopedEnv {
  std::string name;
  ScopedEnv(std::string n, const std::string& value) : name(std::move(n)) {
    ::setenv(name.c_str(), value.c_str(), 1);
  }
  ~ScopedEnv() { ::unsetenv(name.c_str()); }
};

CommandResult run_with(const char* seam, int n, const std::vector<std::string>& args, const fs::path& dir) {
  ScopedEnv env(seam, std::to_string(n));
  return run_beamride(args, dir);
}

// Names in dir that are a temporary output (".tmp") left behind.
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) out.push_back(e.path().string());
  return out;
}

// Every N up to 16 (the opening of the database, the schema, the first transactions), then every
// 5th: a run of quickstart makes about 110 SQLite writes and syncs, and CI has 30 minutes.
int next_n(int n) {
  return n < 16 ? n + 1 : n + 5;
}

long long count_lines_with(const std::string& text, const std::string& what) {
  long long n = 0;
  for (std::size_t p = 0; (p = text.find(what, p)) != std::string::npos; p += what.size()) ++n;
  return n;
}

void table_map(const fs::path& dir, const std::string& name) {
  const auto r = run_beamride({"datamap", "build", "--builder", "table", "-o", name, "--y-m", "-0.02:0.02:3",
                               "--z-m", "0:0:1", "--tilt-deg", "0:4:2"},
                              dir);
  ASSERT_EQ(r.status, 0) << r.err;
}

// Runs `args` with the output seam at N = 1, 2, … until it succeeds; each failure is exit 1 naming
// ENOSPC's reason, with none of `outputs` and no temporary file left. Returns the failures seen.
int fail_outputs_until_success(const std::vector<std::string>& args, const std::vector<std::string>& outputs,
                               const fs::path& dir, int limit) {
  int failures = 0;
  for (int n = 1; n <= limit; ++n) {
    for (const auto& o : outputs) fs::remove(dir / o);
    const CommandResult r = run_with("BEAMRIDE_FAIL_OUTPUT_AT", n, args, dir);
    EXPECT_TRUE(leftovers(dir).empty()) << "N = " << n << ": " << leftovers(dir).front();
    if (r.status == 0) {
      for (const auto& o : outputs) EXPECT_TRUE(fs::exists(dir / o)) << o;
      return failures;
    }
    ++failures;
    EXPECT_EQ(r.status, 1) << "N = " << n << ": " << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << "N = " << n << ": " << r.err;
    // The last output may be missing, the others whole: a file is there complete or not at all.
    std::size_t present = 0;
    for (const auto& o : outputs) present += fs::exists(dir / o) ? 1 : 0;
    EXPECT_LT(present, outputs.size()) << "N = " << n << ": every output written, yet exit 1";
  }
  ADD_FAILURE() << "still failing after " << limit << " injected failures";
  return failures;
}

}  // namespace

// Before: pulse, datamap build and report wrote with std::ofstream unchecked (exit 0, 0-byte files on
// a full disk) or left FILE.tmp behind.
TEST(OutputReliabilityCli, PulseOutputsAreWholeOrAbsent) {
  TempDir t;
  write_file(t.path / "p.json", kPulse);
  const int failures = fail_outputs_until_success({"pulse", "p.json", "--out", "po"},
                                                  {"po/history.csv", "po/summary.json"}, t.path, 12);
  EXPECT_EQ(failures, 8) << "write, fsync, close and rename of each of the two files";
  EXPECT_NE(read_file(t.path / "po" / "summary.json").find("kb_NsJ"), std::string::npos);
}

TEST(OutputReliabilityCli, DatamapBuildAndReportOutputsAreWholeOrAbsent) {
  TempDir t;
  EXPECT_EQ(fail_outputs_until_success({"datamap", "build", "--builder", "table", "-o", "m.map.json", "--y-m",
                                        "-0.02:0.02:3", "--z-m", "0:0:1", "--tilt-deg", "0:4:2"},
                                       {"m.map.json"}, t.path, 10),
            4);
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  EXPECT_GE(fail_outputs_until_success({"report", "--db", "r.db", "-o", "r.html"}, {"r.html"}, t.path, 40),
            4);
  table_map(t.path, "b.map.json");
  EXPECT_GE(
      fail_outputs_until_success({"datamap", "compare", "m.map.json", "b.map.json", "--report", "c.html"},
                                 {"c.html"}, t.path, 40),
      4);
}

// cfd writes profile.csv and summary.json through the same facility (before: std::ofstream unchecked).
TEST(OutputReliabilityCli, CfdOutputsAreWholeOrAbsent) {
  TempDir t;
  write_file(t.path / "sedov.json",
             R"({"case": "sedov", "cells": [8, 8, 8], "box": [[-0.5, 0.5], [-0.5, 0.5], [-0.5, 0.5]],
                 "energy": 1, "rho": 1, "p_ambient": 1e-5, "steps": 2, "vtk": false})");
  EXPECT_EQ(fail_outputs_until_success({"cfd", "sedov.json", "--out", "o"},
                                       {"o/profile.csv", "o/summary.json"}, t.path, 12),
            8);
}

// aero writes its five files through the same facility (before: std::ofstream, checked without
// the system's reason). One axisymmetric point at 4 cells per radius: 0.3 s a run.
TEST(OutputReliabilityCli, AeroOutputsAreWholeOrAbsent) {
  TempDir t;
  write_file(
      t.path / "case.json",
      R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": [0], "resolution": 4, "domain": {"lateral": 2,
                 "upstream": 2, "downstream": 4}, "duration_lengths": 3, "average_lengths": 1, "threads": 1})");
  EXPECT_EQ(fail_outputs_until_success(
                {"aero", "case.json", "--out", "o"},
                {"o/history-0.csv", "o/coefficients.csv", "o/points.json", "o/tables.json", "o/vehicle.json"},
                t.path, 25),
            20);
}

// The SQLite seam's other code: an I/O error is a failure of the command too (exit 1), named.
TEST(OutputReliabilityCli, AnIoErrorOfTheDatabaseIsExit1) {
  TempDir t;
  for (int n : {1, 3, 40}) {
    for (const char* s : {"", "-wal", "-shm"}) fs::remove(t.path / (std::string("r.db") + s));
    ScopedEnv code("BEAMRIDE_SQLITE_FAIL_CODE", "ioerr");
    const auto r = run_with("BEAMRIDE_SQLITE_FAIL_AT", n,
                            {"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path);
    EXPECT_EQ(r.status, 1) << "N = " << n << ": " << r.err;
    EXPECT_NE(r.err.find("r.db"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("disk I/O error"), std::string::npos) << r.err;
  }
}

// `run` on a full disk: exit 1 naming the database and the reason, never 2 ("invalid input"), no
// 0-byte database, a database that still opens, and a next run that resumes and completes.
TEST(OutputReliabilityCli, RunOnAFullDiskFailsCleanlyAndResumes) {
  TempDir t;
  int n = 1;
  for (; n <= 400; n = next_n(n)) {
    for (const char* s : {"", "-wal", "-shm"}) fs::remove(t.path / (std::string("r.db") + s));
    const auto r = run_with("BEAMRIDE_SQLITE_FAIL_AT", n,
                            {"run", kQuickstart, "--db", "r.db", "--progress", "plain"}, t.path);
    if (r.status == 0) break;
    ASSERT_EQ(r.status, 1) << "N = " << n << ": " << r.err;
    EXPECT_NE(r.err.find("r.db"), std::string::npos) << "N = " << n << ": " << r.err;
    EXPECT_NE(r.err.find("full"), std::string::npos) << "N = " << n << ": " << r.err;
    // Progress calls complete only the runs the file has complete (before: every run that ended,
    // whether or not its status could be written).
    const long long printed = count_lines_with(r.err, "] complete ");
    if (fs::exists(t.path / "r.db")) {
      EXPECT_GT(fs::file_size(t.path / "r.db"), 0u) << "N = " << n;
      EXPECT_EQ(sql_text(t.path / "r.db", "PRAGMA integrity_check"), "ok") << "N = " << n;
      EXPECT_EQ(printed, sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'complete'"))
          << "N = " << n << ": " << r.err;
    } else {
      EXPECT_EQ(printed, 0) << "N = " << n << ": " << r.err;
    }
    const auto resumed = run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path);
    ASSERT_EQ(resumed.status, 0) << "N = " << n << ": " << resumed.err;
    EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 3)
        << "N = " << n;
    EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs"), 3) << "N = " << n;
    beamride::testing::expect_consistent(t.path / "r.db");
  }
  EXPECT_GT(n, 5) << "the seam failed too few writes to test anything";
  EXPECT_LE(n, 400);
}

// `merge` on a full disk: exit 1 naming OUT, and a new OUT is removed whole.
TEST(OutputReliabilityCli, MergeOnAFullDiskLeavesNoDatabase) {
  TempDir t;
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "a.db", "--progress", "none"}, t.path).status, 0);
  int n = 1;
  for (; n <= 400; n = next_n(n)) {
    const auto r = run_with("BEAMRIDE_SQLITE_FAIL_AT", n, {"merge", "m.db", "a.db"}, t.path);
    if (r.status == 0) break;
    ASSERT_EQ(r.status, 1) << "N = " << n << ": " << r.err;
    EXPECT_NE(r.err.find("m.db"), std::string::npos) << "N = " << n << ": " << r.err;
    EXPECT_FALSE(fs::exists(t.path / "m.db")) << "N = " << n;
    EXPECT_FALSE(fs::exists(t.path / "m.db-wal")) << "N = " << n;
  }
  EXPECT_GT(n, 3);
  ASSERT_LE(n, 400);
  EXPECT_EQ(sql_int(t.path / "m.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 3);
  EXPECT_EQ(sql_text(t.path / "m.db", "PRAGMA integrity_check"), "ok");
}

// An output that is the command's own input is refused (exit 2, both named) and the input kept.
TEST(OutputReliabilityCli, NoCommandOverwritesItsInput) {
  TempDir t;
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "x.db", "--progress", "none"}, t.path).status, 0);
  auto r = run_beamride({"report", "quickstart", "--db", "x.db", "-o", "./x.db"}, t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("-o"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--db"), std::string::npos) << r.err;
  EXPECT_EQ(sql_int(t.path / "x.db", "SELECT count(*) FROM runs"), 3) << "the database was overwritten";
  r = run_beamride(
      {"datamap", "build", "--builder", "cfd", "--from-study", "quickstart", "--db", "x.db", "-o", "x.db"},
      t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--db"), std::string::npos) << r.err;
  EXPECT_EQ(sql_int(t.path / "x.db", "SELECT count(*) FROM runs"), 3);
  r = run_beamride({"merge", "x.db", "x.db"}, t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("OUT"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("IN 1"), std::string::npos) << r.err;

  table_map(t.path, "a.map.json");
  table_map(t.path, "b.map.json");
  const std::string a = read_file(t.path / "a.map.json");
  r = run_beamride({"datamap", "compare", "a.map.json", "b.map.json", "--report", "a.map.json"}, t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--report"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(t.path / "a.map.json"), a);
  fs::copy_file(BEAMRIDE_SOURCE_DIR "/studies/vehicles/type200.json", t.path / "v.json");
  const std::string v = read_file(t.path / "v.json");
  r = run_beamride({"datamap", "build", "--builder", "table", "--vehicle", "v.json", "-o", "v.json"}, t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--vehicle"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(t.path / "v.json"), v);
}

namespace {

// What an unprivileged run reads, copied into its directory: the checkout may sit under a directory
// that nobody may enter (a clone in a mktemp directory is mode 700), so the source tree's study and
// vehicle files are out of its reach there.
void copy_inputs_for_unprivileged(const fs::path& dir) {
  fs::create_directories(dir / "studies" / "vehicles");
  fs::copy_file(fs::path(BEAMRIDE_SOURCE_DIR) / "studies/vehicles/type200.json",
                dir / "studies" / "vehicles" / "type200.json");
  fs::copy_file(kQuickstart, dir / "quickstart.json");
}

void exec_sql(const fs::path& db, const std::string& sql) {
  sqlite3* c = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &c), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(c, sql.c_str(), nullptr, nullptr, &err);
  EXPECT_EQ(rc, SQLITE_OK) << (err ? err : "") << " in " << sql;
  sqlite3_free(err);
  sqlite3_close(c);
}

std::string cache_entry_sql(int id, const std::string& key, double value) {
  return "INSERT INTO evaluation_cache (id, cache_key, kind, inputs, code_version, status, host, created_at) "
         "VALUES (" +
         std::to_string(id) + ", '" + key + "', 'coupled_pulse', '{}', 'test', 'ok', 'h', 'now'); " +
         "INSERT INTO evaluation_cache_values VALUES (" + std::to_string(id) + ", 'kb_NsJ', " +
         std::to_string(value) + "); ";
}
}  // namespace

// `pulse --out` into a directory it cannot write is refused before the pulse is computed. Before:
// the whole pulse ran, then the files could not be written.
TEST(OutputReliabilityCli, PulseChecksItsOutputDirectoryFirst) {
  TempDir t;
  write_file(t.path / "p.json", kPulse);
  copy_inputs_for_unprivileged(t.path);
  fs::create_directories(t.path / "ro");
  fs::permissions(t.path, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
  fs::permissions(t.path / "ro", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                     fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  const auto r = beamride::testing::run_beamride_unprivileged({"pulse", "p.json", "--out", "ro/po"}, t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not writable"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("steps to"), std::string::npos) << "the pulse was computed: " << r.out;
  fs::permissions(t.path / "ro", fs::perms::owner_all);
}

// Read-only media: a complete database in a directory this user cannot write. Before: merge left a
// schema-only OUT and exit 1 (the input could not be attached without its -shm); run said "cannot be
// read as an SQLite database" (exit 2).
TEST(OutputReliabilityCli, ReadOnlyMedia) {
  TempDir t;
  fs::create_directories(t.path / "ro");
  fs::create_directories(t.path / "out");
  copy_inputs_for_unprivileged(t.path);
  ASSERT_EQ(
      run_beamride({"run", "quickstart.json", "--db", "ro/done.db", "--progress", "none"}, t.path).status, 0);
  ASSERT_FALSE(fs::exists(t.path / "ro" / "done.db-wal")) << "the writer checkpoints when it closes";
  fs::permissions(t.path, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
  fs::permissions(t.path / "out", fs::perms::all);
  fs::permissions(t.path / "ro" / "done.db",
                  fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  fs::permissions(t.path / "ro", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                     fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  auto r = beamride::testing::run_beamride_unprivileged({"merge", "out/m.db", "ro/done.db"}, t.path);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(sql_int(t.path / "out" / "m.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 3);
  r = beamride::testing::run_beamride_unprivileged(
      {"run", "quickstart.json", "--db", "ro/done.db", "--progress", "none"}, t.path);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("read-only"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ro/done.db"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("cannot be read as an SQLite database"), std::string::npos) << r.err;
  fs::permissions(t.path / "ro", fs::perms::owner_all);  // TempDir removes it
}

// merge copies the evaluation cache: an entry OUT lacks gets a new id, one it has (same cache_key) is
// shared, and the cache_entry extras of the runs taken name OUT's ids. Before: no entry was copied
// and cache_entry named ids of the input.
TEST(OutputReliabilityCli, MergeCopiesTheEvaluationCacheAndRenumbersItsEntries) {
  TempDir t;
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "a.db", "--progress", "none"}, t.path).status, 0);
  write_file(t.path / "other.json", beamride::testing::many_masses_study(2, "other"));
  ASSERT_EQ(run_beamride({"run", "other.json", "--db", "c.db", "--progress", "none"}, t.path).status, 0);
  exec_sql(t.path / "a.db", cache_entry_sql(7, "k1", 1.5) + cache_entry_sql(9, "k2", 2.5) +
                                "INSERT INTO evaluation_extras (run_id, seq, name, value) SELECT min(id), 0, "
                                "'cache_entry', 9 FROM runs;");
  exec_sql(t.path / "c.db", cache_entry_sql(1, "k2", 2.5) + cache_entry_sql(2, "k3", 3.5));
  auto r = run_beamride({"merge", "m.db", "c.db", "a.db"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path m = t.path / "m.db";
  EXPECT_EQ(sql_int(m, "SELECT count(*) FROM evaluation_cache"), 3);
  EXPECT_EQ(sql_int(m, "SELECT count(*) FROM evaluation_cache_values"), 3);
  EXPECT_EQ(sql_text(m,
                     "SELECT c.cache_key FROM evaluation_extras x JOIN evaluation_cache c ON c.id = x.value "
                     "WHERE x.name = 'cache_entry'"),
            "k2");
  EXPECT_EQ(sql_text(m,
                     "SELECT v.value FROM evaluation_cache c JOIN evaluation_cache_values v ON v.entry_id = "
                     "c.id WHERE c.cache_key = 'k1'"),
            "1.5");
  r = run_beamride({"merge", "m.db", "a.db"}, t.path);  // again: nothing new
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(sql_int(m, "SELECT count(*) FROM evaluation_cache"), 3);
  beamride::testing::expect_consistent(m);
}

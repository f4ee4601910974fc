// The command line against hostile input and resource limits, end to end through
// build/beamride: every case that crashed, hung or exited 1 now exits 2 (bad input) naming the flag
// or JSON path, writes nothing, and leaves no run or study 'running'.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <spawn.h>

#include <filesystem>
#include <fstream>

#include "tests/support/cli_helpers.hpp"

using beamride::testing::read_file;
using beamride::testing::run_beamride;
using beamride::testing::sql_int;
using beamride::testing::TempDir;
using beamride::testing::write_file;
using nlohmann::json;
namespace fs = std::filesystem;

extern char** environ;

namespace {

const std::string kQuickstart = BEAMRIDE_SOURCE_DIR "/studies/examples/quickstart.json";

void expect_bad_input(const beamride::testing::CommandResult& r, const std::string& where) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
}

json flight_study(const std::string& map) {
  return {{"name", "f"},
          {"kind", "flight"},
          {"vehicle", "type200"},
          {"map", map},
          {"controller", {{"kind", "fixed"}}},
          {"stop", {{"duration_s", 0.1}}}};
}

// Runs build/beamride in dir and returns its exit status and peak resident set (KiB).
std::pair<int, long> run_measured(const std::vector<std::string>& args, const fs::path& dir) {
  std::vector<std::string> argv_s = {BEAMRIDE_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, (dir / ".measured.err").c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  // Under AddressSanitizer freed memory waits in a quarantine of up to 256 MiB: switched off here so
  // that the peak resident set measures what the program holds.
  std::vector<std::string> env_s;
  std::string asan = "ASAN_OPTIONS=";
  for (char** e = environ; *e; ++e) {
    if (std::string(*e).rfind("ASAN_OPTIONS=", 0) == 0)
      asan = std::string(*e) + ":";
    else
      env_s.emplace_back(*e);
  }
  env_s.push_back(asan + "quarantine_size_mb=0:thread_local_quarantine_size_kb=0");
  std::vector<char*> env;
  for (auto& e : env_s) env.push_back(e.data());
  env.push_back(nullptr);
  const auto cwd = fs::current_path();
  fs::current_path(dir);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, BEAMRIDE_BINARY, &fa, nullptr, argv.data(), env.data());
  fs::current_path(cwd);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return {-1, 0};
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), ru.ru_maxrss};
}

}  // namespace

// datamap build with 2^21 x 2^21 x 2^22 nodes crashed (the product wrapped to 0).
TEST(HostileCli, MapSizeOverflowIsBadInput) {
  TempDir t;
  auto r = run_beamride({"datamap", "build", "--builder", "table", "-o", "m.json", "--y-m", "0:1:2097152",
                         "--z-m", "0:1:2097152", "--tilt-deg", "0:10:4194304"},
                        t.path);
  expect_bad_input(r, "--y-m");
  r = run_beamride({"datamap", "build", "--builder", "table", "-o", "m.json", "--y-m", "0:1:1000", "--z-m",
                    "0:1:1000", "--tilt-deg", "0:10:2"},
                   t.path);
  expect_bad_input(r, "nodes in all");
  EXPECT_FALSE(fs::exists(t.path / "m.json"));

  // A map file with such axes is refused at its /axes (test_input_limits: ImpulseMapFile), so
  // `datamap show`, `validate` and `run` of a flight study report it instead of crashing.
}

// 100,000 nested arrays in a description overflowed the stack of `validate` and `optics`.
TEST(HostileCli, DeepNestingIsBadInput) {
  TempDir t;
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string deep_arg = std::string(10000, '[') + std::string(10000, ']');  // an argument is < 128 KiB
  write_file(
      t.path / "s.json",
      R"({"name": "d", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1, "description": )" +
          deep + "}");
  expect_bad_input(run_beamride({"validate", "s.json"}, t.path), "levels of nested");
  write_file(t.path / "o.json", R"({"vehicle": "type200", "description": )" + deep + "}");
  expect_bad_input(run_beamride({"optics", "o.json"}, t.path), "levels of nested");
  expect_bad_input(run_beamride({"datamap", "build", "--builder", "table", "-o", "m.json", "--option",
                                 "offset_nodes=" + deep_arg},
                                t.path),
                   "levels of nested");
}

// A 200,000-character name overflowed std::regex's stack.
TEST(HostileCli, LongNamesAreBadInput) {
  TempDir t;
  write_file(t.path / "s.json", json{{"name", std::string(200000, 'a')},
                                     {"kind", "scaling_theory"},
                                     {"vehicle", "type200"},
                                     {"mass_kg", 1}}
                                    .dump());
  const auto r = run_beamride({"validate", "s.json"}, t.path);
  expect_bad_input(r, "/name: expected a string of at most 100 characters");
  EXPECT_LT(r.err.size(), 2000u);  // the message shows the length, not the name
  // A file name longer than the system takes was exit 1 (a std::filesystem exception).
  const std::string long_file = std::string(5000, 'x') + ".json";
  expect_bad_input(run_beamride({"validate", long_file}, t.path), "too long");
  expect_bad_input(run_beamride({"run", kQuickstart, "--db", long_file, "--progress", "none"}, t.path),
                   "--db");
  expect_bad_input(run_beamride({"studies", "--db", long_file}, t.path), "--db");
}

TEST(HostileCli, DuplicateKeysSeedsAndNumbersAreBadInput) {
  TempDir t;
  write_file(t.path / "dup.json",
             R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1, "mass_kg": 2})");
  expect_bad_input(run_beamride({"validate", "dup.json"}, t.path), "/mass_kg: expected each key once");
  write_file(
      t.path / "seed.json",
      R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1, "seeds": [9223372036854775808]})");
  expect_bad_input(run_beamride({"validate", "seed.json"}, t.path), "/seeds/0");
  for (const char* count : {"3xyz", "1e6", "-2", " 3", "0x10"})
    expect_bad_input(run_beamride({"datamap", "build", "--builder", "table", "-o", "m.json", "--y-m",
                                   std::string("0:1:") + count, "--z-m", "0:1:3", "--tilt-deg", "0:10:3"},
                                  t.path),
                     "--y-m");
  expect_bad_input(run_beamride({"datamap", "build", "--builder", "table", "-o", "m.json", "--y-m", "0:1x:3",
                                 "--z-m", "0:1:3", "--tilt-deg", "0:10:3"},
                                t.path),
                   "--y-m");
  // rings = 2^32 + 48 was truncated to 48 rings.
  expect_bad_input(
      run_beamride({"datamap", "build", "--builder", "ray-impulse", "-o", "m.json", "--option",
                    "rings=4294967344", "--y-m", "0:1:1", "--z-m", "0:1:1", "--tilt-deg", "0:1:1"},
                   t.path),
      "/rings: expected an integer from 1 to 2000");
  expect_bad_input(run_beamride({"run", kQuickstart, "--db", "r.db", "--jobs", "100000"}, t.path), "--jobs");
  EXPECT_FALSE(fs::exists(t.path / "m.json"));
  EXPECT_FALSE(fs::exists(t.path / "r.db"));
}

// /dev/zero as a vehicle read until memory ran out; a FIFO as a map blocked for ever.
TEST(HostileCli, DevicesAndFifosAreRefused) {
  TempDir t;
  write_file(
      t.path / "v.json",
      json{{"name", "v"}, {"kind", "scaling_theory"}, {"vehicle", "/dev/zero"}, {"mass_kg", 1}}.dump());
  expect_bad_input(run_beamride({"validate", "v.json"}, t.path), "/vehicle: expected");
  ASSERT_EQ(::mkfifo((t.path / "pipe.json").c_str(), 0600), 0);
  write_file(t.path / "f.json", flight_study("pipe.json").dump());
  expect_bad_input(run_beamride({"validate", "f.json"}, t.path), "FIFO");
  expect_bad_input(run_beamride({"validate", "pipe.json"}, t.path), "FIFO");
  expect_bad_input(run_beamride({"datamap", "show", "/dev/zero"}, t.path), "character device");
  expect_bad_input(run_beamride({"cfd", "pipe.json"}, t.path), "FIFO");
}

// The reference_area_scaling kind checked its map only at run time: `validate` said 0, `run`
// created the database and failed.
TEST(HostileCli, EveryKindChecksItsFilesAtValidation) {
  TempDir t;
  write_file(t.path / "r.json", json{{"name", "r"},
                                     {"kind", "reference_area_scaling"},
                                     {"vehicle", "type200"},
                                     {"map", "/etc/passwd"},
                                     {"mass_kg", 1},
                                     {"design", {{"area", {{"lower", 0.5}, {"upper", 1.5}}}}}}
                                    .dump());
  expect_bad_input(run_beamride({"validate", "r.json"}, t.path), "/map");
  expect_bad_input(run_beamride({"run", "r.json", "--db", "r.db"}, t.path), "/map");
  EXPECT_FALSE(fs::exists(t.path / "r.db"));
}

TEST(HostileCli, OversizedStudiesAreRefusedAndTheLimitCanBeRaised) {
  TempDir t;
  json masses = json::array(), seeds = json::array();
  for (int k = 0; k < 1001; ++k) masses.push_back(1 + k);
  for (int k = 0; k < 100; ++k) seeds.push_back(k);
  write_file(t.path / "big.json", json{{"name", "b"},
                                       {"kind", "scaling_theory"},
                                       {"vehicle", "type200"},
                                       {"matrix", {{"mass_kg", masses}}},
                                       {"seeds", seeds}}
                                      .dump());
  const auto r = run_beamride({"validate", "big.json"}, t.path);
  expect_bad_input(r, "at most 100000 runs (--max-runs N raises the limit)");
  EXPECT_NE(r.err.find("100100 runs"), std::string::npos) << r.err;
  write_file(t.path / "small.json", json{{"name", "s"},
                                         {"kind", "scaling_theory"},
                                         {"vehicle", "type200"},
                                         {"matrix", {{"mass_kg", {1, 2, 3}}}}}
                                        .dump());
  expect_bad_input(run_beamride({"run", "small.json", "--max-runs", "2", "--db", "r.db"}, t.path),
                   "at most 2 runs");
  EXPECT_FALSE(fs::exists(t.path / "r.db"));
  EXPECT_EQ(run_beamride({"validate", "small.json", "--max-runs", "3"}, t.path).status, 0);
}

// --db naming another program's SQLite file got beamride's tables added silently; a directory, a
// text file or an empty file was exit 1.
TEST(HostileCli, FilesThatAreNotResultsDatabasesAreRefused) {
  TempDir t;
  ASSERT_EQ(std::system(("sqlite3 " + (t.path / "other.db").string() +
                         " 'CREATE TABLE notes (x); INSERT INTO notes VALUES (1)'")
                            .c_str()),
            0);
  const std::string before = read_file(t.path / "other.db");
  expect_bad_input(run_beamride({"run", kQuickstart, "--db", "other.db", "--progress", "none"}, t.path),
                   "another program");
  EXPECT_EQ(read_file(t.path / "other.db"), before);  // not even the journal mode changed
  expect_bad_input(run_beamride({"query", "SELECT 1", "--db", "other.db"}, t.path), "another program");
  write_file(t.path / "text.db", "not a database at all, just some text\n");
  expect_bad_input(run_beamride({"run", kQuickstart, "--db", "text.db", "--progress", "none"}, t.path),
                   "--db");
  expect_bad_input(run_beamride({"studies", "--db", "text.db"}, t.path), "--db");
  fs::create_directory(t.path / "dir.db");
  expect_bad_input(run_beamride({"run", kQuickstart, "--db", "dir.db", "--progress", "none"}, t.path),
                   "--db");
  expect_bad_input(run_beamride({"report", "--db", "dir.db"}, t.path), "--db");
  write_file(t.path / "empty.db", "");
  expect_bad_input(run_beamride({"runs", "--study", "x", "--db", "empty.db"}, t.path), "--db");
  // An empty file is a new database for `run`.
  EXPECT_EQ(run_beamride({"run", kQuickstart, "--db", "empty.db", "--progress", "none"}, t.path).status, 0);
  EXPECT_EQ(sql_int(t.path / "empty.db", "PRAGMA application_id"), 0x62726964);
}

// A database corrupted under a run left the study (and its runs) 'running'.
TEST(HostileCli, ACorruptDatabaseLeavesNothingRunning) {
  TempDir t;
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  // Corrupt the index that finds a run by its key: opening the study works, starting a run fails.
  const long long page =
      sql_int(t.path / "r.db", "SELECT rootpage FROM sqlite_master WHERE name = 'sqlite_autoindex_runs_1'");
  ASSERT_GT(page, 1);
  {
    std::fstream f(t.path / "r.db", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>((page - 1) * 4096));
    const std::string garbage(4096, '\xa5');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  json study = json::parse(read_file(kQuickstart));
  study["name"] = "second";
  write_file(t.path / "second.json", study.dump());
  const auto r = run_beamride({"run", "second.json", "--db", "r.db", "--progress", "none"}, t.path);
  EXPECT_NE(r.status, 0) << r.err;
  EXPECT_NE(r.status, 2) << r.err;  // the file was a results database; the failure came later
  EXPECT_NE(r.err.find("malformed"), std::string::npos) << r.err;
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM studies WHERE status = 'running'"), 0);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'running'"), 0);
  EXPECT_EQ(
      sql_int(t.path / "r.db", "SELECT count(*) FROM studies WHERE name = 'second' AND status = 'failed'"),
      1);
}

// Read-only commands failed on a database in a directory they cannot write (WAL needs its -shm).
TEST(HostileCli, ReadOnlyCommandsWorkInAReadOnlyDirectory) {
  TempDir t;
  fs::create_directory(t.path / "ro");
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "ro/r.db", "--progress", "none"}, t.path).status, 0);
  ASSERT_FALSE(fs::exists(t.path / "ro/r.db-wal"));  // checkpointed when the writer closed
  fs::permissions(t.path / "ro", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                     fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  // Root ignores directory permissions: run as nobody then.
  std::string prefix;
  if (::geteuid() == 0) {
    if (std::system("command -v setpriv >/dev/null") != 0) GTEST_SKIP() << "root without setpriv";
    prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
  }
  const std::string db = (t.path / "ro/r.db").string();
  const std::string out = (t.path / "ro.out").string();  // written by this process's shell
  const std::string cmd =
      prefix + "'" + std::string(BEAMRIDE_BINARY) + "' studies --db '" + db + "' > '" + out + "' 2>&1";
  const int status = std::system(cmd.c_str());
  fs::permissions(t.path / "ro", fs::perms::owner_all);
  EXPECT_EQ(WEXITSTATUS(status), 0) << read_file(out);
  EXPECT_NE(read_file(out).find("quickstart"), std::string::npos) << read_file(out);
}

// `query` held the whole result: 10^7 rows took 6.6 GB as JSON. Rows now stream in every format:
// the peak memory of 300,000 rows is that of 10 rows, within a few MiB.
TEST(HostileCli, QueryStreamsItsRowsInEveryFormat) {
  TempDir t;
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  const auto sql = [](long n) {
    return "WITH RECURSIVE c(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM c LIMIT " + std::to_string(n) +
           ") SELECT i, i * 0.5 AS half, 'row number ' || i AS label, printf('%0100d', i) AS wide FROM c";
  };
  for (const char* format : {"json", "csv", "table"}) {
    const auto [s10, rss10] = run_measured({"query", sql(10), "--db", "r.db", "--format", format}, t.path);
    const auto [s_many, rss_many] =
        run_measured({"query", sql(300000), "--db", "r.db", "--format", format}, t.path);
    ASSERT_EQ(s10, 0) << format;
    ASSERT_EQ(s_many, 0) << format << read_file(t.path / ".measured.err");
    // Held in memory, the rows alone take > 60 MiB (200 bytes of text each, more as JSON).
    EXPECT_LT(rss_many - rss10, 16 * 1024) << format << ": " << rss10 << " KiB -> " << rss_many << " KiB";
  }
  const auto r = run_beamride({"query", sql(3), "--db", "r.db", "--format", "json"}, t.path);
  ASSERT_EQ(r.status, 0);
  const json rows = json::parse(r.out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[2]["label"], "row number 3");
  EXPECT_EQ(rows[1]["half"], 1.0);
}

// `report -o DIR` was exit 1 and left DIR.tmp behind.
TEST(HostileCli, ReportIntoADirectoryIsBadInputAndLeavesNoTemporaryFile) {
  TempDir t;
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  fs::create_directory(t.path / "out");
  expect_bad_input(run_beamride({"report", "--db", "r.db", "-o", "out", "--format", "md"}, t.path), "-o");
  EXPECT_FALSE(fs::exists(t.path / "out.tmp"));
  EXPECT_EQ(run_beamride({"report", "--db", "r.db", "-o", "r.md"}, t.path).status, 0);
  EXPECT_FALSE(fs::exists(t.path / "r.md.tmp"));
}

// `cfd --out FILE` was exit 1; a huge grid was allocated without an estimate.
TEST(HostileCli, CfdChecksItsOutputAndMemoryBeforeAllocating) {
  TempDir t;
  const json sedov = {
      {"case", "sedov"}, {"cells", {8, 8, 8}}, {"box", {{-0.5, 0.5}, {-0.5, 0.5}, {-0.5, 0.5}}},
      {"energy", 1},     {"rho", 1},           {"p_ambient", 1e-5},
      {"steps", 2},      {"vtk", false}};
  write_file(t.path / "small.json", sedov.dump());
  write_file(t.path / "afile", "x");
  expect_bad_input(run_beamride({"cfd", "small.json", "--out", "afile"}, t.path), "--out");
  json big = sedov;
  big["cells"] = {4096, 4096, 4096};  // 6.9e10 cells: terabytes
  write_file(t.path / "big.json", big.dump());
  auto r = run_beamride({"cfd", "big.json", "--out", "big_out"}, t.path);
  expect_bad_input(r, "/cells: expected a grid whose memory fits");
  EXPECT_FALSE(fs::exists(t.path / "big_out"));
  expect_bad_input(run_beamride({"cfd", "small.json", "--out", "o", "--max-memory", "1M"}, t.path),
                   "fits in 1.0 MiB");
  expect_bad_input(run_beamride({"cfd", "small.json", "--out", "o", "--max-memory", "lots"}, t.path),
                   "--max-memory");
  EXPECT_FALSE(fs::exists(t.path / "o"));
  r = run_beamride({"cfd", "small.json", "--out", "o", "--max-memory", "1G"}, t.path);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(t.path / "o/summary.json"));
}

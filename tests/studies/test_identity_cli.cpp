// A study's identity and status through build/beamride (README, "beamride run"; docs/database.md,
// "One name, one definition" and "Shards and merging"): a study name holds one definition (another
// file under the same name is refused, exit 2, unless --fresh), a shard alone leaves the study
// incomplete, --fresh with --shard deletes only its shard's runs; and the messages of the read-only
// commands, merge and the validator say what the input is.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/types.h>

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/cli_helpers.hpp"

namespace beamride::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Runs SQL that writes (the helpers open read-only): how a test stages a state beamride would not.
void sql_exec(const fs::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(h, sql.c_str(), nullptr, nullptr, &err);
  EXPECT_EQ(rc, SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(h);
}

CommandResult run(const fs::path& dir, const std::string& file, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"run", file, "--db", "r.db", "--progress", "none"};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_beamride(args, dir);
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The shard of a run key, as studies/run/run_session.cpp chooses it (docs/database.md).
unsigned shard_of(const std::string& run_key, unsigned n) {
  return static_cast<unsigned>(std::stoull(run_key.substr(0, 16), nullptr, 16) % n);
}

TEST(StudyIdentity, AnotherDefinitionUnderTheSameNameIsRefusedUnlessFresh) {
  TempDir t;
  const fs::path db = t.path / "r.db";
  write_file(t.path / "seven.json", many_masses_study(7, "sp"));
  ASSERT_EQ(run(t.path, "seven.json").status, 0);
  const std::string first_hash = sql_text(db, "SELECT file_sha256 FROM studies");

  // Two masses under the same name: refused, naming both files' hashes and --fresh; nothing changes.
  write_file(t.path / "two.json", many_masses_study(2, "sp"));
  const CommandResult r = run(t.path, "two.json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "/name")) << r.err;
  EXPECT_TRUE(has(r.err, first_hash.substr(0, 12))) << r.err;
  EXPECT_TRUE(has(r.err, "--fresh")) << r.err;
  EXPECT_EQ(sql_text(db, "SELECT file_sha256 FROM studies"), first_hash);
  EXPECT_EQ(sql_int(db, "SELECT runs_expected FROM studies"), 7);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs"), 7);
  EXPECT_EQ(sql_text(db, "SELECT status FROM studies"), "complete");

  // The same definition written out differently (another file hash) resumes: nothing to run.
  write_file(t.path / "seven-indented.json", json::parse(many_masses_study(7, "sp")).dump(2));
  const CommandResult again = run(t.path, "seven-indented.json");
  EXPECT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs WHERE attempts = 1"), 7);

  // A reworded description is the same definition: it resumes (nothing to run) and is recorded.
  json reworded = json::parse(many_masses_study(7, "sp"));
  reworded["description"] = "the same seven masses, described again";
  write_file(t.path / "seven-reworded.json", reworded.dump());
  const CommandResult prose = run(t.path, "seven-reworded.json");
  EXPECT_EQ(prose.status, 0) << prose.err;
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs WHERE attempts = 1"), 7);
  EXPECT_EQ(sql_text(db, "SELECT description FROM studies"), "the same seven masses, described again");

  // --fresh replaces the definition: the two runs of the new file, and their statistics only.
  ASSERT_EQ(run(t.path, "two.json", {"--fresh"}).status, 0);
  const std::string second_hash = sql_text(db, "SELECT file_sha256 FROM studies");
  EXPECT_NE(second_hash, first_hash);
  EXPECT_TRUE(has(r.err, second_hash.substr(0, 12))) << r.err;
  EXPECT_EQ(sql_int(db, "SELECT runs_expected FROM studies"), 2);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 2);
  EXPECT_EQ(sql_int(db, "SELECT max(n) FROM metric_stats"), 2);
  expect_consistent(db);
}

// Two processes starting different definitions of one study at once: the registration is one
// transaction, so exactly one of them runs and the database holds its runs only.
TEST(StudyIdentity, TwoProcessesCannotBothRegisterADefinition) {
  TempDir t;
  const fs::path db = t.path / "r.db";
  write_file(t.path / "a.json", many_masses_study(300, "sp"));
  write_file(t.path / "b.json", many_masses_study(200, "sp"));
  const pid_t a = spawn_beamride({"run", "a.json", "--db", "r.db", "--progress", "none"}, t.path, "a");
  const pid_t b = spawn_beamride({"run", "b.json", "--db", "r.db", "--progress", "none"}, t.path, "b");
  const int ra = wait_for_exit(a), rb = wait_for_exit(b);
  ASSERT_TRUE((ra == 0 && rb == 2) || (ra == 2 && rb == 0))
      << ra << " " << rb << "\n"
      << read_file(t.path / "a.err") << read_file(t.path / "b.err");
  const long long expected = ra == 0 ? 300 : 200;
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs"), expected);
  EXPECT_EQ(sql_int(db, "SELECT runs_expected FROM studies"), expected);
  EXPECT_EQ(sql_int(db, "SELECT max(n) FROM metric_stats"), expected);
  EXPECT_EQ(sql_text(db, "SELECT status FROM studies"), "complete");
}

TEST(StudyShards, AShardAloneLeavesTheStudyIncompleteAndFreshDeletesOnlyItsRuns) {
  TempDir t;
  const fs::path db = t.path / "r.db";
  write_file(t.path / "sp.json", many_masses_study(7, "sp"));
  ASSERT_EQ(run(t.path, "sp.json", {"--shard", "0/3"}).status, 0);
  const long long first = sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'");
  ASSERT_GT(first, 0);
  ASSERT_LT(first, 7);
  // Incomplete: the study file has 7 runs; the report counts them too.
  EXPECT_EQ(sql_text(db, "SELECT status FROM studies"), "interrupted");
  EXPECT_EQ(sql_text(db, "SELECT error FROM studies"), std::to_string(7 - first) + " of 7 runs not complete");
  ASSERT_EQ(run_beamride({"report", "sp", "--db", "r.db", "--format", "md", "-o", "r.md"}, t.path).status, 0);
  EXPECT_TRUE(has(read_file(t.path / "r.md"), "| " + std::to_string(first) + "/7 |"))
      << read_file(t.path / "r.md");

  const CommandResult listed = run_beamride({"studies", "--db", "r.db", "--format", "csv"}, t.path);
  EXPECT_TRUE(has(listed.out, "sp,scaling_theory,interrupted,7," + std::to_string(first) + ",0,"))
      << listed.out;

  ASSERT_EQ(run(t.path, "sp.json", {"--shard", "1/3"}).status, 0);
  ASSERT_EQ(run(t.path, "sp.json", {"--shard", "2/3"}).status, 0);
  EXPECT_EQ(sql_text(db, "SELECT status FROM studies"), "complete");
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 7);

  // --fresh --shard 0/3 reruns shard 0 and leaves the other shards' runs as they were.
  std::map<std::string, std::string> before;  // run key -> id and finish time
  for (const std::string& row : sql_rows(db, "SELECT run_key, id || ' ' || finished_at FROM runs"))
    before[row.substr(0, row.find('|'))] = row.substr(row.find('|') + 1);
  sql_exec(db, "UPDATE runs SET attempts = 5");  // a rerun run is inserted again (attempts 1)
  ASSERT_EQ(run(t.path, "sp.json", {"--fresh", "--shard", "0/3"}).status, 0);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 7);
  int rerun = 0, kept = 0;
  for (const std::string& row :
       sql_rows(db, "SELECT run_key, id || ' ' || finished_at, attempts FROM runs")) {
    const std::string key = row.substr(0, row.find('|'));
    const std::string rest = row.substr(row.find('|') + 1);
    const std::string when = rest.substr(0, rest.find('|')), attempts = rest.substr(rest.find('|') + 1);
    if (shard_of(key, 3) == 0) {
      EXPECT_EQ(attempts, "1") << key;
      ++rerun;
    } else {
      EXPECT_EQ(attempts, "5") << key;
      EXPECT_EQ(when, before[key]) << key;
      ++kept;
    }
  }
  EXPECT_EQ(rerun, first);
  EXPECT_EQ(kept, 7 - first);
  EXPECT_EQ(sql_text(db, "SELECT status FROM studies"), "complete");
  EXPECT_EQ(sql_int(db, "SELECT max(n) FROM metric_stats"), 7);
  EXPECT_EQ(sql_int(db, "SELECT min(n) FROM metric_stats"), 7);
  expect_consistent(db);
}

TEST(Messages, NaNIsNamedAtItsPathAsNotJson) {
  TempDir t;
  write_file(t.path / "a.json",
             R"({"name": "a", "kind": "aero", "vehicle": "type200", "mach": [0.3, NaN], "alpha_deg": 0})");
  const CommandResult r = run_beamride({"validate", "a.json"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "/mach/1")) << r.err;
  EXPECT_TRUE(has(r.err, "NaN is not a number JSON allows")) << r.err;
  EXPECT_FALSE(has(r.err, "beamride-nonfinite")) << r.err;
  EXPECT_FALSE(has(r.err, "\\u0001")) << r.err;
}

TEST(Messages, MaxRunsZeroSaysWhatItTakes) {
  TempDir t;
  const CommandResult r = run_beamride(
      {"validate", BEAMRIDE_SOURCE_DIR "/studies/examples/quickstart.json", "--max-runs", "0"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "--max-runs")) << r.err;
  EXPECT_TRUE(has(r.err, "at least 1")) << r.err;
  EXPECT_LT(r.err.size(), 300u) << r.err;  // not the range of a double, 309 digits of it
}

TEST(Messages, MergeSaysWhatAnInputOrTheOutputIs) {
  TempDir t;
  write_file(t.path / "sp.json", many_masses_study(2, "sp"));
  ASSERT_EQ(run(t.path, "sp.json").status, 0);
  fs::create_directory(t.path / "dir.db");
  CommandResult r = run_beamride({"merge", "out.db", "r.db", "dir.db"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "IN 2")) << r.err;
  EXPECT_TRUE(has(r.err, "a directory")) << r.err;
  EXPECT_FALSE(has(r.err, "no such file")) << r.err;
  r = run_beamride({"merge", "out.db", "/dev/null"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "not a regular file")) << r.err;
  EXPECT_FALSE(has(r.err, "no such file")) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "out.db"));

  // An SQLite file of another program as OUT is OUT's problem, and it is left as it was.
  sql_exec(t.path / "foreign.db", "CREATE TABLE notes (t TEXT)");
  r = run_beamride({"merge", "foreign.db", "r.db"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "  OUT: ")) << r.err;
  EXPECT_FALSE(has(r.err, "  IN")) << r.err;
  EXPECT_TRUE(has(r.err, "not a beamride results database")) << r.err;
  EXPECT_EQ(sql_int(t.path / "foreign.db", "SELECT count(*) FROM sqlite_master"), 1);
}

TEST(Messages, ReadOnlyCommandsOnAForeignDatabaseSayTheyOpenItReadOnly) {
  TempDir t;
  sql_exec(t.path / "foreign.db", "CREATE TABLE notes (t TEXT)");
  for (const std::vector<std::string>& args : {std::vector<std::string>{"studies", "--db", "foreign.db"},
                                               {"query", "SELECT 1", "--db", "foreign.db"}}) {
    const CommandResult r = run_beamride(args, t.path);
    EXPECT_EQ(r.status, 2) << args[0];
    EXPECT_TRUE(has(r.err, "not a beamride results database")) << r.err;
    EXPECT_TRUE(has(r.err, "read-only")) << r.err;
    EXPECT_FALSE(has(r.err, "refusing to add")) << r.err;
  }
  EXPECT_EQ(sql_int(t.path / "foreign.db", "SELECT count(*) FROM sqlite_master"), 1);
}

// fts3_tokenizer('simple') returns the address of SQLite's tokenizer module: off on every connection.
TEST(Messages, QueryCannotReadAPointerThroughFts3Tokenizer) {
  TempDir t;
  write_file(t.path / "sp.json", many_masses_study(1, "sp"));
  ASSERT_EQ(run(t.path, "sp.json").status, 0);
  const CommandResult r = run_beamride(
      {"query", "SELECT fts3_tokenizer('simple') IS NULL AS hidden", "--db", "r.db", "--format", "csv"},
      t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "hidden\n1\n");
}

TEST(Messages, ReportNamesAStudyOnceWhenItIsNamedTwice) {
  TempDir t;
  write_file(t.path / "sp.json", many_masses_study(2, "sp"));
  ASSERT_EQ(run(t.path, "sp.json").status, 0);
  ASSERT_EQ(
      run_beamride({"report", "sp", "sp", "--db", "r.db", "--format", "md", "-o", "r.md"}, t.path).status, 0);
  const std::string md = read_file(t.path / "r.md");
  const std::string section = "sp: runs by variant";
  const auto at = md.find(section);
  ASSERT_NE(at, std::string::npos) << md;
  EXPECT_EQ(md.find(section, at + 1), std::string::npos) << md;
  EXPECT_FALSE(has(md, "2 studies")) << md;
}

TEST(Messages, ScalingRefusesWhatHasNoFiniteAnswer) {
  TempDir t;
  CommandResult r = run_beamride({"scaling", "--mass", "1e308", "--format", "json"}, t.path);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_TRUE(has(r.err, "--mass")) << r.err;
  EXPECT_FALSE(has(r.out, "null")) << r.out;

  // A single_pulse study whose impulses are negative (k_b < 0): no interaction-time law.
  write_file(t.path / "p.json", json{{"name", "p"},
                                     {"kind", "single_pulse"},
                                     {"vehicle", "type200"},
                                     {"resolution", 4},
                                     {"mode", "axisymmetric"},
                                     {"max_tstar", 5},
                                     {"end_quiet_tstar", 1},
                                     {"threads", 1}}
                                    .dump());
  ASSERT_EQ(run(t.path, "p.json").status, 0);
  sql_exec(t.path / "r.db", "UPDATE metrics SET value = -abs(value) WHERE name = 'impulse_x_Ns'");
  r = run_beamride({"scaling", "--mass", "1", "--from-study", "p", "--db", "r.db"}, t.path);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_TRUE(has(r.err, "--from-study")) << r.err;
  EXPECT_FALSE(has(r.out, "nan")) << r.out;
}

TEST(Messages, CfdMapBuildRefusesAVehicle) {
  TempDir t;
  const CommandResult r = run_beamride(
      {"datamap", "build", "--builder", "cfd", "--from-study", "m", "--vehicle", "nope", "-o", "m.map.json"},
      t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "--vehicle")) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "m.map.json"));
}

}  // namespace
}  // namespace beamride::testing

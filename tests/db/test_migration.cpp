// The forward migrations: from schema version 1, on a database written by beamride at version 1
// (tests/db/fixtures/README.md): every value is still there and queryable, in the new layout, and
// the file resumes like any other; from version 2 (the layout of docs/database.md without the cache)
// to 3 (the evaluation cache); and from a pre-release build's "version 2" (version 1 plus the cache)
// to 3 (docs/database.md#version-3-the-evaluation-cache).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "db/database.hpp"
#include "db/query.hpp"
#include "db/writer.hpp"

using namespace beamride::db;
namespace fs = std::filesystem;

namespace {

struct Fixture {
  static inline int counter = 0;
  fs::path dir = fs::temp_directory_path() /
                 ("beamride-migration-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::string path = (dir / "v1.db").string();
  Fixture() {
    fs::create_directories(dir);
    fs::copy_file(BEAMRIDE_SOURCE_DIR "/tests/db/fixtures/schema-v1.db", path,
                  fs::copy_options::overwrite_existing);
  }
  ~Fixture() { fs::remove_all(dir); }
};

std::vector<std::vector<Value>> rows(const std::string& path, const std::string& sql) {
  return ReadOnlyDatabase(path).query(sql).rows;
}
std::int64_t count(const std::string& path, const std::string& sql) {
  return std::get<std::int64_t>(rows(path, sql).at(0).at(0));
}

// A database's contents in a layout-free form. metric_order: how the version orders a run's metrics
// as recorded (version 1 kept it only as the rowid, version 2 in seq).
struct Contents {
  std::vector<std::vector<Value>> runs, params, metrics, evaluations, x, extras, trajectory, studies;
};
Contents read(const std::string& path, const std::string& metric_order) {
  Contents c;
  c.studies = rows(path, "SELECT id, name, kind, file_sha256, definition, status FROM studies ORDER BY id");
  c.runs = rows(
      path,
      "SELECT id, study_id, run_key, run_index, variant, seed, params, status, error, attempts FROM runs "
      "ORDER BY id");
  c.params = rows(path, "SELECT run_id, name, in_matrix, value, text FROM run_params ORDER BY run_id, name");
  c.metrics = rows(path, "SELECT run_id, name, value, text FROM metrics ORDER BY run_id, " + metric_order);
  c.evaluations = rows(
      path, "SELECT run_id, seq, pulse, f, status, message, wall_s FROM evaluations ORDER BY run_id, seq");
  c.x = rows(path, "SELECT run_id, seq, i, value FROM evaluation_x ORDER BY run_id, seq, i");
  c.extras = rows(path, "SELECT run_id, seq, name, value FROM evaluation_extras ORDER BY run_id, seq, name");
  c.trajectory = rows(path, "SELECT * FROM trajectory ORDER BY run_id, pulse");
  return c;
}

}  // namespace

TEST(Migration, FixtureIsVersion1) {
  Fixture f;
  EXPECT_EQ(count(f.path, "PRAGMA user_version"), 1);
  EXPECT_EQ(count(f.path, "SELECT count(*) FROM runs"), 10);
  EXPECT_EQ(count(f.path, "SELECT count(*) FROM evaluation_x"), 820);
}

TEST(Migration, EveryValueSurvivesInTheNewLayout) {
  Fixture f;
  const Contents before = read(f.path, "rowid");
  { Writer w(f.path); }  // opening migrates
  EXPECT_EQ(count(f.path, "PRAGMA user_version"), schema_version());
  EXPECT_EQ(std::get<std::string>(rows(f.path, "PRAGMA integrity_check").at(0).at(0)), "ok");
  EXPECT_TRUE(rows(f.path, "PRAGMA foreign_key_check").empty());
  const Contents after = read(f.path, "seq");
  EXPECT_EQ(after.studies, before.studies);
  EXPECT_EQ(after.runs, before.runs);
  EXPECT_EQ(after.params, before.params);
  EXPECT_EQ(after.metrics, before.metrics);  // seq reproduces the recording order
  EXPECT_EQ(after.evaluations, before.evaluations);
  EXPECT_EQ(after.x, before.x);  // through the view: columns x0..x3 and evaluation_x_rest
  EXPECT_EQ(after.extras, before.extras);
  EXPECT_EQ(after.trajectory, before.trajectory);
  EXPECT_EQ(before.x.size(), 820u);

  // The new layout itself: 2-D x in the columns, the 6-D run's components 4 and 5 in the rest table.
  EXPECT_EQ(count(f.path,
                  "SELECT count(*) FROM evaluations WHERE nx = 2 AND x0 IS NOT NULL AND x1 IS NOT NULL AND "
                  "x2 IS NULL"),
            count(f.path, "SELECT count(*) FROM evaluations WHERE nx = 2"));
  EXPECT_EQ(count(f.path, "SELECT count(*) FROM evaluation_x_rest"),
            2 * count(f.path, "SELECT count(*) FROM evaluations WHERE nx = 6"));
  EXPECT_GT(count(f.path, "SELECT count(*) FROM evaluations WHERE nx = 6"), 0);
  EXPECT_EQ(count(f.path, "SELECT count(*) FROM metric_names"),
            count(f.path, "SELECT count(DISTINCT name) FROM metrics"));
  for (const char* table : {"evaluations", "evaluation_x_rest", "evaluation_extras", "metrics", "run_params",
                            "trajectory", "series"})
    EXPECT_NE(std::get<std::string>(
                  rows(f.path, std::string("SELECT sql FROM sqlite_master WHERE name = '") + table + "'")
                      .at(0)
                      .at(0))
                  .find("WITHOUT ROWID"),
              std::string::npos)
        << table;
  // The statistics of the complete runs' metrics, per study and variant.
  EXPECT_EQ(
      count(f.path, "SELECT count(*) FROM metric_stats"),
      count(f.path,
            "SELECT count(*) FROM (SELECT DISTINCT r.study_id, r.variant, m.name FROM metrics m JOIN runs r "
            "ON r.id = m.run_id WHERE r.status = 'complete' AND m.value IS NOT NULL)"));
  EXPECT_EQ(count(f.path,
                  "SELECT n FROM metric_stats s JOIN studies t ON t.id = s.study_id WHERE t.name = "
                  "'quickstart' AND s.name = 'energy_J'"),
            3);
  // metrics_wide was rebuilt from metric_names.
  EXPECT_EQ(count(f.path, "SELECT count(*) FROM metrics_wide"), 10);
}

TEST(Migration, MigratedFileResumes) {
  Fixture f;
  { Writer w(f.path); }
  Writer w(f.path);
  const std::int64_t study =
      std::get<std::int64_t>(rows(f.path, "SELECT id FROM studies WHERE name = 'v1-killed'").at(0).at(0));
  const auto states = w.run_states(study);
  ASSERT_EQ(states.size(), 1u);
  const auto& [key, state] = *states.begin();
  EXPECT_EQ(state.status, "running");  // left by the killed version-1 process: no holder, so dead
  RunRecord r;
  r.run_key = key;
  r.study_sha256 = "x";
  const auto claims = w.claim_runs(study, {r}, {state});
  ASSERT_EQ(claims.at(0).outcome, ClaimOutcome::claimed);
  w.flush();
  // The old attempt's rows went with it; the new attempt counts as the second.
  EXPECT_EQ(
      count(f.path,
            "SELECT count(*) FROM evaluations e JOIN runs r ON r.id = e.run_id JOIN studies s ON s.id = "
            "r.study_id WHERE s.name = 'v1-killed'"),
      0);
  EXPECT_EQ(count(f.path, "SELECT attempts FROM runs WHERE id = " + std::to_string(claims[0].run_id)), 2);
}

TEST(Migration, ReopeningChangesNothing) {
  Fixture f;
  { Writer w(f.path); }
  const auto schema = rows(f.path, "SELECT type, name, sql FROM sqlite_master ORDER BY name");
  { Writer w(f.path); }
  EXPECT_EQ(rows(f.path, "SELECT type, name, sql FROM sqlite_master ORDER BY name"), schema);
}

namespace {

std::vector<std::vector<Value>> schema_names(const std::string& path) {
  return rows(path, "SELECT type, name FROM sqlite_master ORDER BY type, name");
}

CachedEvaluation entry(const std::string& key) {
  CachedEvaluation e;
  e.key = key;
  e.kind = "coupled_pulse";
  e.inputs = "{}";
  e.code_version = "test";
  e.values = {{"dU_x_mps", 3.5}};
  e.series = {{"p", 0, 0.0, 1.0}};
  return e;
}

}  // namespace

TEST(Migration, Version2GainsTheEvaluationCache) {
  Fixture f;
  { Writer w(f.path); }
  const auto v3 = schema_names(f.path);
  {  // back to version 2: its layout without the cache tables
    Connection c(f.path);
    c.exec(
        "DROP TABLE evaluation_cache_series; DROP TABLE evaluation_cache_values; DROP TABLE evaluation_cache;"
        " PRAGMA user_version = 2");
  }
  EXPECT_EQ(count(f.path, "SELECT count(*) FROM sqlite_master WHERE name LIKE 'evaluation_cache%'"), 0);
  {
    Writer w(f.path);
    EXPECT_GT(w.add_cached_evaluation(entry("k")), 0);
  }
  EXPECT_EQ(count(f.path, "PRAGMA user_version"), schema_version());
  EXPECT_EQ(schema_names(f.path), v3);
  EXPECT_EQ(count(f.path, "SELECT count(*) FROM evaluation_x"), 820);
  EXPECT_EQ(count(f.path, "SELECT count(*) FROM evaluation_cache_values"), 1);
}

TEST(Migration, DesignBranchVersion2KeepsItsCacheAndGetsTheNewLayout) {
  Fixture f;
  const Contents before = read(f.path, "rowid");
  {  // what the design branch wrote as version 2: version 1 plus the cache tables, one entry in them
    Connection c(f.path);
    c.exec(R"sql(
CREATE TABLE evaluation_cache (
  id INTEGER PRIMARY KEY, cache_key TEXT NOT NULL UNIQUE, kind TEXT NOT NULL, inputs TEXT NOT NULL,
  code_version TEXT NOT NULL, status TEXT NOT NULL CHECK (status IN ('ok','failed')), message TEXT, wall_s REAL,
  study TEXT, run_key TEXT, host TEXT NOT NULL, created_at TEXT NOT NULL, computations INTEGER NOT NULL DEFAULT 1);
CREATE TABLE evaluation_cache_values (
  entry_id INTEGER NOT NULL REFERENCES evaluation_cache(id) ON DELETE CASCADE, name TEXT NOT NULL, value REAL,
  PRIMARY KEY (entry_id, name));
CREATE TABLE evaluation_cache_series (
  entry_id INTEGER NOT NULL REFERENCES evaluation_cache(id) ON DELETE CASCADE, name TEXT NOT NULL,
  i INTEGER NOT NULL, t REAL, value REAL, PRIMARY KEY (entry_id, name, i));
INSERT INTO evaluation_cache (id, cache_key, kind, inputs, code_version, status, host, created_at)
  VALUES (7, 'old', 'coupled_pulse', '{}', 'design', 'ok', 'h', '2026-12-01T00:00:00Z');
INSERT INTO evaluation_cache_values VALUES (7, 'dU_x_mps', 2.5);
INSERT INTO evaluation_cache_series VALUES (7, 'p', 0, 0.0, 1.0), (7, 'p', 1, 0.5, 4.0);
PRAGMA user_version = 2;
)sql");
  }
  Fixture reference;  // the same version-1 file migrated directly
  { Writer w(reference.path); }
  {
    Writer w(f.path);
    const auto old = w.find_cached_evaluation("old", true);
    ASSERT_TRUE(old.has_value());
    EXPECT_EQ(old->id, 7);
    EXPECT_DOUBLE_EQ(old->values.at("dU_x_mps"), 2.5);
    ASSERT_EQ(old->series.size(), 2u);
    EXPECT_DOUBLE_EQ(old->series[1].value, 4.0);
    EXPECT_GT(w.add_cached_evaluation(entry("new")), 7);
  }
  EXPECT_EQ(count(f.path, "PRAGMA user_version"), schema_version());
  EXPECT_EQ(std::get<std::string>(rows(f.path, "PRAGMA integrity_check").at(0).at(0)), "ok");
  EXPECT_EQ(schema_names(f.path), schema_names(reference.path));
  const Contents after = read(f.path, "seq");
  EXPECT_EQ(after.runs, before.runs);
  EXPECT_EQ(after.metrics, before.metrics);
  EXPECT_EQ(after.evaluations, before.evaluations);
  EXPECT_EQ(after.x, before.x);  // through the evaluation_x view
  EXPECT_EQ(after.extras, before.extras);
  EXPECT_EQ(count(f.path, "SELECT count(*) FROM evaluation_cache"), 2);
}

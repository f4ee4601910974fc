// The results database: schema version, single writer, resume semantics, read-only queries.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <set>
#include <thread>

#include "db/database.hpp"
#include "db/query.hpp"
#include "db/writer.hpp"

using namespace beamride::db;

namespace {

struct TempDb {
  std::filesystem::path dir = std::filesystem::temp_directory_path() /
                              ("beamride-db-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::string path;
  TempDb() {
    std::filesystem::create_directories(dir);
    path = (dir / "results.db").string();
  }
  ~TempDb() { std::filesystem::remove_all(dir); }
  static inline int counter = 0;
};

std::int64_t count(const ReadOnlyDatabase& db, const std::string& sql) {
  return std::get<std::int64_t>(db.query(sql).rows.at(0).at(0));
}

StudyRecord study(const std::string& name) {
  return {name, "scaling_theory", "", "s.json", "abc", "{}"};
}
RunRecord run(const std::string& key) {
  return {key, 0, "v", 1, "{}", {{"mass_kg", true, 1.0, std::nullopt}}, "abc", "w"};
}

}  // namespace

TEST(Database, SchemaVersionIsRecorded) {
  TempDb t;
  { Writer w(t.path); }
  ReadOnlyDatabase db(t.path);
  EXPECT_EQ(count(db, "PRAGMA user_version"), schema_version());
  EXPECT_EQ(std::get<std::string>(db.query("PRAGMA journal_mode").rows[0][0]), "wal");
}

TEST(Database, RefusesNewerSchema) {
  TempDb t;
  { Writer w(t.path); }
  {
    Connection c(t.path);
    c.exec("PRAGMA user_version=" + std::to_string(schema_version() + 1));
  }
  EXPECT_THROW(Writer w(t.path), DbError);
}

TEST(Database, RunLifecycleAndResume) {
  TempDb t;
  {
    Writer w(t.path);
    const auto sid = w.open_study(study("s"), false);
    const auto r1 = w.begin_run(sid, run("k1"));
    EvaluationRow e;
    e.seq = 0;
    e.f = 1.5;
    e.x = {1, 2, 3};
    e.extras = {{"g", 0.5}};
    w.add_evaluations(r1, {e});
    w.finish_run(r1, "complete", "", 0.1,
                 {{"best", 1.5, std::nullopt}, {"status", std::nullopt, "converged"}});
    // A run left 'running' (a killed process) with partial rows.
    const auto r2 = w.begin_run(sid, run("k2"));
    w.add_evaluations(r2, {e});
    w.flush();
    EXPECT_EQ(w.run_statuses(sid).at("k1"), "complete");
    EXPECT_EQ(w.run_statuses(sid).at("k2"), "running");
    // Completed runs cannot be begun again.
    EXPECT_THROW(w.begin_run(sid, run("k1")), DbError);
  }
  {
    Writer w(t.path);
    const auto sid = w.open_study(study("s"), false);
    const auto r2 = w.begin_run(sid, run("k2"));  // rerun: partial rows removed
    w.finish_run(r2, "complete", "", 0.1, {});
    w.finish_study(sid, "complete", "", 1.0);
    w.flush();
  }
  ReadOnlyDatabase db(t.path);
  EXPECT_EQ(count(db, "SELECT count(*) FROM runs"), 2);
  EXPECT_EQ(count(db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 2);
  EXPECT_EQ(count(db, "SELECT count(*) FROM evaluations"), 1);
  EXPECT_EQ(count(db, "SELECT count(*) FROM evaluation_x"), 3);
  EXPECT_EQ(count(db, "SELECT attempts FROM runs WHERE run_key = 'k2'"), 2);
  EXPECT_EQ(count(db,
                  "SELECT count(*) FROM evaluation_x x LEFT JOIN evaluations e USING (run_id, seq) WHERE e.f "
                  "IS NULL"),
            0);
  // The wide view has one column per metric.
  const auto wide = db.query("SELECT best, status FROM metrics_wide WHERE best IS NOT NULL");
  ASSERT_EQ(wide.rows.size(), 1u);
  EXPECT_DOUBLE_EQ(std::get<double>(wide.rows[0][0]), 1.5);
  EXPECT_EQ(count(db,
                  "SELECT count(*) FROM runs r JOIN studies s ON s.id = r.study_id WHERE r.git_commit = "
                  "s.git_commit AND r.tool_version != ''"),
            2);
}

TEST(Database, FreshDeletesTheStudysRuns) {
  TempDb t;
  Writer w(t.path);
  auto sid = w.open_study(study("s"), false);
  w.finish_run(w.begin_run(sid, run("k1")), "complete", "", 0, {{"m", 1.0, std::nullopt}});
  w.flush();
  {
    ReadOnlyDatabase db(t.path);
    EXPECT_EQ(count(db, "SELECT n FROM metric_stats WHERE name = 'm'"), 1);
  }
  sid = w.open_study(study("s"), true);
  EXPECT_TRUE(w.run_statuses(sid).empty());
  w.flush();
  ReadOnlyDatabase db(t.path);
  EXPECT_EQ(count(db, "SELECT count(*) FROM metrics"), 0);
  EXPECT_EQ(count(db, "SELECT count(*) FROM metric_stats"), 0);
}

// The writer runs without SQLite's foreign-key checks (they cost a fifth of an insert) and deletes
// runs with delete_runs: every table that references runs must be in run_tables(), and --fresh
// must leave no row of a deleted run in any of them.
TEST(Database, DeletingRunsLeavesNoRowOfThemInAnyTable) {
  TempDb t;
  Writer w(t.path);
  auto sid = w.open_study(study("s"), false);
  for (const char* key : {"k1", "k2"}) {
    const auto r = w.begin_run(sid, run(key));
    EvaluationRow e;
    e.x = {1, 2, 3, 4, 5, 6};  // x4, x5 in evaluation_x_rest
    e.extras = {{"drag", 0.5}};
    w.add_evaluations(r, {e});
    w.add_trajectory(r, {TrajectoryRow{}});
    w.add_series(r, {{"p", 0, 0.0, 1.0}});
    w.add_artifact(r, {"map", "csv", "m.csv", ""});
    w.finish_run(r, "complete", "", 0, {{"m", 1.0, std::nullopt}});
  }
  w.flush();
  {
    Connection c(t.path);  // read-only queries may not call pragma functions
    Statement s(c.handle(),
                "SELECT m.name FROM sqlite_master m, pragma_foreign_key_list(m.name) f "
                "WHERE m.type = 'table' AND f.\"table\" = 'runs'");
    std::set<std::string> referencing;
    while (s.step()) referencing.insert(s.column_text(0));
    ReadOnlyDatabase db(t.path);
    EXPECT_EQ(referencing, std::set<std::string>(run_tables().begin(), run_tables().end()));
    for (const char* table : run_tables())
      EXPECT_GT(count(db, std::string("SELECT count(*) FROM ") + table), 0) << table;
  }
  sid = w.open_study(study("s"), true);
  w.flush();
  ReadOnlyDatabase db(t.path);
  EXPECT_EQ(count(db, "SELECT count(*) FROM runs"), 0);
  for (const char* table : run_tables())
    EXPECT_EQ(count(db, std::string("SELECT count(*) FROM ") + table), 0) << table;
  EXPECT_TRUE(db.query("PRAGMA foreign_key_check").rows.empty());
}

TEST(ReadOnlyQuery, RefusesEveryWrite) {
  TempDb t;
  {
    Writer w(t.path);
    w.open_study(study("s"), false);
  }
  ReadOnlyDatabase db(t.path);
  for (const char* sql :
       {"INSERT INTO studies (name) VALUES ('x')", "UPDATE studies SET name = 'y'", "DELETE FROM studies",
        "DROP TABLE runs", "CREATE TABLE t (x)", "ATTACH DATABASE ':memory:' AS other",
        "PRAGMA user_version = 7", "PRAGMA journal_mode = DELETE", "SELECT 1; DELETE FROM studies", "BEGIN",
        "ALTER TABLE runs ADD COLUMN z"}) {
    EXPECT_THROW(db.query(sql), std::runtime_error) << sql;
  }
  EXPECT_EQ(count(db, "SELECT count(*) FROM studies"), 1);
  EXPECT_EQ(count(db, "PRAGMA user_version"), schema_version());
  EXPECT_NO_THROW(db.query("PRAGMA table_info(runs)"));
  EXPECT_NO_THROW(db.query("PRAGMA integrity_check"));
  EXPECT_NO_THROW(db.query("WITH x AS (SELECT 1 AS a) SELECT a FROM x"));
}

TEST(ReadOnlyQuery, RejectsFilesThatAreNotResultsDatabases) {
  TempDb t;
  EXPECT_THROW(ReadOnlyDatabase db(t.path), std::runtime_error);  // missing
  {
    Connection c(t.path);
    c.exec("CREATE TABLE other (x)");
  }
  EXPECT_THROW(ReadOnlyDatabase db(t.path), std::runtime_error);
}

TEST(ReadOnlyQuery, NonFiniteValuesAreStoredAsNull) {
  TempDb t;
  Writer w(t.path);
  const auto sid = w.open_study(study("s"), false);
  const auto r = w.begin_run(sid, run("k"));
  EvaluationRow e;
  e.f = std::nan("");
  e.status = "failed";
  e.message = "NaN objective";
  w.add_evaluations(r, {e});
  w.finish_run(r, "complete", "", 0, {});
  w.flush();
  ReadOnlyDatabase db(t.path);
  const auto q = db.query("SELECT f, status, message FROM evaluations");
  EXPECT_TRUE(std::holds_alternative<std::nullptr_t>(q.rows[0][0]));
  EXPECT_EQ(std::get<std::string>(q.rows[0][2]), "NaN objective");
}

// The evaluation cache is written synchronously and committed when add_cached_evaluation returns,
// whatever rows the group commit is still gathering: another connection (a process started after
// a kill of this one) sees the entry at once, with its values and series.
TEST(Database, CachedEvaluationIsCommittedWhenAddReturns) {
  TempDb t;
  Writer w(t.path);
  const std::int64_t study_id = w.open_study(study("cache"), false);
  const std::int64_t run_id = w.begin_run(study_id, run("r"));
  std::vector<EvaluationRow> rows(3);  // asynchronous rows queued before
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k].seq = static_cast<std::int64_t>(k);
  w.add_evaluations(run_id, rows);
  CachedEvaluation e;
  e.key = "k1";
  e.kind = "coupled_pulse";
  e.inputs = R"({"resolution":6})";
  e.code_version = "test";
  e.values = {{"dU_x_mps", 1.25}, {"E_J", 400.0}};
  e.series = {{"p", 0, 0.0, 1.0}, {"p", 1, 0.5, 2.0}};
  const std::int64_t id = w.add_cached_evaluation(e);
  EXPECT_GT(id, 0);
  {
    const ReadOnlyDatabase other(t.path);
    EXPECT_EQ(count(other, "SELECT count(*) FROM evaluation_cache WHERE cache_key = 'k1'"), 1);
    EXPECT_EQ(count(other, "SELECT count(*) FROM evaluation_cache_values"), 2);
    EXPECT_EQ(count(other, "SELECT count(*) FROM evaluation_cache_series"), 2);
    EXPECT_EQ(count(other, "SELECT count(*) FROM evaluations"), 3);  // committed with it, in order
  }
  const auto found = w.find_cached_evaluation("k1", true);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->id, id);
  EXPECT_DOUBLE_EQ(found->values.at("dU_x_mps"), 1.25);
  ASSERT_EQ(found->series.size(), 2u);
  EXPECT_DOUBLE_EQ(found->series[1].value, 2.0);
  EXPECT_FALSE(w.find_cached_evaluation("k2", false).has_value());
  // The same key again is counted, not stored twice.
  EXPECT_EQ(w.add_cached_evaluation(e), id);
  EXPECT_EQ(count(ReadOnlyDatabase(t.path),
                  "SELECT computations FROM evaluation_cache WHERE id = " + std::to_string(id)),
            2);
}

// Two connections creating one new file at the same instant: exactly one is its creator (O_EXCL),
// and neither fails on the other's lock (journal_mode=WAL is retried on SQLITE_BUSY). With the
// creator decided by "the file did not exist when I looked", both could believe they created it,
// and the one that then failed removed the other's database (docs/database.md, "Concurrent writers").
TEST(Database, OfTwoConnectionsCreatingAFileAtOnceExactlyOneCreatedIt) {
  TempDb t;
  for (int round = 0; round < 200; ++round) {
    for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(t.path + s);
    std::atomic<int> ready{0};
    bool created[2] = {false, false};
    std::string error[2];
    auto open = [&](int i) {
      ready.fetch_add(1);
      while (ready.load() < 2) {
      }
      try {
        Connection c(t.path);
        created[i] = c.created();
      } catch (const DbError& e) {
        error[i] = e.what();
      }
    };
    std::thread a(open, 0), b(open, 1);
    a.join();
    b.join();
    ASSERT_EQ(error[0] + error[1], "") << "round " << round;
    ASSERT_EQ(int(created[0]) + int(created[1]), 1) << "round " << round;
  }
}

// A connection that created the file may remove it after a failure only while nothing is in it:
// once another process has written its tables, the file is that process's database.
TEST(Database, ACreatorDoesNotRemoveAFileAnotherHasWrittenTo) {
  TempDb t;
  Connection creator(t.path);
  ASSERT_TRUE(creator.created());
  EXPECT_TRUE(creator.removable_after_failure(SQLITE_FULL, t.path));
  EXPECT_FALSE(creator.removable_after_failure(SQLITE_BUSY, t.path));
  { Writer w(t.path); }  // another writer migrates the file
  EXPECT_FALSE(creator.removable_after_failure(SQLITE_FULL, t.path));
  Connection second(t.path);
  EXPECT_FALSE(second.created());
  EXPECT_FALSE(second.removable_after_failure(SQLITE_FULL, t.path));
}

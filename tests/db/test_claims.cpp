// Several writers on one database (docs/database.md#several-processes-on-one-study): runs are claimed
// atomically, a live holder's runs are left to it, a dead holder's (its process gone, or its heartbeat older
// than its lease) are taken over, and a writer never writes rows of a run it no longer holds. Also the
// multi-row inserts the writer uses, and the study-file check of merges.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "db/bulk_insert.hpp"
#include "db/database.hpp"
#include "db/merge.hpp"
#include "db/query.hpp"
#include "db/writer.hpp"

using namespace beamride::db;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path dir = fs::temp_directory_path() /
                 ("beamride-claims-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  TempDir() { fs::create_directories(dir); }
  ~TempDir() { fs::remove_all(dir); }
  std::string db(const std::string& name) const { return (dir / name).string(); }
  static inline int counter = 0;
};

std::int64_t count(const std::string& path, const std::string& sql) {
  return std::get<std::int64_t>(ReadOnlyDatabase(path).query(sql).rows.at(0).at(0));
}

StudyRecord study(const std::string& hash = "abc") {
  return {"s", "scaling_theory", "", "s.json", hash, "{}", 4};
}

std::vector<RunRecord> runs(int first, int n) {
  std::vector<RunRecord> out;
  for (int i = first; i < first + n; ++i)
    out.push_back(
        {"k" + std::to_string(i), i, "", 1, "{}", {{"mass_kg", true, 1.0 * i, std::nullopt}}, "abc", "w"});
  return out;
}

std::vector<RunState> unseen(std::size_t n) {
  return std::vector<RunState>(n);
}

std::size_t outcomes(const std::vector<Claim>& claims, ClaimOutcome o) {
  std::size_t n = 0;
  for (const auto& c : claims) n += c.outcome == o;
  return n;
}

}  // namespace

TEST(Claims, TwoWritersShareAStudyWithoutOverlap) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer a(path), b(path);
  EXPECT_NE(a.holder_id(), b.holder_id());
  const auto sa = a.open_study(study(), false);
  const auto sb = b.open_study(study(), false);
  ASSERT_EQ(sa, sb);
  const auto ca = a.claim_runs(sa, runs(0, 10), unseen(10));
  const auto cb = b.claim_runs(sb, runs(0, 20), unseen(20));
  EXPECT_EQ(outcomes(ca, ClaimOutcome::claimed), 10u);
  EXPECT_EQ(outcomes(cb, ClaimOutcome::claimed), 10u);  // 10..19
  EXPECT_EQ(outcomes(cb, ClaimOutcome::held), 10u);     // 0..9 are a's
  for (int i = 0; i < 10; ++i) EXPECT_EQ(cb[static_cast<std::size_t>(i)].outcome, ClaimOutcome::held);
  // a finishes its runs; b looks again: they are done.
  for (const auto& c : ca) a.finish_run(c.run_id, "complete", "", 0, {{"m", 1.0, std::nullopt}});
  a.flush();
  const auto again = b.claim_runs(sb, runs(0, 10), unseen(10));
  EXPECT_EQ(outcomes(again, ClaimOutcome::complete), 10u);
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs"), 20);
  EXPECT_EQ(count(path, "SELECT count(DISTINCT run_key) FROM runs"), 20);
  EXPECT_EQ(count(path, "SELECT n FROM metric_stats WHERE name = 'm'"), 10);
}

TEST(Claims, AFailedRunIsRetriedOncePerSession) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer a(path), b(path);
  const auto sid = a.open_study(study(), false);
  // An earlier attempt failed; both sessions saw it failed.
  const auto first = a.claim_runs(sid, runs(0, 1), unseen(1)).at(0);
  a.finish_run(first.run_id, "failed", "boom", 0, {});
  a.flush();
  const auto seen = a.run_states(sid).at("k0");
  EXPECT_EQ(seen.status, "failed");
  // a retries it, and it fails again: b, whose session saw the first failure, leaves it.
  const auto retry = a.claim_runs(sid, runs(0, 1), {seen}).at(0);
  ASSERT_EQ(retry.outcome, ClaimOutcome::claimed);
  a.finish_run(retry.run_id, "failed", "boom again", 0, {});
  a.flush();
  EXPECT_EQ(b.claim_runs(sid, runs(0, 1), {seen}).at(0).outcome, ClaimOutcome::done);
  EXPECT_EQ(count(path, "SELECT attempts FROM runs WHERE run_key = 'k0'"), 2);
}

TEST(Claims, ADeadHoldersRunsAreTakenOver) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer b(path);
  std::int64_t sid = 0, dead_run = 0;
  {
    Writer a(path);
    sid = a.open_study(study(), false);
    dead_run = a.claim_runs(sid, runs(0, 1), unseen(1)).at(0).run_id;
    EvaluationRow e;
    e.x = {1, 2};
    a.add_evaluations(dead_run, {e});
    a.flush();
  }  // a's process is gone (its holder row with it); its run stays 'running'
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs WHERE status = 'running'"), 1);
  const auto c = b.claim_runs(sid, runs(0, 1), unseen(1)).at(0);
  ASSERT_EQ(c.outcome, ClaimOutcome::claimed);
  b.flush();
  EXPECT_EQ(count(path, "SELECT count(*) FROM evaluations"), 0);  // the partial rows went with it
  EXPECT_EQ(count(path, "SELECT attempts FROM runs"), 2);
}

TEST(Claims, AHeartbeatTellsALiveRemoteHolderFromADeadOne) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer b(path);
  const auto sid = b.open_study(study(), false);
  {
    Connection c(path);
    // Holders on another machine: one beating, one silent for longer than its lease.
    c.exec(
        "INSERT INTO holders (id, host, pid, started_at, heartbeat_at, lease_s) VALUES (1000, 'elsewhere', "
        "1, "
        "'2026-01-01T00:00:00Z', " +
        std::to_string(unix_time_s()) +
        ", 60), (1001, 'elsewhere', 2, "
        "'2026-01-01T00:00:00Z', " +
        std::to_string(unix_time_s() - 61) + ", 60)");
    c.exec(
        "INSERT INTO runs (study_id, run_key, run_index, variant, seed, params, status, tool_version, "
        "git_commit, "
        "study_sha256, host, started_at, holder) VALUES (" +
        std::to_string(sid) +
        ", 'k0', 0, '', 1, '{}', 'running', 'v', 'c', 'abc', 'elsewhere', 'now', 1000), (" +
        std::to_string(sid) +
        ", 'k1', 1, '', 1, '{}', 'running', 'v', 'c', 'abc', 'elsewhere', 'now', 1001)");
  }
  const auto claims = b.claim_runs(sid, runs(0, 2), unseen(2));
  EXPECT_EQ(claims[0].outcome, ClaimOutcome::held);
  EXPECT_EQ(claims[1].outcome, ClaimOutcome::claimed);
}

TEST(Claims, AWriterNeverWritesARunItNoLongerHolds) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer a(path);
  const auto sid = a.open_study(study(), false);
  const auto run = a.claim_runs(sid, runs(0, 1), unseen(1)).at(0).run_id;
  a.flush();
  {
    // Another process found a stalled past its lease and took the run over.
    Connection c(path);
    c.exec("UPDATE runs SET holder = 999999 WHERE id = " + std::to_string(run));
  }
  EvaluationRow e;
  e.x = {1, 2};
  a.add_evaluations(run, {e});
  a.finish_run(run, "complete", "", 0, {{"m", 1.0, std::nullopt}});
  a.flush();
  EXPECT_EQ(a.lost_runs(), 1u);
  EXPECT_EQ(count(path, "SELECT count(*) FROM evaluations"), 0);
  EXPECT_EQ(count(path, "SELECT count(*) FROM metrics"), 0);
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs WHERE status = 'running'"), 1);
}

TEST(Claims, FreshIsRefusedWhileAnotherProcessRunsTheStudy) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer a(path), b(path);
  const auto sid = a.open_study(study(), false);
  a.claim_runs(sid, runs(0, 2), unseen(2));
  EXPECT_THROW(b.open_study(study(), true), DbError);
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs"), 2);
  // The refused call failed alone: b still works.
  EXPECT_EQ(b.run_states(sid).size(), 2u);
}

// One study name, one definition: a second writer opening another definition is refused in the same
// transaction that would register it, whatever the file hash; fresh replaces it and deletes the runs.
TEST(Claims, AStudyNameHoldsOneDefinition) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer a(path), b(path);
  const auto sid = a.open_study(study("aaa"), false);
  const auto c = a.claim_runs(sid, runs(0, 2), unseen(2));
  StudyRecord other = study("bbb");
  other.definition = R"({"mass_kg":2})";
  EXPECT_THROW(b.open_study(other, false), StudyConflict);
  EXPECT_EQ(count(path, "SELECT count(*) FROM studies WHERE file_sha256 = 'aaa' AND definition = '{}'"), 1);
  EXPECT_EQ(b.open_study(study("ccc"), false), sid);  // the same definition, another file hash: resumes
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs"), 2);
  for (const auto& claim : c) a.finish_run(claim.run_id, "complete", "", 0, {});
  a.flush();
  EXPECT_EQ(b.open_study(other, true), sid);
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs"), 0);
  EXPECT_EQ(count(path, "SELECT count(*) FROM studies WHERE definition = '{\"mass_kg\":2}'"), 1);
}

// A definition that differs only in its prose (the study's and its variants' descriptions) is the
// same study: the runs resume and the new description is recorded; any other field still conflicts.
TEST(Claims, AnEditedDescriptionResumesTheStudy) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer a(path);
  StudyRecord first = study("aaa");
  first.definition = R"({"kind":"k","description":"old","variants":[{"name":"v","description":"x","m":1}]})";
  const auto sid = a.open_study(first, false);
  const auto c = a.claim_runs(sid, runs(0, 2), unseen(2));
  for (const auto& claim : c) a.finish_run(claim.run_id, "complete", "", 0, {});
  a.flush();
  StudyRecord edited = study("bbb");
  edited.description = "new";
  edited.definition = R"({"kind":"k","description":"new","variants":[{"name":"v","description":"y","m":1}]})";
  EXPECT_EQ(a.open_study(edited, false), sid);
  a.flush();
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs WHERE status = 'complete'"), 2);
  EXPECT_EQ(count(path, "SELECT count(*) FROM studies WHERE description = 'new' AND file_sha256 = 'bbb'"), 1);
  StudyRecord changed = edited;
  changed.definition =
      R"({"kind":"k","description":"new","variants":[{"name":"v","description":"y","m":2}]})";
  EXPECT_THROW(a.open_study(changed, false), StudyConflict);
  StudyRecord renamed = edited;  // a variant's name is not prose: it names the runs
  renamed.definition =
      R"({"kind":"k","description":"new","variants":[{"name":"w","description":"y","m":1}]})";
  EXPECT_THROW(a.open_study(renamed, false), StudyConflict);
}

// fresh with the keys of a shard deletes only those runs (the definition unchanged).
TEST(Claims, FreshOfAShardDeletesOnlyItsRuns) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer w(path);
  const auto sid = w.open_study(study(), false);
  const auto c = w.claim_runs(sid, runs(0, 4), unseen(4));
  for (const auto& claim : c) w.finish_run(claim.run_id, "complete", "", 0, {{"m", 1.0, std::nullopt}});
  w.flush();
  const std::set<std::string> shard{"k1", "k3"};
  w.open_study(study(), true, &shard);
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs WHERE run_key IN ('k0', 'k2')"), 2);
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs"), 2);
  EXPECT_EQ(count(path, "SELECT n FROM metric_stats WHERE name = 'm'"), 2);
}

TEST(Claims, TheLastProcessToFinishClosesTheStudy) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer a(path), b(path);
  const auto sid = a.open_study(study(), false);
  b.open_study(study(), false);
  const auto ca = a.claim_runs(sid, runs(0, 1), unseen(1));
  const auto cb = b.claim_runs(sid, runs(1, 1), unseen(1));
  a.finish_run(ca[0].run_id, "complete", "", 0, {});
  a.finish_study(sid, "complete", "", 1);
  a.flush();
  EXPECT_EQ(count(path, "SELECT status = 'running' FROM studies"), 1);  // b still holds a run
  b.finish_run(cb[0].run_id, "failed", "boom", 0, {});
  b.finish_study(sid, "complete", "", 1);  // b's own runs look fine, but a run of the study failed
  b.flush();
  EXPECT_EQ(count(path, "SELECT status = 'failed' FROM studies"), 1);
}

TEST(Claims, ReleasedRunsAreInterrupted) {
  TempDir t;
  const std::string path = t.db("r.db");
  Writer a(path);
  const auto sid = a.open_study(study(), false);
  const auto c = a.claim_runs(sid, runs(0, 3), unseen(3));
  a.release_runs({c[1].run_id, c[2].run_id}, "interrupted before it started");
  a.flush();
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs WHERE status = 'interrupted'"), 2);
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs WHERE status = 'running'"), 1);
}

TEST(BulkInsert, FullAndPartialStatementsWriteEveryRow) {
  TempDir t;
  const std::string path = t.db("b.db");
  Connection c(path);
  c.exec("CREATE TABLE t (i INTEGER PRIMARY KEY, x REAL, s TEXT)");
  {
    BulkInsert b(c, "INSERT INTO t (i, x, s)", 3, 64);
    c.exec("BEGIN");
    const std::string text = "row";
    for (int i = 0; i < 1000; ++i) {
      b.add(static_cast<std::int64_t>(i)).add(i == 7 ? std::nan("") : 0.5 * i).add(std::string_view(text));
      b.end_row();
    }
    b.flush();
    c.exec("COMMIT");
    EXPECT_EQ(b.rows_written(), 1000u);
  }
  auto n = [&](const char* sql) {
    Statement s(c.handle(), sql);
    s.step();
    return s.column_int(0);
  };
  EXPECT_EQ(n("SELECT count(*) FROM t"), 1000);
  EXPECT_EQ(n("SELECT count(*) FROM t WHERE x IS NULL"), 1);  // NaN stored as NULL
  EXPECT_EQ(n("SELECT count(*) FROM t WHERE x = 0.5 * i AND s = 'row'"), 999);
}

TEST(BulkInsert, AConstraintViolationThrows) {
  TempDir t;
  Connection c(t.db("b.db"));
  c.exec("CREATE TABLE t (i INTEGER PRIMARY KEY)");
  BulkInsert b(c, "INSERT INTO t (i)", 1, 8);
  b.add(std::int64_t{1}).end_row();
  b.add(std::int64_t{1}).end_row();
  EXPECT_THROW(b.flush(), DbError);
}

TEST(Merge, RefusesDatabasesOfAnotherStudyFileAndWritesNothing) {
  TempDir t;
  for (const auto& [name, hash] : {std::pair{"a.db", "aaa"}, std::pair{"b.db", "bbb"}}) {
    Writer w(t.db(name));
    const auto sid = w.open_study(study(hash), false);
    const auto c = w.claim_runs(sid, runs(0, 1), unseen(1));
    w.finish_run(c[0].run_id, "complete", "", 0, {});
  }
  EXPECT_THROW(merge_databases(t.db("out.db"), {t.db("a.db"), t.db("b.db")}), MergeRefused);
  EXPECT_FALSE(fs::exists(t.db("out.db")));
}

TEST(Merge, KeepsTheMostCompleteRunOfEachKeyAndIsIdempotent) {
  TempDir t;
  // a: k0 complete, k1 running (killed); b: k1 complete, k0 failed, k2 interrupted.
  {
    Writer w(t.db("a.db"));
    const auto sid = w.open_study(study(), false);
    const auto c = w.claim_runs(sid, runs(0, 2), unseen(2));
    w.finish_run(c[0].run_id, "complete", "", 0, {{"m", 1.0, std::nullopt}});
    w.flush();
    Connection raw(t.db("a.db"));
    raw.exec("UPDATE runs SET holder = NULL");  // as if the process had been killed
  }
  {
    Writer w(t.db("b.db"));
    const auto sid = w.open_study(study(), false);
    const auto c = w.claim_runs(sid, runs(0, 3), unseen(3));
    w.finish_run(c[0].run_id, "failed", "boom", 0, {});
    EvaluationRow e;
    e.x = {1, 2, 3, 4, 5, 6};
    e.extras = {{"g0", 0.5}};
    w.add_evaluations(c[1].run_id, {e});
    w.finish_run(c[1].run_id, "complete", "", 0, {{"m", 2.0, std::nullopt}});
    w.finish_run(c[2].run_id, "interrupted", "stopped", 0, {});
  }
  const auto s = merge_databases(t.db("out.db"), {t.db("a.db"), t.db("b.db")});
  EXPECT_EQ(s.total, 3u);
  EXPECT_EQ(s.complete, 2u);
  const std::string out = t.db("out.db");
  EXPECT_EQ(count(out, "SELECT count(*) FROM runs WHERE run_key = 'k0' AND status = 'complete'"), 1);
  EXPECT_EQ(count(out, "SELECT count(*) FROM runs WHERE run_key = 'k1' AND status = 'complete'"), 1);
  EXPECT_EQ(count(out, "SELECT count(*) FROM runs WHERE run_key = 'k2' AND status = 'interrupted'"), 1);
  EXPECT_EQ(count(out, "SELECT count(*) FROM evaluation_x"), 6);
  EXPECT_EQ(count(out, "SELECT count(*) FROM evaluation_extras"), 1);
  EXPECT_EQ(count(out, "SELECT count(*) FROM metrics"), 2);
  EXPECT_EQ(count(out, "SELECT count(*) FROM runs WHERE holder IS NOT NULL"), 0);
  EXPECT_EQ(count(out, "SELECT status = 'interrupted' FROM studies"), 1);   // 2 of 4 runs complete
  EXPECT_EQ(count(out, "SELECT n FROM metric_stats WHERE name = 'm'"), 2);  // a's k0 and b's k1
  EXPECT_EQ(count(out, "SELECT sum = 3 AND min = 1 AND max = 2 FROM metric_stats WHERE name = 'm'"), 1);
  const auto dump = [&] {
    return ReadOnlyDatabase(out)
        .query(
            "SELECT r.id, r.run_key, r.status, m.name, m.value FROM runs r LEFT JOIN metrics m ON m.run_id = "
            "r.id "
            "ORDER BY r.id, m.name")
        .rows;
  };
  const auto before = dump();
  const auto again = merge_databases(out, {t.db("a.db"), t.db("b.db")});
  EXPECT_EQ(again.runs_added + again.runs_replaced, 0u);
  EXPECT_EQ(dump(), before);
  EXPECT_THROW(merge_databases(out, {out}), MergeRefused);
}

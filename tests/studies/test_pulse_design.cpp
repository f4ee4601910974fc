// Study kind pulse_design through build/beamride (docs/pulse_design.md): the evaluation cache computes a
// point once (within a run, in a rerun) and misses on a changed resolution; a study killed in the middle of
// an optimisation resumes by replaying its recorded evaluations and ends where an uninterrupted run ends,
// with no point computed twice (GA, NLopt BOBYQA and DIRECT-L, Ipopt); invalid geometry is a failed
// evaluation with its reason while the optimizer goes on; parallel evaluations give the serial history. The
// pulses are tiny (6 cells per radius, axisymmetric, 8 t*: about 0.1 s each): the properties tested do not
// depend on the resolution.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>

#include "tests/support/cli_helpers.hpp"

namespace beamride::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

double metric(const fs::path& db, const std::string& name) {
  return std::stod(
      sql_text(db, "SELECT value FROM metrics m JOIN runs r ON r.id = m.run_id WHERE m.name = '" + name +
                       "' AND r.status = 'complete'"));
}

// Every evaluation of the study's runs, exactly: seq, x, f, status, in order.
std::string history(const fs::path& db) {
  return sql_text(
      db,
      "SELECT group_concat(line, ';') FROM (SELECT e.seq || ':' || "
      "(SELECT group_concat(printf('%.17g', value), ',') FROM (SELECT value FROM evaluation_x x WHERE "
      "x.run_id = e.run_id AND x.seq = e.seq ORDER BY i)) || '=' || ifnull(printf('%.17g', e.f), 'null') "
      "|| e.status AS line FROM evaluations e ORDER BY e.run_id, e.seq)");
}

json tiny_pulse() {
  return {{"vehicle", "type200"}, {"resolution", 6}, {"mode", "axisymmetric"},
          {"max_tstar", 8},       {"rings", 12},     {"azimuths", 16}};
}

json study(const std::string& name, const json& optimizer, const json& design) {
  return {{"name", name},           {"kind", "pulse_design"},
          {"description", "test"},  {"pulse", tiny_pulse()},
          {"design", design},       {"objective", {{"quantity", "dU_x_mps"}, {"goal", "maximize"}}},
          {"optimizer", optimizer}, {"seeds", {1}}};
}

const json kLength = json::array({{{"name", "shroud_length_m"}, {"lower", 0.012}, {"upper", 0.03}}});

CommandResult run(const fs::path& dir, const std::string& file, const std::string& db,
                  std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"run", file, "--db", db, "--progress", "none"};
  if (std::find(extra.begin(), extra.end(), "--cores") == extra.end())
    extra.insert(extra.end(), {"--cores", "1"});
  args.insert(args.end(), extra.begin(), extra.end());
  return run_beamride(args, dir);
}

TEST(PulseDesign, TheSamePointIsComputedOnceAndAChangedResolutionMisses) {
  TempDir d;
  write_file(
      d.path / "s.json",
      study("cache", {{"kind", "nlopt"}, {"algorithm", "LN_BOBYQA"}, {"max_evals", 5}}, kLength).dump());
  ASSERT_EQ(run(d.path, "s.json", "r.db").status, 0);
  const fs::path db = d.path / "r.db";
  // The reference design, then 5 evaluations of which the first (the start) is the reference again.
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM evaluations"), 5);
  EXPECT_EQ(metric(db, "computed_evaluations"), 5);
  EXPECT_EQ(metric(db, "cache_hits"), 1);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM evaluation_cache"), 5);
  EXPECT_EQ(sql_int(db, "SELECT max(computations) FROM evaluation_cache"), 1);
  EXPECT_EQ(sql_text(db, "SELECT value FROM evaluation_extras WHERE seq = 0 AND name = 'cache_hit'"), "1.0");
  EXPECT_EQ(sql_int(db, "SELECT sum(value) FROM evaluation_extras WHERE name = 'cache_hit'"), 1);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM evaluation_extras WHERE name = 'cache_entry'"), 5);
  const std::string first = history(db);

  // Rerun from scratch (--fresh deletes the runs, not the cache): nothing computed, same history.
  ASSERT_EQ(run(d.path, "s.json", "r.db", {"--fresh"}).status, 0);
  EXPECT_EQ(metric(db, "computed_evaluations"), 0);
  EXPECT_EQ(metric(db, "cache_hits"), 6);
  EXPECT_EQ(sql_int(db, "SELECT sum(value) FROM evaluation_extras WHERE name = 'cache_hit'"), 5);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM evaluation_cache"), 5);
  EXPECT_EQ(history(db), first);

  // The report section: the problem, the optimizer's table with its cache use, best against reference.
  const CommandResult rep =
      run_beamride({"report", "cache", "--db", "r.db", "--format", "md", "-o", "r.md"}, d.path);
  ASSERT_EQ(rep.status, 0) << rep.err;
  // The Markdown report escapes Markdown syntax (dU\_x\_mps); the test reads the text it renders.
  std::string md = read_file(d.path / "r.md");
  md.erase(std::remove(md.begin(), md.end(), '\\'), md.end());
  EXPECT_NE(md.find("cache: design with the coupled pulse as the objective"), std::string::npos);
  EXPECT_NE(md.find("Maximise dU_x_mps of the coupled pulse over shroud_length_m in [0.012, 0.03]"),
            std::string::npos);
  EXPECT_NE(md.find("| nlopt:LN_BOBYQA |"), std::string::npos);
  EXPECT_NE(md.find("| reference | 0.021 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Objective against evaluation"), std::string::npos);

  // Another resolution is another model: every point computed again.
  json other = study("cache-res", {{"kind", "nlopt"}, {"algorithm", "LN_BOBYQA"}, {"max_evals", 5}}, kLength);
  other["pulse"]["resolution"] = 5;
  write_file(d.path / "t.json", other.dump());
  ASSERT_EQ(run(d.path, "t.json", "r.db").status, 0);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM evaluation_cache"), 10);
  EXPECT_EQ(sql_int(db, "SELECT max(computations) FROM evaluation_cache"), 1);
}

// Starts beamride, kills it (SIGKILL) once `entries` evaluations are in the cache.
long long run_and_kill(const fs::path& dir, const std::string& file, const std::string& db,
                       long long entries) {
  const pid_t pid =
      spawn_beamride({"run", file, "--db", db, "--progress", "none", "--cores", "1"}, dir, ".killed");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  long long n = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    try {
      n = sql_int(dir / db, "SELECT count(*) FROM evaluation_cache");
    } catch (const std::exception&) {
      n = 0;  // not created yet
    }
    if (n >= entries) break;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return -1;  // ended before the kill
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  wait_for_exit(pid);
  return sql_int(dir / db, "SELECT count(*) FROM evaluation_cache");
}

void expect_resume_equals_uninterrupted(const json& optimizer) {
  SCOPED_TRACE(optimizer.dump());
  TempDir d;
  write_file(d.path / "s.json", study("resume", optimizer, kLength).dump());
  ASSERT_EQ(run(d.path, "s.json", "whole.db").status, 0);
  const fs::path whole = d.path / "whole.db", resumed = d.path / "resumed.db";
  const long long total = sql_int(whole, "SELECT count(*) FROM evaluation_cache");
  ASSERT_GE(total, 6);

  const long long at_kill = run_and_kill(d.path, "s.json", "resumed.db", 3);
  ASSERT_GE(at_kill, 3) << "the run ended before it was killed";
  ASSERT_LT(at_kill, total) << "killed too late to test anything";
  EXPECT_EQ(sql_int(resumed, "SELECT count(*) FROM runs WHERE status = 'complete'"), 0);
  ASSERT_EQ(run(d.path, "s.json", "resumed.db").status, 0);

  EXPECT_EQ(history(resumed), history(whole));  // the same evaluations, bit for bit
  EXPECT_EQ(sql_text(resumed,
                     "SELECT group_concat(name || '=' || printf('%.17g', value)) FROM metrics WHERE name "
                     "LIKE 'best%'"),
            sql_text(whole,
                     "SELECT group_concat(name || '=' || printf('%.17g', value)) FROM metrics WHERE name "
                     "LIKE 'best%'"));
  // No point computed twice: the killed attempt's entries replayed, only the others computed.
  EXPECT_EQ(sql_int(resumed, "SELECT count(*) FROM evaluation_cache"), total);
  EXPECT_EQ(sql_int(resumed, "SELECT max(computations) FROM evaluation_cache"), 1);
  EXPECT_EQ(metric(resumed, "computed_evaluations"), static_cast<double>(total - at_kill));
  EXPECT_GE(metric(resumed, "replayed_evaluations"), static_cast<double>(at_kill));
  EXPECT_GE(sql_int(resumed, "SELECT count(*) FROM evaluation_extras WHERE name = 'replayed' AND value = 1"),
            at_kill - 1);  // the reference design is replayed before the optimizer's first evaluation
}

TEST(PulseDesign, KilledGaResumesToTheUninterruptedResult) {
  expect_resume_equals_uninterrupted(
      {{"kind", "ga"}, {"population", 4}, {"children", 2}, {"generations", 3}});
}

TEST(PulseDesign, KilledNloptLocalResumesToTheUninterruptedResult) {
  expect_resume_equals_uninterrupted({{"kind", "nlopt"}, {"algorithm", "LN_BOBYQA"}, {"max_evals", 8}});
}

TEST(PulseDesign, KilledNloptGlobalResumesToTheUninterruptedResult) {
  expect_resume_equals_uninterrupted({{"kind", "nlopt"}, {"algorithm", "GN_DIRECT_L"}, {"max_evals", 8}});
}

TEST(PulseDesign, KilledIpoptResumesToTheUninterruptedResult) {
  expect_resume_equals_uninterrupted({{"kind", "ipopt"}, {"max_iter", 2}, {"max_evals", 10}});
}

// The shroud (0.021 m long) must enclose the focal ring at station 0: a centre beyond ±0.0105 m is
// an invalid design. The GA samples both sides; the failures are recorded with their reason, cached
// as failed, and the optimisation completes with a valid best design.
TEST(PulseDesign, InvalidGeometryIsAFailedEvaluationWithItsReason) {
  TempDir d;
  const json centre = json::array({{{"name", "shroud_centre_station_m"}, {"lower", -0.03}, {"upper", 0.03}}});
  write_file(
      d.path / "s.json",
      study("invalid", {{"kind", "ga"}, {"population", 6}, {"children", 2}, {"generations", 2}}, centre)
          .dump());
  ASSERT_EQ(run(d.path, "s.json", "r.db").status, 0);
  const fs::path db = d.path / "r.db";
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 1);
  const long long failed = sql_int(db, "SELECT count(*) FROM evaluations WHERE status = 'failed'");
  EXPECT_GE(failed, 1);
  EXPECT_EQ(sql_int(db,
                    "SELECT count(*) FROM evaluations WHERE status = 'failed' AND message LIKE '%misses the "
                    "focal ring at station 0%'"),
            failed);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM evaluations"), 10);  // 6 + 2 x 2: it went on
  EXPECT_EQ(metric(db, "failed_evaluations"), static_cast<double>(failed));
  EXPECT_GE(
      sql_int(db,
              "SELECT count(*) FROM evaluation_cache WHERE status = 'failed' AND message LIKE '%misses%'"),
      1);
  const double best = metric(db, "best.shroud_centre_station_m");
  EXPECT_LT(std::abs(best), 0.0105);
  EXPECT_EQ(metric(db, "feasible"), 1);
}

// The GA's population and children on 2 cores (2 pulses at once, 1 flow-solver thread each) give
// the history of 1 core, bit for bit.
TEST(PulseDesign, ParallelEvaluationsGiveTheSerialHistory) {
  TempDir d;
  write_file(
      d.path / "s.json",
      study("parallel", {{"kind", "ga"}, {"population", 4}, {"children", 2}, {"generations", 2}}, kLength)
          .dump());
  ASSERT_EQ(run(d.path, "s.json", "serial.db").status, 0);
  ASSERT_EQ(run(d.path, "s.json", "parallel.db", {"--cores", "2"}).status, 0);
  EXPECT_EQ(sql_int(d.path / "parallel.db", "SELECT count(*) FROM evaluations"), 8);
  EXPECT_EQ(history(d.path / "parallel.db"), history(d.path / "serial.db"));
  // The pool split the cores: the reference design alone on 2 flow-solver threads, the batches'
  // pulses 2 at once on 1 each (the solver's result does not depend on its thread count).
  EXPECT_EQ(sql_int(d.path / "parallel.db",
                    "SELECT count(*) FROM evaluation_cache_values WHERE name = 'threads' "
                    "AND value = 2"),
            1);
  EXPECT_EQ(
      sql_int(d.path / "serial.db", "SELECT max(value) FROM evaluation_cache_values WHERE name = 'threads'"),
      1);
}

TEST(PulseDesign, BadDesignsAreRefusedNamingTheField) {
  TempDir d;
  json s = study("bad", {{"kind", "ga"}},
                 json::array({{{"name", "shroud_length_m"}, {"lower", 0.03}, {"upper", 0.01}}}));
  write_file(d.path / "s.json", s.dump());
  CommandResult r = run(d.path, "s.json", "r.db");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/design/0/upper"), std::string::npos) << r.err;
  s = study("bad", {{"kind", "ga"}}, kLength);
  s["objective"]["quantity"] = "no_such_result";
  write_file(d.path / "s.json", s.dump());
  r = run(d.path, "s.json", "r.db");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/objective/quantity"), std::string::npos) << r.err;
  s = study("bad", {{"kind", "dlib"}}, kLength);  // dlib without a budget
  write_file(d.path / "s.json", s.dump());
  r = run(d.path, "s.json", "r.db");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/optimizer"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.path / "r.db"));
}

// Bounds whose width overflows a double make every point the optimizer proposes NaN.
TEST(PulseDesign, BoundsOfNoFiniteWidthAreRefused) {
  TempDir d;
  write_file(d.path / "s.json",
             study("huge", {{"kind", "nlopt"}, {"algorithm", "LN_BOBYQA"}, {"max_evals", 3}},
                   json::array({{{"name", "offset_y_m"}, {"lower", -1e308}, {"upper", 1e308}}}))
                 .dump());
  const CommandResult r = run(d.path, "s.json", "r.db");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("/design/0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("finite"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.path / "r.db"));
}

// With "cache": false every point is computed, but a run that did not complete (killed, here marked
// so) replays the evaluations it recorded itself when it runs again, as with the cache.
TEST(PulseDesign, WithoutTheCacheAResumedRunReplaysItsOwnEvaluations) {
  TempDir d;
  json s = study("nocache", {{"kind", "nlopt"}, {"algorithm", "LN_BOBYQA"}, {"max_evals", 3}}, kLength);
  s["cache"] = false;
  write_file(d.path / "s.json", s.dump());
  ASSERT_EQ(run(d.path, "s.json", "r.db").status, 0);
  const fs::path db = d.path / "r.db";
  const double computed = metric(db, "computed_evaluations");
  ASSERT_GE(computed, 2);
  const std::string first = history(db);
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(h, "UPDATE runs SET status = 'interrupted'", nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(h);
  }
  ASSERT_EQ(run(d.path, "s.json", "r.db").status, 0);
  EXPECT_EQ(metric(db, "computed_evaluations"), 0);
  EXPECT_EQ(metric(db, "replayed_evaluations"), computed);
  EXPECT_EQ(history(db), first);
  EXPECT_EQ(sql_int(db, "SELECT max(computations) FROM evaluation_cache"), 1);
}

// A cache entry without the objective's value (a damaged file) fails the run with a message that
// names the value, not the container's ("map::at").
TEST(PulseDesign, ACacheEntryMissingAValueIsNamed) {
  TempDir d;
  write_file(
      d.path / "s.json",
      study("damaged", {{"kind", "nlopt"}, {"algorithm", "LN_BOBYQA"}, {"max_evals", 2}}, kLength).dump());
  ASSERT_EQ(run(d.path, "s.json", "r.db").status, 0);
  const fs::path db = d.path / "r.db";
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(h, "DELETE FROM evaluation_cache_values WHERE name = 'dU_x_mps'", nullptr, nullptr,
                           nullptr),
              SQLITE_OK);
    sqlite3_close(h);
  }
  const CommandResult r = run(d.path, "s.json", "r.db", {"--fresh"});
  EXPECT_EQ(r.status, 1) << r.err;
  const std::string error = sql_text(db, "SELECT error FROM runs");
  EXPECT_NE(error.find("no value 'dU_x_mps'"), std::string::npos) << error;
  EXPECT_EQ(error.find("map::at"), std::string::npos) << error;
}

}  // namespace
}  // namespace beamride::testing

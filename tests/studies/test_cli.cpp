// End-to-end tests of the beamride command line: run, resume, kill, bad input, queries (reports:
// tests/reports/test_report_cli.cpp).
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <thread>

#include "tests/support/cli_helpers.hpp"

using beamride::testing::expect_consistent;
using beamride::testing::many_masses_study;
using beamride::testing::read_file;
using beamride::testing::run_beamride;
using beamride::testing::spawn_beamride;
using beamride::testing::sql_int;
using beamride::testing::sql_rows;
using beamride::testing::TempDir;
using beamride::testing::wait_for_complete_runs;
using beamride::testing::write_file;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kQuickstart = BEAMRIDE_SOURCE_DIR "/studies/examples/quickstart.json";

}  // namespace

// Commands run at once in one directory (the CLI tests share the source tree as theirs) each read
// their own output: the capture files are the call's, not the directory's. They were dir/.stdout
// and dir/.stderr, and two tests validating in the source tree at once read each other's messages
// (FlightStudy.BadSpinDecayWavelengthAndAltitudeTableExitWithStatusTwo failed so in a full run).
TEST(Cli, CommandsRunAtOnceInOneDirectoryReadTheirOwnOutput) {
  const TempDir t;
  for (const char* name : {"a", "b"})
    write_file(t.path / (std::string(name) + ".json"),
               std::string(R"({"name": ")") + name + R"(", "kind": "nope"})");
  std::atomic<int> mixed{0};
  auto validate = [&](const std::string& name) {
    for (int i = 0; i < 25; ++i) {
      const auto r = run_beamride({"validate", name + ".json"}, t.path);
      if (r.status != 2 || r.err.find(name + ".json") == std::string::npos) ++mixed;
    }
  };
  std::thread a(validate, "a"), b(validate, "b");
  a.join();
  b.join();
  EXPECT_EQ(mixed.load(), 0);
}

// `metrics --describe KIND` lists what the kind declares; every metric a run records is in it.
TEST(Cli, MetricsDescribeListsTheKindsDeclaredMetrics) {
  TempDir t;
  auto r = run_beamride({"metrics", "--describe", "scaling_theory", "--format", "json"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json declared = json::parse(r.out);
  ASSERT_FALSE(declared.empty());
  EXPECT_EQ(declared[0].at("name"), "mass_kg");
  EXPECT_EQ(declared[0].at("type"), "number");
  EXPECT_EQ(declared[0].at("unit"), "kg");
  std::set<std::string> names;
  for (const auto& d : declared) names.insert(d.at("name").get<std::string>());
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  for (const std::string& m : sql_rows(t.path / "r.db", "SELECT DISTINCT name FROM metrics"))
    EXPECT_TRUE(names.count(m) || (m[0] == 'I' && names.count("I{xx|yy|zz}_kgm2"))) << m;
  r = run_beamride({"metrics", "--describe", "scaling", "--db", "r.db"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--describe"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("scaling_theory"), std::string::npos) << r.err;  // the known kinds
  r = run_beamride({"metrics", "--db", "r.db"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--study"), std::string::npos) << r.err;
}

TEST(Cli, QuickstartRunsQueriesAndResumes) {
  TempDir t;
  auto r = run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "plain"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_beamride({"runs", "--study", "quickstart", "--db", "r.db", "--format", "json"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json runs = json::parse(r.out);
  ASSERT_EQ(runs.size(), 3u);
  for (const auto& run : runs) EXPECT_EQ(run.at("status"), "complete");
  r = run_beamride({"metrics", "--study", "quickstart", "--db", "r.db", "--format", "json"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json metrics = json::parse(r.out);
  ASSERT_EQ(metrics.size(), 3u);
  EXPECT_NEAR(metrics[2].at("energy_J").get<double>(), 129230.77, 0.01);
  EXPECT_NEAR(metrics[1].at("drag_term_ratio").get<double>(), 0.3191, 1e-4);
  r = run_beamride({"metrics", "--study", "quickstart", "--db", "r.db", "--format", "csv"}, t.path);
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')).substr(0, 24), "run_id,variant,mass_kg,s");
  // Running the same file again adds nothing.
  r = run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs"), 3);
  // 20 metrics a run: the 18 scaled quantities and exponents, the ambient density and the altitude.
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM metrics"), 3 * 20);
  r = run_beamride({"query", "SELECT count(*) AS n FROM runs WHERE status = 'complete'", "--db", "r.db",
                    "--format", "json"},
                   t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out), json::parse(R"([{"n": 3}])"));
  r = run_beamride({"studies", "--db", "r.db"}, t.path);
  EXPECT_NE(r.out.find("quickstart"), std::string::npos);
  // Provenance: tool version, git commit and the file's hash on study and runs.
  EXPECT_EQ(
      sql_int(t.path / "r.db",
              "SELECT count(*) FROM runs r JOIN studies s ON s.id = r.study_id WHERE "
              "length(r.git_commit) > 0 AND r.study_sha256 = s.file_sha256 AND length(s.file_sha256) = 64 "
              "AND r.wall_s >= 0 AND r.finished_at IS NOT NULL"),
      3);
  expect_consistent(t.path / "r.db");
}

// Every study shipped in studies/examples, studies/examples/maps and studies/examples/aero validates
// (paper-fig1.json shipped with variant names the name rule refuses, and nothing ran it before its first real
// run).
TEST(Cli, EveryShippedStudyValidates) {
  TempDir dir;
  int checked = 0;
  for (const char* folder : {"/studies/examples", "/studies/examples/maps", "/studies/examples/aero"}) {
    const fs::path root = fs::path(BEAMRIDE_SOURCE_DIR) / fs::path(folder).relative_path();
    ASSERT_TRUE(fs::exists(root)) << root;
    int here = 0;
    for (const auto& entry : fs::directory_iterator(root)) {
      if (entry.path().extension() != ".json") continue;
      const auto r = run_beamride({"validate", entry.path().string()}, dir.path);
      EXPECT_EQ(r.status, 0) << entry.path() << "\n" << r.err;
      ++here;
    }
    EXPECT_GE(here, 1) << root;
    checked += here;
  }
  EXPECT_GE(checked, 10);
}

TEST(Cli, ScalingJsonHasExactlyTheDocumentedKeys) {
  TempDir t;
  const auto r = run_beamride(
      {"scaling", "--mass", "0.0325", "--mass", "1", "--mass", "10", "--format", "json"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json rows = json::parse(r.out);
  ASSERT_EQ(rows.size(), 3u);
  const std::set<std::string> expected = {
      "mass_kg",  "mass_ratio",         "radius_m",           "area_m2",
      "energy_J", "Ixx_kgm2",           "Iyy_kgm2",           "Izz_kgm2",
      "tstar_s",  "interaction_time_s", "limit_velocity_mps", "drag_term_ratio"};
  for (const auto& row : rows) {
    std::set<std::string> keys;
    for (const auto& [k, _] : row.items()) keys.insert(k);
    EXPECT_EQ(keys, expected);
  }
  EXPECT_NEAR(rows[2].at("Ixx_kgm2").get<double>(), 9.66e-2, 0.005e-2);
  // The air is the US Standard Atmosphere 1976 at the launch altitude (sea level: 1.2250 kg/m^3), so
  // u_lim = 103.65 m/s of the paper's rho = 1.0 divided by sqrt(1.2250): 93.65 m/s; the paper's value
  // when its density is named.
  EXPECT_NEAR(rows[0].at("limit_velocity_mps").get<double>(), 103.646 / std::sqrt(1.2249991558877122), 0.001);
  const auto paper =
      run_beamride({"scaling", "--mass", "0.0325", "--ambient-density", "1.0", "--format", "json"}, t.path);
  ASSERT_EQ(paper.status, 0) << paper.err;
  EXPECT_NEAR(json::parse(paper.out)[0].at("limit_velocity_mps").get<double>(), 103.6, 0.05);
  // The kind's fields: out of the atmosphere's range, or a density that is not > 0, exit 2 naming it.
  for (const char* field : {R"("altitude_m": 90000)", R"("ambient_density_kgm3": 0)"}) {
    write_file(
        t.path / "air.json",
        std::string(R"({"name": "air", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1, )") +
            field + "}");
    const auto r = run_beamride({"run", "air.json", "--db", "air.db", "--progress", "none"}, t.path);
    EXPECT_EQ(r.status, 2) << field;
    EXPECT_NE(r.err.find(std::string(field).substr(1, 10)), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(t.path / "air.db")) << field;
  }
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--altitude-m", "90000"},
                                              {"--altitude-m", "nan"},
                                              {"--ambient-density", "0"},
                                              {"--ambient-density", "-1"}}) {
    std::vector<std::string> args = {"scaling", "--mass", "1"};
    args.insert(args.end(), bad.begin(), bad.end());
    const auto r = run_beamride(args, t.path);
    EXPECT_EQ(r.status, 2) << bad[0] << " " << bad[1];
    EXPECT_NE(r.err.find(bad[0]), std::string::npos) << r.err;
  }
  // Exponents overridable by flags: β = 1 gives drag ratio 1.
  const auto b =
      run_beamride({"scaling", "--mass", "10", "--area-exponent", "1", "--format", "json"}, t.path);
  EXPECT_NEAR(json::parse(b.out)[0].at("drag_term_ratio").get<double>(), 1.0, 1e-12);
  EXPECT_EQ(run_beamride({"scaling", "--mass", "-1"}, t.path).status, 2);
  EXPECT_EQ(run_beamride({"scaling", "--mass", "0"}, t.path).status, 2);
  EXPECT_EQ(run_beamride({"scaling", "--mass", "nan"}, t.path).status, 2);
  EXPECT_EQ(run_beamride({"scaling", "--mass", "1", "--format", "xml"}, t.path).status, 2);
}

TEST(Cli, BadInputExitsTwoNamesThePathAndLeavesTheDatabaseUntouched) {
  TempDir t;
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  // Fold the WAL into the main file so that the bytes of r.db are the whole state.
  {
    const auto r = run_beamride({"query", "SELECT 1", "--db", "r.db"}, t.path);
    ASSERT_EQ(r.status, 0);
  }
  struct Case {
    std::string name, text, path_in_message;
  };
  const std::vector<Case> cases = {
      {"malformed", R"({"name": "b", "kind": "scaling_theory", )", "well-formed JSON"},
      {"unknown-kind", R"({"name": "b", "kind": "warp_drive", "vehicle": "type200", "mass_kg": 1})", "/kind"},
      {"unknown-field",
       R"({"name": "b", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1, "masss": 2})",
       "/masss"},
      {"wrong-type", R"({"name": "b", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": "1 kg"})",
       "/mass_kg"},
      {"negative-mass",
       R"({"name": "b", "kind": "scaling_theory", "vehicle": "type200", "matrix": {"mass_kg": [1, -0.5]}})",
       "/matrix/mass_kg/1"},
      {"zero-mass", R"({"name": "b", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 0})",
       "/mass_kg"},
      {"nan", R"({"name": "b", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": NaN})", "/mass_kg"},
      {"unknown-vehicle", R"({"name": "b", "kind": "scaling_theory", "vehicle": "type999", "mass_kg": 1})",
       "type999"},
  };
  const std::string before = read_file(t.path / "r.db");
  const auto wal_before = fs::exists(t.path / "r.db-wal") ? fs::file_size(t.path / "r.db-wal") : 0;
  for (const auto& c : cases) {
    write_file(t.path / (c.name + ".json"), c.text);
    for (const char* cmd : {"run", "validate"}) {
      const auto r = cmd == std::string("run")
                         ? run_beamride({"run", c.name + ".json", "--db", "r.db"}, t.path)
                         : run_beamride({"validate", c.name + ".json"}, t.path);
      EXPECT_EQ(r.status, 2) << c.name << ": " << r.err;
      EXPECT_NE(r.err.find(c.path_in_message), std::string::npos) << c.name << ": " << r.err;
      EXPECT_NE(r.err.find("expected"), std::string::npos) << c.name << ": " << r.err;
    }
    // A bad study never creates a database either.
    EXPECT_EQ(run_beamride({"run", c.name + ".json", "--db", "new.db"}, t.path).status, 2);
    EXPECT_FALSE(fs::exists(t.path / "new.db")) << c.name;
  }
  const auto missing = run_beamride({"run", "no-such-file.json", "--db", "r.db"}, t.path);
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("no-such-file.json"), std::string::npos);
  EXPECT_EQ(read_file(t.path / "r.db"), before);
  EXPECT_EQ(fs::exists(t.path / "r.db-wal") ? fs::file_size(t.path / "r.db-wal") : 0, wal_before);
  EXPECT_EQ(run_beamride({"frobnicate"}, t.path).status, 2);
  EXPECT_EQ(run_beamride({"runs", "--study", "nope", "--db", "r.db"}, t.path).status, 2);
  EXPECT_EQ(run_beamride({"runs", "--study", "quickstart", "--db", "missing.db"}, t.path).status, 2);
  // A database in a directory that does not exist is bad input too (it was exit 1 from SQLite).
  const auto no_dir = run_beamride({"run", kQuickstart, "--db", "no/such/dir/r.db"}, t.path);
  EXPECT_EQ(no_dir.status, 2) << no_dir.err;
  EXPECT_NE(no_dir.err.find("--db"), std::string::npos) << no_dir.err;
  EXPECT_EQ(run_beamride({"report", "quickstart", "--db", "r.db", "-o", "no/such/dir/r.html"}, t.path).status,
            2);
  const auto no_vehicle = run_beamride({"scaling", "--mass", "1", "--vehicle", "type999"}, t.path);
  EXPECT_EQ(no_vehicle.status, 2) << no_vehicle.err;
  EXPECT_NE(no_vehicle.err.find("--vehicle"), std::string::npos) << no_vehicle.err;
}

TEST(Cli, QueryRefusesWrites) {
  TempDir t;
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  const long long version = sql_int(t.path / "r.db", "PRAGMA user_version");
  for (const char* sql :
       {"INSERT INTO metrics (run_id, name, value) VALUES (1, 'x', 1)", "UPDATE runs SET seed = 9",
        "DELETE FROM runs", "DROP TABLE runs", "ATTACH DATABASE 'other.db' AS o", "PRAGMA user_version = 99",
        "PRAGMA journal_mode = DELETE"}) {
    const auto r = run_beamride({"query", sql, "--db", "r.db"}, t.path);
    EXPECT_EQ(r.status, 2) << sql;
    EXPECT_NE(r.err.find("refused"), std::string::npos) << sql << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(t.path / "other.db"));
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs"), 3);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM metrics WHERE name = 'x'"), 0);
  EXPECT_EQ(sql_int(t.path / "r.db", "PRAGMA user_version"), version);
}

TEST(Cli, KilledRunResumesToACompleteConsistentDatabase) {
  TempDir t;
  const int n = 3000;
  write_file(t.path / "many.json", many_masses_study(n));
  const pid_t pid =
      spawn_beamride({"run", "many.json", "--db", "r.db", "--jobs", "2", "--progress", "none"}, t.path);
  wait_for_complete_runs(t.path / "r.db", 100, pid);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const long long done = sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'complete'");
  EXPECT_LT(done, n) << "the kill came too late to test anything";
  expect_consistent(t.path / "r.db");
  const auto r = run_beamride({"run", "many.json", "--db", "r.db", "--progress", "none"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), n);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs"), n);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM metrics"), n * 20LL);
  EXPECT_EQ(
      sql_int(t.path / "r.db",
              "SELECT count(*) FROM (SELECT run_id FROM metrics GROUP BY run_id HAVING count(*) != 20)"),
      0);
  expect_consistent(t.path / "r.db");
}

TEST(Cli, InterruptStopsCleanly) {
  TempDir t;
  write_file(t.path / "many.json", many_masses_study(3000));
  const pid_t pid =
      spawn_beamride({"run", "many.json", "--db", "r.db", "--jobs", "2", "--progress", "none"}, t.path);
  wait_for_complete_runs(t.path / "r.db", 50, pid);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'running'"), 0);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM studies WHERE status = 'interrupted'"), 1);
  expect_consistent(t.path / "r.db");
  ASSERT_EQ(run_beamride({"run", "many.json", "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  EXPECT_EQ(sql_int(t.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 3000);
}

// The kind table (studies/contract/kinds.def) gives each kind's own command; `beamride --help` lists
// every one, and each answers its own --help.
TEST(Cli, HelpListsTheCommandOfEveryKindInTheKindTable) {
  std::vector<std::string> commands;
#define BEAMRIDE_COMMAND_none
#define BEAMRIDE_COMMAND_command(cmd) commands.push_back(#cmd);
#define BEAMRIDE_KIND(name, report, command) BEAMRIDE_COMMAND_##command
#include "studies/contract/kinds.def"
#undef BEAMRIDE_KIND
#undef BEAMRIDE_COMMAND_command
#undef BEAMRIDE_COMMAND_none
  EXPECT_EQ(commands,
            (std::vector<std::string>{"scaling", "optics", "pulse", "datamap", "aero", "convergence"}));
  TempDir t;
  const auto help = run_beamride({"--help"}, t.path);
  EXPECT_EQ(help.status, 0) << help.err;
  for (const std::string& c : commands) {
    EXPECT_NE(help.out.find("\n  " + c + " "), std::string::npos) << c << "\n" << help.out;
    const auto own = run_beamride({c, "--help"}, t.path);
    EXPECT_EQ(own.status, 0) << c << ": " << own.err;
  }
}

// End to end: `beamride aero CASE.json` (coefficients, tables, a vehicle file the flight flies with the
// tables), bad cases exit 2 naming the field and write nothing, and an `aero` study whose runs
// `beamride aero --from-study` turns into the same tables.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>
#include <sstream>

#include "tests/support/cli_helpers.hpp"

using beamride::testing::read_file;
using beamride::testing::run_beamride;
using beamride::testing::sql_int;
using beamride::testing::TempDir;
using beamride::testing::write_file;
using nlohmann::json;

namespace {
// Two points at 4 cells per radius, a short time-accurate run each (about a second).
const char* kSmall = R"("vehicle": "type200", "mach": 0.3, "alpha_deg": [0, 6], "resolution": 4,
  "domain": {"lateral": 2, "upstream": 2, "downstream": 4}, "duration_lengths": 3, "average_lengths": 1,
  "threads": 1)";
}  // namespace

TEST(AeroCli, WritesCoefficientsTablesAndAVehicleTheFlightFlies) {
  TempDir dir;
  write_file(dir.path / "case.json", std::string("{") + kSmall + "}");
  const auto r = run_beamride({"aero", "case.json", "--out", "out"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json points = json::parse(read_file(dir.path / "out" / "points.json"));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0]["mode"], "3d");  // one discretisation for the tables: 3-D when any angle is not 0
  EXPECT_EQ(points[1]["mode"], "3d");
  EXPECT_EQ(points[0]["method"], "time-accurate");
  for (const json& p : points) {
    EXPECT_GT(p["CD"].get<double>(), 0.0);
    EXPECT_NEAR(p["reynolds"].get<double>(), 1.225 * p["speed_mps"].get<double>() * 0.1224 / 1.789e-5,
                0.01 * 8.5e5);
  }
  EXPECT_GT(points[1]["CN"].get<double>(), 0.0);

  // the tables: C_D at alpha 0, normal_force = C_N - C_D sin(alpha), pitching_moment = C_m
  const json tables = json::parse(read_file(dir.path / "out" / "tables.json"));
  const double cd = points[0]["CD"].get<double>();
  EXPECT_DOUBLE_EQ(tables["drag_coefficient"].get<double>(), cd);
  EXPECT_EQ(tables["aerodynamics"]["alpha_deg"], json::array({0.0, 6.0}));
  EXPECT_DOUBLE_EQ(tables["aerodynamics"]["normal_force"][1].get<double>(),
                   points[1]["CN"].get<double>() - cd * std::sin(6.0 * std::numbers::pi / 180.0));
  EXPECT_DOUBLE_EQ(tables["aerodynamics"]["pitching_moment"][1].get<double>(), points[1]["Cm"].get<double>());
  const json vehicle = json::parse(read_file(dir.path / "out" / "vehicle.json"));
  EXPECT_EQ(vehicle["aerodynamics"], tables["aerodynamics"]);
  EXPECT_NE(vehicle["basis"]["aerodynamics"].get<std::string>().find("beamride aero case.json"),
            std::string::npos);
  std::istringstream csv(read_file(dir.path / "out" / "coefficients.csv"));
  std::string line;
  long lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 3);  // header and two points
  EXPECT_TRUE(std::filesystem::exists(dir.path / "out" / "history-1.csv"));

  // the flight reads the written vehicle: a short flight with its tables completes
  write_file(dir.path / "flight.json", R"({"name": "f", "kind": "flight", "vehicle": "out/vehicle.json",
    "map": "studies/vehicles/type200-linear.map.json", "initial_offset_m": [0, 0.005, 0],
    "stop": {"duration_s": 0.3}, "controller": {"kind": "fixed"}, "seeds": [1]})");
  const auto f = run_beamride({"run", "flight.json", "--db", "f.db", "--progress", "none"}, dir.path);
  ASSERT_EQ(f.status, 0) << f.err;
  EXPECT_EQ(sql_int(dir.path / "f.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 1);
}

TEST(AeroCli, BadCasesExitWithStatus2NamingTheField) {
  TempDir dir;
  struct Case {
    const char* json;
    const char* field;
  } cases[] = {
      {R"({"vehicle": "type200", "mach": 0.3})", "alpha_deg"},
      {R"({"vehicle": "type200", "mach": -1, "alpha_deg": 0})", "/mach"},
      {R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": 120})", "/alpha_deg"},
      {R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": 0, "table_mach": 0.5})", "/table_mach"},
      {R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": 0, "turbulence": "spalart-allmaras"})",
       "/turbulence"},
      {R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": 5, "resolution": 1024, "max_memory_GB": 1})",
       "/resolution"},
      {R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": 0, "duration_lengths": 10, "average_lengths": 20})",
       "/average_lengths"},
      {R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": 0, "method": "fast"})", "/method"},
      {R"({"vehicle": "no-such-vehicle", "mach": 0.3, "alpha_deg": 0})", "/vehicle"},
      {R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": 0, "bogus": 1})", "bogus"},
      {R"({"vehicle": "type200", "mach": "fast", "alpha_deg": 0})", "/mach"},
      {R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": [0, 5], "mode": "axisymmetric"})", "/mode"},
      {R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": 0, "walls": "staircases"})", "/walls"},
      {R"({"vehicle": "type200", "mach": 0.3, "alpha_deg": 0, "walls": "cut_cell", "viscous": true})",
       "/walls"},
  };
  for (const Case& c : cases) {
    write_file(dir.path / "bad.json", c.json);
    const auto r = run_beamride({"aero", "bad.json", "--out", "out"}, dir.path);
    EXPECT_EQ(r.status, 2) << c.json << "\n" << r.err;
    EXPECT_NE(r.err.find(c.field), std::string::npos) << c.json << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path / "out")) << c.json;
  }
  EXPECT_EQ(run_beamride({"aero", "--out", "out"}, dir.path).status, 2);  // neither a case nor a study
  EXPECT_EQ(run_beamride({"aero", "--from-study", "none", "--db", "missing.db"}, dir.path).status, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.path / "out"));
}

// The study runs one steady flow per point (a row of runs each, with its coefficients and histories);
// --from-study assembles the tables the case file gives (the same flows, bit for bit).
TEST(AeroCli, StudyRunsOnePointPerRunAndFromStudyGivesTheCaseTables) {
  TempDir dir;
  write_file(dir.path / "case.json", std::string("{") + kSmall + "}");
  write_file(dir.path / "study.json",
             std::string(R"({"name": "aero-small", "kind": "aero", )") + kSmall + "}");
  ASSERT_EQ(run_beamride({"aero", "case.json", "--out", "case"}, dir.path).status, 0);
  const auto r =
      run_beamride({"run", "study.json", "--db", "r.db", "--progress", "none", "--jobs", "2"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto db = dir.path / "r.db";
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 2);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM metrics WHERE name = 'CD'"), 2);
  EXPECT_GT(sql_int(db, "SELECT count(*) FROM series WHERE name = 'CD'"), 4);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM run_params WHERE name = 'alpha_deg'"), 2);
  const auto b =
      run_beamride({"aero", "--from-study", "aero-small", "--db", "r.db", "--out", "study"}, dir.path);
  ASSERT_EQ(b.status, 0) << b.err;
  const json from_case = json::parse(read_file(dir.path / "case" / "tables.json"));
  const json from_study = json::parse(read_file(dir.path / "study" / "tables.json"));
  EXPECT_EQ(from_study["aerodynamics"], from_case["aerodynamics"]);
  EXPECT_EQ(from_study["drag_coefficient"], from_case["drag_coefficient"]);
  EXPECT_NE(from_study["basis"].get<std::string>().find("--from-study aero-small"), std::string::npos);
  // the report's section: every point with its coefficients, against the paper's C_D
  ASSERT_EQ(run_beamride({"report", "aero-small", "--db", "r.db", "-o", "report.md"}, dir.path).status, 0);
  const std::string md = read_file(dir.path / "report.md");
  EXPECT_NE(md.find("aerodynamic coefficients of the non-spinning lightcraft"), std::string::npos);
  EXPECT_NE(md.find("C\\_D / 0.731"), std::string::npos);  // Markdown escapes the underscore
  // a rerun computes nothing; the wrong kind of study is refused
  EXPECT_EQ(run_beamride({"run", "study.json", "--db", "r.db", "--progress", "none"}, dir.path).status, 0);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs"), 2);
  EXPECT_EQ(run_beamride({"aero", "--from-study", "nonesuch", "--db", "r.db", "--out", "x"}, dir.path).status,
            2);
}

// A study whose angles change is a new set of points: adding an angle moves the 0-deg point from the
// axisymmetric to the 3-D block (a new run). The changed file is another definition of the study,
// refused under the same name unless --fresh replaces the old one (README, "beamride run"), and
// --from-study takes the points of the study as it is now.
TEST(AeroCli, FromStudyTakesThePointsOfTheCurrentDefinition) {
  TempDir dir;
  const std::string common =
      R"("name": "grow", "kind": "aero", "vehicle": "type200", "mach": 0.3, "resolution": 4,
    "domain": {"lateral": 2, "upstream": 2, "downstream": 4}, "duration_lengths": 3, "average_lengths": 1, "threads": 1)";
  write_file(dir.path / "study.json", "{" + common + R"(, "alpha_deg": 0})");
  ASSERT_EQ(run_beamride({"run", "study.json", "--db", "r.db", "--progress", "none"}, dir.path).status, 0);
  write_file(dir.path / "study.json", "{" + common + R"(, "alpha_deg": [0, 6]})");
  const auto refused = run_beamride({"run", "study.json", "--db", "r.db", "--progress", "none"}, dir.path);
  EXPECT_EQ(refused.status, 2) << refused.err;
  EXPECT_NE(refused.err.find("--fresh"), std::string::npos) << refused.err;
  ASSERT_EQ(
      run_beamride({"run", "study.json", "--db", "r.db", "--progress", "none", "--fresh"}, dir.path).status,
      0);
  EXPECT_EQ(sql_int(dir.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'complete'"), 2);
  const auto b = run_beamride({"aero", "--from-study", "grow", "--db", "r.db", "--out", "t"}, dir.path);
  ASSERT_EQ(b.status, 0) << b.err;
  const json points = json::parse(read_file(dir.path / "t" / "points.json"));
  ASSERT_EQ(points.size(), 2u);
  for (const json& p : points) EXPECT_GT(p["grid_z"].get<double>(), 1.0);  // both on the 3-D block
}

// A case file is validated by the study path's validator: uniqueItems refuses an angle given twice
// (it would be computed twice, and the vehicle file written from it refused by a flight).
TEST(AeroCli, AnAngleGivenTwiceIsRefusedInACaseAsInAStudy) {
  TempDir dir;
  const std::string body =
      R"("vehicle": "type200", "mach": 0.3, "alpha_deg": [0, 0], "resolution": 4,
    "domain": {"lateral": 2, "upstream": 2, "downstream": 4}, "duration_lengths": 3, "average_lengths": 1, "threads": 1)";
  write_file(dir.path / "case.json", "{" + body + "}");
  auto r = run_beamride({"aero", "case.json", "--out", "out"}, dir.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("/alpha_deg/1"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path / "out" / "points.json"));
  write_file(dir.path / "study.json", R"({"name": "twice", "kind": "aero", )" + body + "}");
  r = run_beamride({"validate", "study.json"}, dir.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("/alpha_deg/1"), std::string::npos) << r.err;
}

// A point that did not complete is named, exit 2, nothing written: as datamap build does for a node
// (the tables would interpolate across the missing Mach number without a word).
TEST(AeroCli, FromStudyRefusesAStudyWithAPointThatDidNotComplete) {
  TempDir dir;
  write_file(dir.path / "study.json",
             R"({"name": "two", "kind": "aero", "vehicle": "type200", "mach": [0.3, 0.5], "alpha_deg": 0,
    "resolution": 4, "domain": {"lateral": 2, "upstream": 2, "downstream": 4}, "duration_lengths": 3,
    "average_lengths": 1, "threads": 1})");
  ASSERT_EQ(run_beamride({"run", "study.json", "--db", "r.db", "--progress", "none"}, dir.path).status, 0);
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open((dir.path / "r.db").c_str(), &h), SQLITE_OK);
    ASSERT_EQ(
        sqlite3_exec(h,
                     "UPDATE runs SET status = 'failed', error = 'boom' WHERE id = (SELECT r.id FROM runs r "
                     "JOIN run_params p ON p.run_id = r.id WHERE p.name = 'mach' AND p.value = 0.5)",
                     nullptr, nullptr, nullptr),
        SQLITE_OK);
    sqlite3_close(h);
  }
  ASSERT_EQ(sql_int(dir.path / "r.db", "SELECT count(*) FROM runs WHERE status = 'failed'"), 1);
  const auto r = run_beamride({"aero", "--from-study", "two", "--db", "r.db", "--out", "t"}, dir.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("Mach 0.5"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("failed: boom"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path / "t" / "tables.json"));
}

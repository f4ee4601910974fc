// End to end: `beamride pulse CASE.json` (summary and history files, bad cases exit 2 naming the
// field), a single_pulse energy sweep through the study runner with its report (Fig. 2's k_b), and
// `beamride scaling --from-study` taking k_b and the interaction time from it.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_helpers.hpp"

using beamride::testing::read_file;
using beamride::testing::run_beamride;
using beamride::testing::sql_int;
using beamride::testing::TempDir;
using beamride::testing::write_file;
using nlohmann::json;

namespace {
// A small axisymmetric pulse: 8 cells per radius, 3 t*, a 24 x 32 ray pattern.
const char* kSmall =
    R"("vehicle": "type200", "resolution": 8, "max_tstar": 3, "end_quiet_tstar": 1, "rings": 24, "azimuths": 32)";
}  // namespace

// One ambient state: `beamride scaling` gives the t* (Eq. 25) that `beamride pulse` fires its pulse
// with, at sea level and at a launch altitude (both the US Standard Atmosphere 1976 there). The same
// formula on the same doubles: equal to round-off (1e-12).
TEST(PulseCli, ScalingGivesThePulsesTstar) {
  TempDir dir;
  for (const char* altitude : {"0", "2000"}) {
    write_file(dir.path / "case.json", std::string("{") + kSmall + R"(, "altitude_m": )" + altitude + "}");
    auto r = run_beamride({"pulse", "case.json", "--out", "out"}, dir.path);
    ASSERT_EQ(r.status, 0) << r.err;
    const double pulse = json::parse(read_file(dir.path / "out" / "summary.json"))["tstar_s"].get<double>();
    r = run_beamride({"scaling", "--mass", "0.0325", "--altitude-m", altitude, "--format", "json"}, dir.path);
    ASSERT_EQ(r.status, 0) << r.err;
    const double scaling = json::parse(r.out)[0]["tstar_s"].get<double>();
    EXPECT_NEAR(scaling, pulse, 1e-12 * pulse) << "altitude " << altitude;
    if (std::string(altitude) == "0") {
      EXPECT_NEAR(pulse, 64.6e-6, 0.05e-6);  // not 58.4 us (rho = 1.0)
    }
  }
}

TEST(PulseCli, WritesSummaryAndHistory) {
  TempDir dir;
  write_file(dir.path / "case.json", std::string("{") + kSmall + R"(, "gravity": false})");
  const auto r = run_beamride({"pulse", "case.json", "--out", "out"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json s = json::parse(read_file(dir.path / "out" / "summary.json"));
  for (const char* k :
       {"dU_mps", "dOmega_radps", "impulse_Ns", "angular_impulse_Nms", "interaction_time_s",
        "energy_deposited_J", "kb_NsJ", "tstar_s", "cells", "steps", "wall_s", "cell_updates_per_s"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["mode"], "axisymmetric");
  EXPECT_GT(s["dU_mps"][0].get<double>(), 0.0);
  EXPECT_NEAR(s["dU_mps"][0].get<double>(), s["impulse_Ns"][0].get<double>() / 0.0325, 1e-9);
  EXPECT_NEAR(s["kb_NsJ"].get<double>(), s["impulse_Ns"][0].get<double>() / 420.0, 1e-15);
  std::istringstream hist(read_file(dir.path / "out" / "history.csv"));
  std::string header;
  std::getline(hist, header);
  EXPECT_EQ(
      header,
      "t_s,tstar,Fx_N,Fy_N,Fz_N,Mx_Nm,My_Nm,Mz_Nm,Ux_mps,Uy_mps,Uz_mps,p_radps,q_radps,r_radps,"
      "Jx_mirror_Ns,Jx_forebody_Ns,Jx_shroud_inner_Ns,Jx_shroud_outer_Ns,Jx_shroud_aft_Ns,Jx_shroud_fore_Ns");
  // Every row: the parts' running axial impulses sum to the running total, m Ux (no gravity); the
  // last row's are the summary's impulse_by_part; the largest running total is the positive phase's
  // impulse, reached at positive_phase_s.
  long lines = 0;
  std::vector<double> last;
  double largest = 0.0, largest_t = 0.0;
  for (std::string l; std::getline(hist, l);) {
    std::vector<double> v;
    std::istringstream row(l);
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 20u) << l;
    double sum = 0.0;
    for (std::size_t k = 14; k < 20; ++k) sum += v[k];
    EXPECT_NEAR(sum, 0.0325 * v[8], 1e-8 * (1.0 + std::abs(0.0325 * v[8]))) << "row " << lines;
    if (sum > largest) largest = sum, largest_t = v[0];
    last = v;
    ++lines;
  }
  EXPECT_EQ(lines, s["steps"].get<long>() + 1);  // the start and every step
  ASSERT_EQ(last.size(), 20u);
  EXPECT_NEAR(s["positive_impulse_Ns"].get<double>(), largest, 1e-8 * largest);
  EXPECT_NEAR(s["positive_phase_s"].get<double>(), largest_t, 1e-8 * largest_t);
  EXPECT_GE(s["positive_impulse_Ns"].get<double>(), s["impulse_Ns"][0].get<double>());
  // the horizons the pulse reached: ΔU_x at 1 t* is history.csv's Ux there, linear between its rows
  ASSERT_TRUE(s.contains("dU_at_1tstar_mps"));
  EXPECT_EQ(s.contains("dU_at_2tstar_mps"), s["end_time_tstar"].get<double>() >= 2.0);
  EXPECT_FALSE(s.contains("dU_at_5tstar_mps"));  // beyond max_tstar
  {
    std::istringstream again(read_file(dir.path / "out" / "history.csv"));
    std::string line;
    std::getline(again, line);
    const double t1 = s["tstar_s"].get<double>();
    double t0 = 0.0, u0 = 0.0, at = std::nan("");
    while (std::getline(again, line)) {
      std::vector<double> v;
      std::istringstream row(line);
      for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
      if (v[0] >= t1) {
        at = u0 + (v[8] - u0) * (t1 - t0) / (v[0] - t0);
        break;
      }
      t0 = v[0], u0 = v[8];
    }
    EXPECT_NEAR(s["dU_at_1tstar_mps"][0].get<double>(), at, 1e-7 * std::abs(at));
  }
  const char* parts[] = {"mirror", "forebody", "shroud_inner", "shroud_outer", "shroud_aft", "shroud_fore"};
  for (std::size_t k = 0; k < 6; ++k) {
    const double j = s["impulse_by_part"][parts[k]][0].get<double>();
    EXPECT_NEAR(last[14 + k], j, 1e-8 * std::abs(j) + 1e-15) << parts[k];
  }
}

// wall_bins: wall_impulse.csv has a row per bin of each part the vehicle has, the bins tile each part's
// range, and each part's bins sum to the summary's impulse_by_part.
TEST(PulseCli, WritesTheImpulseAlongTheWall) {
  TempDir dir;
  write_file(dir.path / "case.json",
             std::string("{") + kSmall + R"(, "gravity": false, "walls": "cut_cell", "wall_bins": 5})");
  const auto r = run_beamride({"pulse", "case.json", "--out", "out"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json s = json::parse(read_file(dir.path / "out" / "summary.json"));
  std::istringstream csv(read_file(dir.path / "out" / "wall_impulse.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(
      header,
      "part,bin,coordinate,lo_m,hi_m,area_m2,impulse_x_Ns,impulse_y_Ns,impulse_z_Ns,impulse_x_per_area_Nsm2");
  std::map<std::string, double> sum, last_hi;
  int rows = 0;
  for (std::string l; std::getline(csv, l); ++rows) {
    std::vector<std::string> v;
    std::istringstream row(l);
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(cell);
    ASSERT_EQ(v.size(), 10u) << l;
    const double lo = std::stod(v[3]), hi = std::stod(v[4]), area = std::stod(v[5]), jx = std::stod(v[6]);
    EXPECT_EQ(v[2], v[0] == "shroud_inner" || v[0] == "shroud_outer" ? "s" : "r") << l;
    if (last_hi.count(v[0])) {
      EXPECT_NEAR(lo, last_hi[v[0]], 1e-12) << l;
    }
    last_hi[v[0]] = hi;
    EXPECT_GT(area, 0.0) << l;
    EXPECT_NEAR(std::stod(v[9]), jx / area, 1e-8 * std::abs(jx / area) + 1e-15) << l;
    sum[v[0]] += jx;
  }
  EXPECT_EQ(rows, 6 * 5);  // the type 200 has no base
  for (const auto& [part, j] : sum) {
    const double whole = s["impulse_by_part"][part][0].get<double>();
    EXPECT_NEAR(j, whole, 1e-8 * std::abs(whole) + 1e-15) << part;
  }
}

// walls: cut_cell end to end (with the weighted redistribution): the summary records the walls, their
// redistribution and their cut cells (no wall faces), and the cut-cell pulse keeps dU = impulse / m.
TEST(PulseCli, CutCellWallsRunEndToEnd) {
  TempDir dir;
  write_file(dir.path / "case.json",
             std::string("{") + kSmall +
                 R"(, "gravity": false, "walls": "cut_cell", "redistribution": "weighted"})");
  const auto r = run_beamride({"pulse", "case.json", "--out", "out"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json s = json::parse(read_file(dir.path / "out" / "summary.json"));
  EXPECT_EQ(s["walls"], "cut_cell");
  EXPECT_EQ(s["redistribution"], "weighted");
  EXPECT_EQ(s["wall_faces"].get<long>(), 0);
  EXPECT_GT(s["cut_cells"].get<long>(), 0);
  EXPECT_GT(s["dU_mps"][0].get<double>(), 0.0);
  EXPECT_NEAR(s["dU_mps"][0].get<double>(), s["impulse_Ns"][0].get<double>() / 0.0325, 1e-9);
}

// The impulse by part of the surface (docs/coupling.md, "Impulse by part"): `beamride pulse` writes
// impulse_by_part with the type 200's six parts (no base), whose axial impulses sum to the total
// (and so to dU m); the CLI prints them; a single_pulse study stores them as metrics
// impulse_x_<part>_Ns, which `beamride query` reads by name from metrics_wide.
TEST(PulseCli, ImpulseByPartSumsToTheTotalAndIsStoredPerPart) {
  TempDir dir;
  for (const char* walls : {"staircase", "cut_cell"}) {
    write_file(dir.path / "case.json",
               std::string("{") + kSmall + R"(, "gravity": false, "walls": ")" + walls + "\"}");
    const auto r = run_beamride({"pulse", "case.json", "--out", "out"}, dir.path);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("axial impulse by part (N s): mirror "), std::string::npos) << r.out;
    const json s = json::parse(read_file(dir.path / "out" / "summary.json"));
    ASSERT_TRUE(s.contains("impulse_by_part")) << walls;
    const json& parts = s["impulse_by_part"];
    std::vector<std::string> names;
    double sum = 0.0, largest = 0.0;
    for (const auto& [part, v] : parts.items()) {
      names.push_back(part);
      ASSERT_EQ(v.size(), 3u);
      sum += v[0].get<double>();
      largest = std::max(largest, std::fabs(v[0].get<double>()));
    }
    EXPECT_EQ(names, (std::vector<std::string>{"forebody", "mirror", "shroud_aft", "shroud_fore",
                                               "shroud_inner", "shroud_outer"}))
        << walls;
    const double total = s["impulse_Ns"][0].get<double>();
    EXPECT_GT(total, 0.0);
    EXPECT_NEAR(sum, total, 1e-10 * largest) << walls;
    EXPECT_NEAR(sum, s["dU_mps"][0].get<double>() * 0.0325, 1e-9 * largest) << walls;
    EXPECT_GT(parts["mirror"][0].get<double>(), 0.0) << walls;
    std::filesystem::remove_all(dir.path / "out");
  }
  write_file(dir.path / "parts.json", std::string(R"({"name": "parts", "kind": "single_pulse", )") + kSmall +
                                          R"(, "matrix": {"energy_J": [300, 420]}, "seeds": [1]})");
  auto r = run_beamride({"run", "parts.json", "--db", "r.db", "--progress", "none"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto db = dir.path / "r.db";
  EXPECT_EQ(
      sql_int(db, "SELECT count(*) FROM metrics WHERE name LIKE 'impulse_x_%_Ns' AND name != 'impulse_x_Ns'"),
      12);  // six parts, two runs
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM metrics WHERE name = 'impulse_x_base_Ns'"), 0);
  // per run, the parts' axial impulses sum to the total
  EXPECT_EQ(sql_int(db,
                    "SELECT count(*) FROM (SELECT m.run_id, m.value AS total, (SELECT sum(value) FROM "
                    "metrics p WHERE p.run_id = m.run_id AND p.name LIKE 'impulse_x_%_Ns' AND p.name != "
                    "'impulse_x_Ns') AS parts FROM metrics m WHERE m.name = 'impulse_x_Ns') WHERE "
                    "abs(parts - total) <= 1e-9 * abs(total)"),
            2);
  r = run_beamride({"query", "--db", "r.db",
                    "SELECT impulse_x_mirror_Ns, impulse_x_shroud_inner_Ns, impulse_x_Ns FROM metrics_wide "
                    "WHERE study = 'parts' ORDER BY impulse_x_Ns"},
                   dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("impulse_x_mirror_Ns"), std::string::npos) << r.out;
}

TEST(PulseCli, BadCasesExitWithStatus2NamingTheField) {
  TempDir dir;
  struct Case {
    const char* json;
    const char* field;
  } cases[] = {
      {R"({"vehicle": "type200", "offset_y_m": 0.5})", "/offset_y_m"},  // the beam misses the mirror
      {R"({"vehicle": "type200", "resolution": 1024, "max_memory_GB": 1})", "/resolution"},
      {R"({"vehicle": "type200", "resolution": "huge"})", "/resolution"},
      {R"({"vehicle": "type200", "source": "laser"})", "/source"},
      {R"({"vehicle": "type200", "azimuths": 31})", "/azimuths"},
      {R"({"vehicle": "type200", "bogus": 1})", "bogus"},
      {R"({"vehicle": "no-such-vehicle"})", "/vehicle"},
      {R"({"vehicle": "type200", "mode": "axisymmetric", "tilt_deg": 2})", "axisymmetric"},
      {R"({"vehicle": "type200", "max_tstar": 1, "end_quiet_tstar": 2})", "/max_tstar"},
      // the source kernel's width: below the cell size (3.81 mm at coarse), zero, negative, a string
      {R"({"vehicle": "type200", "source_width_m": 0.003})", "/source_width_m"},
      {R"({"vehicle": "type200", "resolution": 48, "source_width_m": 0.001})", "/source_width_m"},
      {R"({"vehicle": "type200", "source_width_m": 0})", "/source_width_m"},
      {R"({"vehicle": "type200", "source_width_m": -0.005})", "/source_width_m"},
      {R"({"vehicle": "type200", "source_width_m": "wide"})", "/source_width_m"},
      {R"({"vehicle": "type200", "source_width_m": NaN})", "/source_width_m"},
      // the impulse along the wall: at most 36 bins a part (255 wall parts), an integer
      {R"({"vehicle": "type200", "wall_bins": 37})", "/wall_bins"},
      {R"({"vehicle": "type200", "wall_bins": -1})", "/wall_bins"},
      {R"({"vehicle": "type200", "wall_bins": 2.5})", "/wall_bins"},
      // the walls: an unknown model (with the nearest name), cut cells with viscous flow
      {R"({"vehicle": "type200", "walls": "cutcell"})", "/walls"},
      {R"({"vehicle": "type200", "walls": "cutcell"})", "cut_cell"},
      {R"({"vehicle": "type200", "walls": "cut_cell", "viscous": true})", "/walls"},
      // the cut cells' redistribution: an unknown form, and any with staircase walls
      {R"({"vehicle": "type200", "walls": "cut_cell", "redistribution": "weightd"})", "/redistribution"},
      {R"({"vehicle": "type200", "redistribution": "weighted"})", "/redistribution"},
      // in 3-D at 8 cells per radius the 3-mm shroud splits 4 cells with over a quarter of a cell on
      // the minor side (too much to cover): found when the solver takes the solids, still exit 2
      {R"({"vehicle": "type200", "walls": "cut_cell", "resolution": 8, "mode": "3d", "max_tstar": 3,
          "end_quiet_tstar": 1})",
       "/walls"},
  };
  for (const Case& c : cases) {
    write_file(dir.path / "bad.json", c.json);
    const auto r = run_beamride({"pulse", "bad.json", "--out", "out"}, dir.path);
    EXPECT_EQ(r.status, 2) << c.json << "\n" << r.err;
    EXPECT_NE(r.err.find(c.field), std::string::npos) << c.json << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path / "out")) << c.json;
  }
}

// Three energies through the runner: runs complete with their histories as series, the report's
// Fig. 2 section fits k_b, and `scaling --from-study` uses it (u_lim moves with k_b, Eq. 34).
TEST(PulseCli, EnergySweepStudyReportsAndFeedsTheScalingTheory) {
  TempDir dir;
  write_file(dir.path / "sweep.json", std::string(R"({"name": "sweep", "kind": "single_pulse", )") + kSmall +
                                          R"(, "matrix": {"energy_J": [200, 420, 600]}, "seeds": [1]})");
  auto r = run_beamride({"run", "sweep.json", "--db", "r.db", "--progress", "none"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto db = dir.path / "r.db";
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 3);
  EXPECT_GT(sql_int(db, "SELECT count(*) FROM series WHERE name = 'Fx_N'"), 30);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM metrics WHERE name = 'kb_NsJ' AND value > 0"), 3);
  r = run_beamride({"report", "sweep", "--db", "r.db", "-o", "report.md"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string md = read_file(dir.path / "report.md");
  EXPECT_NE(md.find(R"(Fitted k\_b)"), std::string::npos);  // Markdown-escaped, as all report text
  EXPECT_NE(md.find("Fig. 2a"), std::string::npos);
  r = run_beamride(
      {"scaling", "--mass", "0.0325", "--from-study", "sweep", "--db", "r.db", "--format", "json"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const double u_file = 103.646;  // with the file's k_b = 1.1e-4 and 1 ms
  const double u = json::parse(r.out)[0]["limit_velocity_mps"].get<double>();
  EXPECT_GT(std::fabs(u - u_file), 1.0);
  EXPECT_NE(r.err.find("k_b"), std::string::npos);
  r = run_beamride({"scaling", "--mass", "1", "--from-study", "nope", "--db", "r.db"}, dir.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--from-study"), std::string::npos);
}

// The studies that take a single_pulse case pass source_width_m through: a width below the cell size
// (10.2 mm at 6 cells per radius) refused at validation, exit 2 naming the field.
TEST(PulseCli, StudiesRefuseASourceWidthBelowTheCellSize) {
  TempDir dir;
  const json pulse = {{"vehicle", "type200"}, {"resolution", 6},      {"mode", "axisymmetric"},
                      {"max_tstar", 3},       {"end_quiet_tstar", 1}, {"source_width_m", 0.005}};
  json single = pulse;
  single["name"] = "s", single["kind"] = "single_pulse", single["seeds"] = {1};
  json map = pulse;
  map.erase("mode");
  map["name"] = "m", map["kind"] = "datamap", map["symmetry"] = "exact";
  map["axes"] = {{"y_m", {0.0}}, {"z_m", {0.0}}, {"tilt_deg", {0}}};
  const json design = {{"name", "d"},
                       {"kind", "pulse_design"},
                       {"pulse", pulse},
                       {"design", {{{"name", "energy_J"}, {"lower", 300}, {"upper", 500}}}},
                       {"objective", {{"quantity", "dU_x_mps"}, {"goal", "maximize"}}},
                       {"optimizer", {{"kind", "nlopt"}, {"algorithm", "LN_BOBYQA"}, {"max_evals", 2}}},
                       {"seeds", {1}}};
  for (const json& study : {single, map, design}) {
    write_file(dir.path / "study.json", study.dump());
    const auto r = run_beamride({"validate", "study.json"}, dir.path);
    EXPECT_EQ(r.status, 2) << study["kind"] << "\n" << r.err;
    EXPECT_NE(r.err.find("source_width_m"), std::string::npos) << study["kind"] << "\n" << r.err;
  }
  // at the cell size it is accepted
  single["source_width_m"] = 0.0612 / 6 * 1.001;
  write_file(dir.path / "study.json", single.dump());
  const auto r = run_beamride({"validate", "study.json"}, dir.path);
  EXPECT_EQ(r.status, 0) << r.err;
}

// The convergence kind end to end through build/beamride (docs/convergence.md): a tiny study of the
// on-axis pulse (axisymmetric, 4 to 8 cells per radius, a short pulse: about 2 s) and of an aero case
// run, resume, give `beamride convergence --from-study` the GCI of the runs' own metrics and a report
// section; bad studies are refused with exit 2 naming the field, nothing written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include "db/grid_convergence.hpp"
#include "tests/support/cli_helpers.hpp"

namespace fs = std::filesystem;
using beamride::testing::read_file;
using beamride::testing::run_beamride;
using beamride::testing::sql_int;
using beamride::testing::sql_rows;
using beamride::testing::sql_text;
using beamride::testing::TempDir;
using beamride::testing::write_file;
using nlohmann::json;

namespace {

// three grids, two lattice shifts, a pulse cut at 6 t*: ~0.3 s a run
json tiny_pulse_study() {
  return {{"name", "tiny"},
          {"kind", "convergence"},
          {"base_kind", "single_pulse"},
          {"case",
           {{"vehicle", "type200"},
            {"mode", "axisymmetric"},
            {"threads", 1},
            {"max_tstar", 6},
            {"end_quiet_tstar", 1}}},
          {"resolutions", {4, 6, 8}},
          {"lattice_shifts", {0, 0.5}},
          {"quantities", {"dU_x_mps", "kb_NsJ"}}};
}

double metric(const fs::path& db, const std::string& name, long long cells, double shift) {
  return std::stod(sql_text(
      db,
      "SELECT m.value FROM metrics m JOIN metrics s ON s.run_id = m.run_id AND s.name = "
      "'cells_per_radius' JOIN metrics l ON l.run_id = m.run_id AND l.name = "
      "'lattice_shift_cells' WHERE m.name = '" +
          name + "' AND s.value = " + std::to_string(cells) + " AND l.value = " + std::to_string(shift)));
}

TEST(ConvergenceCli, TinyPulseStudyRunsResumesAndGivesTheGciOfItsRuns) {
  TempDir t;
  json study = tiny_pulse_study();
  study["quantities"].push_back("dU_at_2tstar_x_mps");   // a horizon: ΔU_x at 2 t* of the same runs
  study["quantities"].push_back("dU_at_20tstar_x_mps");  // after every pulse's end (max_tstar 6): no row
  write_file(t.path / "s.json", study.dump());
  auto r = run_beamride({"run", "s.json", "--db", "r.db", "--jobs", "2"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path db = t.path / "r.db";
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 6);
  // h_m is the base kind's spacing, r / cells per radius: the same radius on every grid
  for (const std::string& row :
       sql_rows(db,
                "SELECT h.value * c.value, h.value - s.value FROM metrics h JOIN metrics c ON c.run_id = "
                "h.run_id AND c.name = 'cells_per_radius' JOIN metrics s ON s.run_id = h.run_id AND s.name "
                "= 'spacing_m' WHERE h.name = 'h_m'")) {
    const double radius = std::stod(row.substr(0, row.find('|')));
    EXPECT_NEAR(radius, 0.0612, 1e-4) << row;  // the type 200's reference radius
    EXPECT_EQ(std::stod(row.substr(row.find('|') + 1)), 0.0) << row;
  }
  // a shift of half a cell is half a cell more aft margin: 1.5 + 0.5 / cells reference radii
  EXPECT_EQ(sql_text(db,
                     "SELECT json_extract(params, '$.case.domain.aft') FROM runs WHERE "
                     "json_extract(params, '$.case.resolution') = 8 AND json_extract(params, "
                     "'$.lattice_shift_cells') = 0.5"),
            "1.5625");
  // no series: the kind records the base kind's metrics only
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM series"), 0);

  // resumed: nothing left to run
  r = run_beamride({"run", "s.json", "--db", "r.db"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("0 complete now, 6 skipped"), std::string::npos) << r.err;

  r = run_beamride({"convergence", "--from-study", "tiny", "--db", "r.db", "--format", "json"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("quantity dU_at_20tstar_x_mps: no complete run recorded it"), std::string::npos)
      << r.err;
  const json rows = json::parse(r.out);
  ASSERT_EQ(rows.size(), 3u);
  for (const json& row : rows) {
    const std::string q = row.at("quantity");
    SCOPED_TRACE(q);
    // phi per grid is the mean over the two shifts of the runs' own metric
    std::array<double, 3> phi{}, h{};
    const long long cells[3] = {8, 6, 4};
    for (int k = 0; k < 3; ++k) {
      phi[k] = 0.5 * (metric(db, q, cells[k], 0.0) + metric(db, q, cells[k], 0.5));
      h[k] = metric(db, "h_m", cells[k], 0.0);
      EXPECT_NEAR(row.at("phi" + std::to_string(k + 1)).get<double>(), phi[k], 1e-12 * std::abs(phi[k]));
      EXPECT_EQ(row.at("cells" + std::to_string(k + 1)).get<double>(), double(cells[k]));
    }
    const double spread = 0.5 * std::abs(metric(db, q, 8, 0.0) - metric(db, q, 8, 0.5));
    EXPECT_NEAR(row.at("spread1").get<double>(), spread, 1e-12 * std::abs(phi[0]));
    const beamride::db::GciResult g = beamride::db::grid_convergence_index(h, phi);
    EXPECT_EQ(row.at("class").get<std::string>(), beamride::db::to_string(g.cls));
    EXPECT_EQ(row.at("p").is_null(), !g.p);
  }
  r = run_beamride({"convergence", "--from-study", "tiny", "--db", "r.db", "--format", "csv"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("variant,quantity,triplet,h1_m", 0), 0u) << r.out;

  r = run_beamride({"report", "tiny", "--db", "r.db", "--format", "md", "-o", "r.md"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string md = read_file(t.path / "r.md");
  EXPECT_NE(md.find("tiny: grid convergence (GCI, Celik et al. 2008)"), std::string::npos);
  EXPECT_NE(md.find("Grid convergence per quantity and triplet"), std::string::npos);
  EXPECT_NE(md.find("dU\\_x\\_mps against the grid spacing"), std::string::npos);
}

// The report quotes the study for real runs of its case
// (docs/convergence.md#grid-uncertainty-in-the-reports): a single_pulse study of the same pulse (no threads,
// which the key leaves out) at 8 cells, the fine grid of the 4-6-8 triplet, and at 5, a grid the study does
// not have; the first gets the class and the triplet `beamride convergence` gives, the second says the study
// covers 4/6/8. ~3 s.
TEST(ConvergenceCli, ReportQuotesTheStudyForTheSamePulseOnItsGrids) {
  TempDir t;
  write_file(t.path / "s.json", tiny_pulse_study().dump());
  json pulse = {{"name", "tiny-pulse"},
                {"kind", "single_pulse"},
                {"vehicle", "type200"},
                {"mode", "axisymmetric"},
                {"max_tstar", 6},
                {"end_quiet_tstar", 1},
                {"matrix", {{"resolution", {8, 5}}}}};
  write_file(t.path / "p.json", pulse.dump());
  ASSERT_EQ(run_beamride({"run", "s.json", "--db", "r.db", "--jobs", "2"}, t.path).status, 0);
  ASSERT_EQ(run_beamride({"run", "p.json", "--db", "r.db", "--jobs", "2"}, t.path).status, 0);
  auto r = run_beamride({"convergence", "--from-study", "tiny", "--db", "r.db", "--format", "json"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  std::string kb_class;
  for (const json& row : json::parse(r.out))
    if (row.at("quantity") == "kb_NsJ" && row.at("triplet") == 1) kb_class = row.at("class");
  ASSERT_FALSE(kb_class.empty());
  r = run_beamride({"report", "tiny-pulse", "--db", "r.db", "--format", "md", "-o", "r.md"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string md = read_file(t.path / "r.md");
  EXPECT_NE(md.find("Grid uncertainty"), std::string::npos) << md;
  EXPECT_NE(md.find(kb_class + " 4-6-8-cell triplet (fine grid"), std::string::npos) << md;
  EXPECT_NE(md.find("no uncertainty for this grid (study tiny covers 4/6/8)"), std::string::npos) << md;
}

// The least-squares table (Eça & Hoekstra 2014) after Celik's: four grids at one shift (4, 5, 6 and 8
// cells, ~1 s), a second study of the same pulse at 6, 10 and 12 cells joined by --also-study (its
// 6-cell run has the parameters of the first study's and is taken once: 6 grids, 6 runs), --min-cells
// leaving out the coarse grids, and the
// study's "uncertainty": "least_squares" lending the report the U of a pulse's grid. The table's
// numbers are db::least_squares_uncertainty of the runs' own metrics, read back here as SQLite's text
// of a real (15 significant digits) and in another order: 1e-9 relative allows the fits' conditioning
// (well under 1e4 on these grids) to amplify that 1e-15, and fails for a fit of other data. ~3 s.
TEST(ConvergenceCli, LeastSquaresTableAlsoStudyAndTheReportsUncertainty) {
  TempDir t;
  json a = tiny_pulse_study();
  a["resolutions"] = {4, 5, 6, 8};
  a["lattice_shifts"] = {0};
  a["uncertainty"] = "least_squares";
  json b = tiny_pulse_study();
  b["name"] = "tiny-fine";
  b["resolutions"] = {6, 10, 12};
  b["lattice_shifts"] = {0};
  json other = b;
  other["name"] = "other";
  other["case"]["max_tstar"] = 5;  // another case: refused as an --also-study
  other["resolutions"] = {4, 5, 6};
  json pulse = {{"name", "tiny-pulse"},           {"kind", "single_pulse"}, {"vehicle", "type200"},
                {"mode", "axisymmetric"},         {"max_tstar", 6},         {"end_quiet_tstar", 1},
                {"matrix", {{"resolution", {8}}}}};
  for (const auto& [file, study] :
       {std::pair{"a.json", a}, {"b.json", b}, {"o.json", other}, {"p.json", pulse}}) {
    write_file(t.path / file, study.dump());
    const auto r = run_beamride({"run", file, "--db", "r.db", "--jobs", "2"}, t.path);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const fs::path db = t.path / "r.db";
  // the default table format prints both tables; csv and json Celik's unless asked
  auto r = run_beamride({"convergence", "--from-study", "tiny", "--db", "r.db"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("Least squares (Eca & Hoekstra 2014)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("p_observed"), std::string::npos) << r.out;
  r = run_beamride({"convergence", "--from-study", "tiny", "--db", "r.db", "--format", "csv"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find("p_observed"), std::string::npos) << r.out;
  r = run_beamride(
      {"convergence", "--from-study", "tiny", "--db", "r.db", "--format", "json", "--table", "both"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--table"), std::string::npos) << r.err;

  r = run_beamride({"convergence", "--from-study", "tiny", "--db", "r.db", "--format", "json", "--table",
                    "least_squares", "--also-study", "tiny-fine"},
                   t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json rows = json::parse(r.out);
  ASSERT_EQ(rows.size(), 2u);
  for (const json& row : rows) {
    const std::string q = row.at("quantity");
    SCOPED_TRACE(q);
    EXPECT_EQ(row.at("grids"), 6);
    EXPECT_EQ(row.at("samples"), 6);  // the 6-cell pulse once
    EXPECT_EQ(row.at("cells"), "4-5-6-8-10-12");
    std::vector<beamride::db::GridSample> samples;
    for (long long cells : {4, 5, 6, 8, 10, 12})
      samples.push_back({metric(db, "h_m", cells, 0.0), double(cells), metric(db, q, cells, 0.0)});
    const beamride::db::LeastSquaresResult ls = beamride::db::least_squares_uncertainty(samples);
    ASSERT_FALSE(ls.no_estimate);
    EXPECT_EQ(row.at("fit"), beamride::db::to_string(ls.chosen.expansion));
    EXPECT_NEAR(row.at("p_observed").get<double>(), ls.order_fit.p, 1e-9 * std::abs(ls.order_fit.p));
    EXPECT_NEAR(row.at("phi0").get<double>(), ls.chosen.phi0, 1e-9 * std::abs(ls.chosen.phi0));
    EXPECT_NEAR(row.at("sigma").get<double>(), ls.chosen.sigma, 1e-9 * std::abs(ls.chosen.sigma));
    EXPECT_EQ(row.at("safety_factor").get<double>(), ls.safety_factor);
    EXPECT_NEAR(row.at("u_fine").get<double>(), ls.levels.front().u, 1e-9 * std::abs(ls.levels.front().u));
    EXPECT_TRUE(row.at("no_estimate").is_null());
  }
  // without the other study: four grids
  r = run_beamride(
      {"convergence", "--from-study", "tiny", "--db", "r.db", "--format", "json", "--table", "least_squares"},
      t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out).at(0).at("grids"), 4);
  // --min-cells 5 leaves out the 4-cell grid: three grids, no least-squares estimate, one triplet
  r = run_beamride({"convergence", "--from-study", "tiny", "--db", "r.db", "--format", "json", "--table",
                    "least_squares", "--min-cells", "5"},
                   t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out).at(0).at("no_estimate"), "fewer than four grids (3)");
  EXPECT_NE(r.err.find("1 on grids of fewer than 5 cells per radius left out"), std::string::npos) << r.err;
  r = run_beamride(
      {"convergence", "--from-study", "tiny", "--db", "r.db", "--format", "json", "--min-cells", "5"},
      t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out).size(), 2u);  // one triplet per quantity
  for (const char* bad : {"other", "tiny", "nope", "tiny-pulse"}) {
    SCOPED_TRACE(bad);
    r = run_beamride({"convergence", "--from-study", "tiny", "--db", "r.db", "--also-study", bad}, t.path);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("--also-study"), std::string::npos) << r.err;
  }

  // the report: the convergence section's second table, and the pulse at 8 cells quoted with the
  // least-squares U of the 8-cell grid
  r = run_beamride({"report", "tiny", "tiny-pulse", "--db", "r.db", "--format", "md", "-o", "r.md",
                    "--uncertainty-from", "tiny"},
                   t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string md = read_file(t.path / "r.md");
  EXPECT_NE(md.find("Least-squares uncertainty per quantity (Eca &amp; Hoekstra 2014)"), std::string::npos)
      << md;
  EXPECT_NE(md.find("least squares over the 4-5-6-8-cell grids"), std::string::npos) << md;
}

TEST(ConvergenceCli, AeroBaseCaseShiftsTheDownstreamMargin) {
  TempDir t;
  const json s = {{"name", "aero"},
                  {"kind", "convergence"},
                  {"base_kind", "aero"},
                  {"case",
                   {{"vehicle", "type200"},
                    {"mach", 0.5},
                    {"alpha_deg", 0},
                    {"threads", 1},
                    {"duration_lengths", 2},
                    {"average_lengths", 1},
                    {"domain", {{"lateral", 2}, {"upstream", 2}, {"downstream", 3}}}}},
                  {"resolutions", {3, 4, 5}},
                  {"lattice_shifts", {0, 0.5}},
                  {"quantities", {"CD"}}};
  write_file(t.path / "s.json", s.dump());
  auto r = run_beamride({"run", "s.json", "--db", "r.db", "--jobs", "2"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(sql_text(t.path / "r.db",
                     "SELECT json_extract(params, '$.case.domain.downstream') FROM runs WHERE "
                     "json_extract(params, '$.case.resolution') = 4 AND "
                     "json_extract(params, '$.lattice_shift_cells') = 0.5"),
            "3.125");
  r = run_beamride({"convergence", "--from-study", "aero", "--db", "r.db", "--format", "json"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json rows = json::parse(r.out);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("quantity"), "CD");
  EXPECT_EQ(rows[0].at("cells1"), 5.0);
}

TEST(ConvergenceCli, BadStudiesExitTwoNamingTheFieldAndWriteNothing) {
  struct Case {
    std::string name, field, expect;
    std::function<void(json&)> edit;
  };
  const std::vector<Case> cases = {
      {"two grids", "/resolutions", "at least 3",
       [](json& s) {
         s["resolutions"] = {4, 8};
       }},
      {"not increasing", "/resolutions/2", "strictly increasing",
       [](json& s) {
         s["resolutions"] = {4, 8, 8};
       }},
      {"preset below a number", "/resolutions/1", "strictly increasing",
       [](json& s) {
         s["resolutions"] = {20, "coarse", 32};
       }},
      {"unknown quantity", "/quantities/0", "did you mean \"dU_x_mps\"",
       [](json& s) { s["quantities"] = {"dU_x_mp"}; }},
      {"a horizon the pulse does not record", "/quantities/1", "a numeric metric",
       [](json& s) {
         s["quantities"] = {"dU_at_5tstar_x_mps", "dU_at_7tstar_x_mps"};
       }},
      {"text quantity", "/quantities/1", "a text metric",
       [](json& s) {
         s["quantities"] = {"kb_NsJ", "mode"};
       }},
      {"other base kind", "/base_kind", "single_pulse", [](json& s) { s["base_kind"] = "flight"; }},
      {"resolution in the case", "/case/resolution", "the study's resolutions set it",
       [](json& s) { s["case"]["resolution"] = 8; }},
      {"bad case field", "/case/offset_y", "", [](json& s) { s["case"]["offset_y"] = 0.01; }},
      {"shift of a whole cell", "/lattice_shifts/1", "",
       [](json& s) {
         s["lattice_shifts"] = {0, 1};
       }},
      {"uncertainty neither celik nor least_squares", "/uncertainty", "",
       [](json& s) { s["uncertainty"] = "gci"; }},
      {"matrix", "/matrix", "no matrix",
       [](json& s) {
         s["matrix"] = {{"quantities", {json::array({"kb_NsJ"})}}};
       }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    TempDir t;
    json s = tiny_pulse_study();
    c.edit(s);
    write_file(t.path / "s.json", s.dump());
    for (const char* command : {"validate", "run"}) {
      const auto r = command == std::string("run") ? run_beamride({"run", "s.json", "--db", "r.db"}, t.path)
                                                   : run_beamride({"validate", "s.json"}, t.path);
      EXPECT_EQ(r.status, 2) << command << "\n" << r.err;
      EXPECT_NE(r.err.find(c.field), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    }
    EXPECT_FALSE(fs::exists(t.path / "r.db"));
  }
  // NaN is not JSON: refused by the loader, naming where it stands
  TempDir t;
  std::string text = tiny_pulse_study().dump();
  text.replace(text.find("[0,0.5]"), 7, "[0,NaN]");
  write_file(t.path / "s.json", text);
  const auto r = run_beamride({"run", "s.json", "--db", "r.db"}, t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("/lattice_shifts/1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("NaN"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "r.db"));
}

TEST(ConvergenceCli, CommandRefusesWhatIsNotAConvergenceStudy) {
  TempDir t;
  write_file(t.path / "s.json",
             R"({"name": "sc", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1})");
  auto r = run_beamride({"run", "s.json", "--db", "r.db"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_beamride({"convergence", "--from-study", "sc", "--db", "r.db"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("a study of kind convergence"), std::string::npos) << r.err;
  r = run_beamride({"convergence", "--from-study", "nope", "--db", "r.db"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--from-study"), std::string::npos) << r.err;
  r = run_beamride({"convergence", "--from-study", "sc", "--db", "r.db", "--format", "xml"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--format"), std::string::npos) << r.err;
  r = run_beamride({"convergence", "--from-study", "sc", "--db", "missing.db"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(fs::exists(t.path / "missing.db"));
}

}  // namespace

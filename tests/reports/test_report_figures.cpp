// Figures that say something: what the curves of a figure differ in names them and what they share
// goes to the caption (split_parameters), a figure whose data are all zero is left out with a line
// saying why, force histories on a log time axis, fits with their residuals and the paper's values
// beside beamride's, and the figures as files (names, data as CSV). The pulse sweep is a fixture
// written through db::Writer (tests/support/cli_helpers.hpp): exact k_b and Dt_b0 by construction.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "db/query.hpp"
#include "db/writer.hpp"
#include "reports/paper.hpp"
#include "reports/report.hpp"
#include "studies/contract/kind.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"
#include "tests/support/cli_helpers.hpp"

using namespace beamride;
using nlohmann::json;
using reports::Report;

namespace {

Report sweep_report(bool off_axis, double mass_kg = 0.0325) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("beamride-figures-" + std::to_string(::getpid()) + (off_axis ? "-off" : "-on"));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  beamride::testing::write_pulse_sweep(dir / "r.db", off_axis, mass_kg);
  const db::ReadOnlyDatabase db((dir / "r.db").string());
  Report r = reports::build_report(db, {"sweep"}, [](const std::string& kind) {
    const studies::StudyKind* k = studies::find_kind(kind);
    return k ? &k->quantities() : nullptr;
  });
  std::filesystem::remove_all(dir);
  return r;
}

const reports::Section& pulse_section(const Report& r) {
  for (const auto& s : r.sections)
    if (s.title.starts_with("sweep: coupled single pulses")) return s;
  throw std::runtime_error("no pulse section");
}

const reports::Figure* figure(const reports::Section& s, const std::string& prefix) {
  for (const auto& f : s.figures)
    if (f.title.starts_with(prefix)) return &f;
  return nullptr;
}

bool says(const reports::Section& s, const std::string& text) {
  for (const auto& p : s.paragraphs)
    if (p.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(SplitParameters, TheVaryingNameTheCurvesTheSharedGoToTheCaption) {
  const auto s = reports::split_parameters({{{"m", "32.5 g"}, {"E", "E = 100 J"}, {"y", "y = 0 mm"}},
                                            {{"m", "32.5 g"}, {"E", "E = 200 J"}, {"y", "y = 0 mm"}}});
  EXPECT_EQ(s.labels, (std::vector<std::string>{"E = 100 J", "E = 200 J"}));
  EXPECT_EQ(s.varying, std::vector<std::string>{"E"});
  EXPECT_EQ(s.shared, "32.5 g, y = 0 mm");
  EXPECT_EQ(s.legend_title(), "E");
  EXPECT_EQ(s.shared_sentence("runs"), "All runs: 32.5 g, y = 0 mm.");
  // A parameter one item lacks differs; empty texts (no variant) name nothing.
  const auto t = reports::split_parameters(
      {{{"variant", ""}, {"M", "M 2"}}, {{"variant", ""}, {"M", "M 2"}, {"x", "x = 1"}}});
  EXPECT_EQ(t.varying, std::vector<std::string>{"x"});
  EXPECT_EQ(t.labels, (std::vector<std::string>{"", "x = 1"}));
  EXPECT_EQ(t.shared, "M 2");
  // Nothing varies: no label, the fallback legend title.
  const auto one = reports::split_parameters({{{"E", "E = 1 J"}}});
  EXPECT_EQ(one.labels, std::vector<std::string>{""});
  EXPECT_EQ(one.legend_title("run"), "run");
}

TEST(SplitParameters, SlugsAreStableFileNames) {
  EXPECT_EQ(reports::slug("Fig. 2b: thrust history"), "fig-2b-thrust-history");
  EXPECT_EQ(reports::slug("  dU_x (m/s) -- ΔΩ "), "du-x-m-s");
  EXPECT_EQ(reports::slug("!!!"), "figure");
  EXPECT_LE(reports::slug(std::string(200, 'a')).size(), 80u);
  EXPECT_FALSE(reports::nonzero({0.0, -0.0, 1e-13}, 1.0));  // rounding against 1e-9 of the scale
  EXPECT_TRUE(reports::nonzero({0.0, 2e-9}, 1.0));
}

// The on-axis sweep: no lateral figure and the line that says why; the legends name only the energy.
TEST(PulseReport, AnOnAxisSweepHasNoLateralFigureAndItsLegendsNameOnlyTheEnergy) {
  const Report r = sweep_report(false);
  const auto& s = pulse_section(r);
  EXPECT_EQ(figure(s, "Fig. 1b"), nullptr);
  EXPECT_EQ(figure(s, "Fig. 1c"), nullptr);
  EXPECT_TRUE(says(s, "Not drawn: Fig. 1b, the lateral velocity increment"))
      << "the reason for leaving it out";
  EXPECT_TRUE(says(s, "Not drawn: Fig. 1c, the pitch-rate increment"));
  const reports::Figure* f1a = figure(s, "Fig. 1a");
  ASSERT_NE(f1a, nullptr);
  std::set<std::string> names;
  for (const auto& v : f1a->vega_lite.at("data").at("values")) names.insert(v.at("run").get<std::string>());
  EXPECT_EQ(names, (std::set<std::string>{"E = 100 J", "E = 200 J"}));
  EXPECT_EQ(f1a->vega_lite.at("encoding").at("color").at("title"), "E");
  EXPECT_EQ(f1a->vega_lite.at("encoding").at("color").at("legend").at("labelLimit"), 0);  // never cut
  EXPECT_NE(f1a->caption.find("All runs: 32.5 g, y = 0 mm, tilt = 0 deg, coarse resolution."),
            std::string::npos)
      << f1a->caption;
}

TEST(PulseReport, AnOffAxisSweepDrawsTheLateralFigures) {
  const Report r = sweep_report(true);
  const auto& s = pulse_section(r);
  EXPECT_NE(figure(s, "Fig. 1b"), nullptr);
  EXPECT_NE(figure(s, "Fig. 1c"), nullptr);
  EXPECT_FALSE(says(s, "Not drawn: Fig. 1b"));
  // y is shared (5 mm in both runs), so still only E names the curves
  EXPECT_NE(figure(s, "Fig. 1b")->caption.find("y = 5 mm"), std::string::npos);
}

// The thrust history on log time keeps the blast's first microsecond; the fits show their residuals
// and the paper's values stand beside beamride's with the difference.
TEST(PulseReport, ThrustOnLogTimeFitsWithResidualsAndThePaperBeside) {
  const Report r = sweep_report(false);
  const auto& s = pulse_section(r);
  const reports::Figure* f2b = figure(s, "Fig. 2b");
  ASSERT_NE(f2b, nullptr);
  const json& thrust = f2b->vega_lite.at("vconcat").at(0);
  EXPECT_EQ(thrust.at("encoding").at("x").at("scale").at("type"), "log");
  double first = INFINITY;
  for (const auto& v : thrust.at("data").at("values")) first = std::min(first, v.at("t_us").get<double>());
  EXPECT_DOUBLE_EQ(first, 1.0);  // the fixture's first sample, 1 us: the peak is on the axis
  // the running impulse reaches 1 of the final by construction at the last sample
  const json& running = f2b->vega_lite.at("vconcat").at(1).at("data").at("values");
  EXPECT_DOUBLE_EQ(running.back().at("value").get<double>(), 1.0);
  const reports::Figure* f2a = figure(s, "Fig. 2a");
  ASSERT_NE(f2a, nullptr);
  // residuals of I = k_b E: zero, as the fixture's impulse is exactly k_b E (1e-12: rounding of the fit)
  for (const auto& v : f2a->vega_lite.at("vconcat").at(1).at("layer").at(0).at("data").at("values"))
    EXPECT_NEAR(v.at("impulse_residual_pct").get<double>(), 0.0, 1e-10);
  const reports::Table* paper = nullptr;
  for (const auto& t : s.tables)
    if (t.title == "Beside the paper") paper = &t;
  ASSERT_NE(paper, nullptr);
  ASSERT_EQ(paper->rows.size(), 3u);
  // k_b: 1.0e-4 fitted against the paper's 1.1e-4 (Fig. 2a): relative difference -1/11
  EXPECT_EQ(db::to_text(paper->rows[0][0]), "k_b");
  EXPECT_DOUBLE_EQ(db::to_double(paper->rows[0][1]), 1.1e-4);
  EXPECT_NEAR(db::to_double(paper->rows[0][2]), 1.0e-4, 1e-16);
  EXPECT_NEAR(db::to_double(paper->rows[0][3]), -1.0 / 11.0, 1e-12);
  // Dt_b0: the fixture's 1 ms is Eq. 31 exactly, the paper's about 1000 us: no difference
  EXPECT_NEAR(db::to_double(paper->rows[1][2]), 1000.0, 1e-9);
  EXPECT_NEAR(db::to_double(paper->rows[1][3]), 0.0, 1e-12);
  // u_lim by Eq. 34 from the fitted values: sqrt(k_b E0 / (Dt_b0 rho S0 C_D / 2)) with 1.0e-4, 1 ms, 420 J,
  // 1.0 kg/m3, pi 0.0612^2 m2, 0.731 is 98.82 m/s; the paper's own 1.1e-4 gives 103.6 m/s, its 104 to
  // 0.4 % (it rounds): the same formula as the paper's within its rounding
  EXPECT_EQ(db::to_text(paper->rows[2][0]), "u_lim (Eq. 34)");
  EXPECT_NEAR(db::to_double(paper->rows[2][2]),
              std::sqrt(1.0e-4 * 420 / (1e-3 * 0.5 * M_PI * 0.0612 * 0.0612 * 0.731)), 1e-9);
  EXPECT_NEAR(reports::paper::limit_velocity(1.1e-4, 1e-3, 420) / 104, 1.0, 0.005);
}

// A 1-kg vehicle's pulse energy beside Eq. 24's 1.3e4 J (paper-fig1's scaled vehicles); none for the
// 32.5-g reference.
TEST(PulseReport, ScaledVehicleEnergiesBesideEqs23To24) {
  auto energy_rows = [](const Report& r) {
    std::vector<std::vector<db::Value>> rows;
    for (const auto& t : pulse_section(r).tables)
      if (t.title == "Beside the paper")
        for (const auto& row : t.rows)
          if (db::to_text(row[0]).starts_with("E of ")) rows.push_back(row);
    return rows;
  };
  EXPECT_TRUE(energy_rows(sweep_report(false)).empty());
  const auto rows = energy_rows(sweep_report(false, 1.0));
  ASSERT_EQ(rows.size(), 2u);  // the fixture's 100 and 200 J at 1 kg
  EXPECT_DOUBLE_EQ(db::to_double(rows[0][1]), 1.3e4);
  EXPECT_DOUBLE_EQ(db::to_double(rows[0][2]), 100.0);
  EXPECT_NEAR(db::to_double(rows[0][3]), 100.0 / 1.3e4 - 1, 1e-15);
  EXPECT_EQ(db::to_text(rows[0][5]), "Eqs. 24, 37");
}

// One run per variant has no spread: its values, and the caption says why.
TEST(PulseReport, RunSummaryOfOneRunPerVariantHasNoSpreadTable) {
  const auto dir = std::filesystem::temp_directory_path() / ("beamride-one-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    db::Writer w((dir / "r.db").string());
    const auto sid = w.open_study({"one", "toy_kind", "", "one.json", "abc", "{}"}, false);
    const auto run = w.begin_run(sid, {"k1", 1, "a", 1, "{}", {}, "abc", "w"});
    w.finish_run(run, "complete", "", 0.5, {{"x", 3.0, std::nullopt}});
  }
  const db::ReadOnlyDatabase db((dir / "r.db").string());
  const Report r = reports::build_report(db, {"one"});
  ASSERT_EQ(r.sections.size(), 1u);
  const auto& t = r.sections[0].tables.at(1);
  EXPECT_EQ(t.title, "Metrics of the complete runs (one run per variant)");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"variant", "metric", "value"}));
  EXPECT_EQ(t.rows.at(0).at(2), db::Value(3.0));
  EXPECT_NE(t.caption.find("n = 1"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// Figures as files: one name per figure, made of the section's and the figure's titles, unique, the
// title set in the spec, and every inline data row in the CSV.
TEST(FigureFiles, NamesTitlesAndData) {
  const Report r = sweep_report(false);
  const auto files = reports::figure_files(r);
  std::size_t figures = 0;
  for (const auto& s : r.sections) figures += s.figures.size();
  ASSERT_EQ(files.size(), figures);
  std::set<std::string> names;
  for (const auto& f : files) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    EXPECT_EQ(f.spec.at("title").at("text"), f.title);
    EXPECT_EQ(f.name, reports::slug(f.section) + "--" + reports::slug(f.title));
  }
  const auto it =
      std::find_if(files.begin(), files.end(), [](const auto& f) { return f.title.starts_with("Fig. 1a"); });
  ASSERT_NE(it, files.end());
  // header + one line per value (one data set: no "dataset" column)
  const std::size_t rows = it->spec.at("data").at("values").size();
  EXPECT_EQ(static_cast<std::size_t>(std::count(it->csv.begin(), it->csv.end(), '\n')), rows + 1);
  EXPECT_TRUE(it->csv.starts_with("quantity,run,t_us,tstar,value\n")) << it->csv.substr(0, 80);
  // Fig. 2a has its points and its fit: several data sets, numbered
  const auto f2a =
      std::find_if(files.begin(), files.end(), [](const auto& f) { return f.title.starts_with("Fig. 2a"); });
  ASSERT_NE(f2a, files.end());
  EXPECT_TRUE(f2a->csv.starts_with("dataset,")) << f2a->csv.substr(0, 80);
  EXPECT_NE(reports::figure_index_csv(files).find(it->name + ".svg,"), std::string::npos);
  // the Markdown report gives each figure's caption too (what the runs share), as the HTML does
  EXPECT_NE(reports::render_markdown(r).find("plotted in the HTML report) All runs: 32.5 g"),
            std::string::npos);
}

// Grid uncertainty (docs/convergence.md#grid-uncertainty-in-the-reports) on the fixture of
// tests/support/cli_helpers.hpp (write_uncertainty_fixture): "conv" judges the 420-J on-axis pulse at
// 24-64 cells with k_b = kb0 + C h^2 exactly and an oscillating dU_x; "sweep" reports 100 and 420 J at
// 48 cells, "sweep40" the same at 40.
namespace {

struct UncertaintyFixture {
  std::filesystem::path dir;
  UncertaintyFixture() {
    dir = std::filesystem::temp_directory_path() / ("beamride-uncertainty-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    beamride::testing::write_uncertainty_fixture(dir / "u.db");
  }
  ~UncertaintyFixture() { std::filesystem::remove_all(dir); }
  Report report(const std::vector<std::string>& studies, const std::vector<std::string>& from = {}) const {
    const db::ReadOnlyDatabase db((dir / "u.db").string());
    reports::ReportOptions o;
    o.declared = [](const std::string& kind) {
      const studies::StudyKind* k = studies::find_kind(kind);
      return k ? &k->quantities() : nullptr;
    };
    o.case_key = [](const std::string& kind, const json& params) -> std::optional<json> {
      if (kind == "single_pulse") return studies::pulse_physics_key(params);
      return std::nullopt;
    };
    o.uncertainty_from = from;
    return reports::build_report(db, studies, o);
  }
};

const reports::Section& section_of(const Report& r, const std::string& prefix) {
  for (const auto& s : r.sections)
    if (s.title.starts_with(prefix)) return s;
  throw std::runtime_error("no section " + prefix);
}

const reports::Table* table_of(const reports::Section& s, const std::string& title) {
  for (const auto& t : s.tables)
    if (t.title == title) return &t;
  return nullptr;
}

std::size_t column(const reports::Table& t, const std::string& name) {
  const auto it = std::find(t.columns.begin(), t.columns.end(), name);
  if (it == t.columns.end()) throw std::runtime_error("no column " + name);
  return std::size_t(it - t.columns.begin());
}

// The exact U of the fixture's k_b at 48 cells: the middle grid of the 64-48-32 triplet, GCI32 |phi2|
// = 1.25 C h48^2 for an exact h^2 law (tests/db/test_grid_convergence.cpp); the order comes back to
// 1e-10, so 1e-9 relative.
constexpr double kH48 = 0.05 / 48;
const double kKb48 = beamride::testing::kUncertaintyKb0 + beamride::testing::kUncertaintyKbC * kH48 * kH48;
const double kU48 = 1.25 * beamride::testing::kUncertaintyKbC * kH48 * kH48;

}  // namespace

// The 420-J run at 48 cells is the case of "conv" (its base case names no energy: the vehicle file's
// 420 J, which the run recorded) on one of its grids: k_b +- GCI32 |phi2| and dU_x +- the half range
// (1.01 - 0.98)/2 of the oscillating 64-48-32 triplet, each with the triplet, the grid and the study.
// The 100-J run is another case: no row. "other" (300 J) and "partial" (incomplete) cover nothing.
TEST(GridUncertaintyReport, TheRunOnAStudyGridShowsPlusMinusAndTheGrid) {
  const UncertaintyFixture f;
  const Report r = f.report({"sweep"});
  ASSERT_EQ(r.grid_studies.size(), 2u);  // conv and other; partial is not complete
  const reports::Table* t = table_of(section_of(r, "sweep: coupled"), "Grid uncertainty");
  ASSERT_TRUE(t);
  ASSERT_EQ(t->rows.size(), 2u);  // kb_NsJ and dU_x_mps of the 420-J run
  const auto& kb = t->rows[0];
  EXPECT_EQ(db::to_text(kb[column(*t, "quantity")]), "kb_NsJ");
  EXPECT_NE(db::to_text(kb[column(*t, "run")]).find("E = 420 J"), std::string::npos);
  EXPECT_NEAR(db::to_double(kb[column(*t, "value")]), kKb48, 1e-15 * kKb48);
  EXPECT_NEAR(db::to_double(kb[column(*t, "U")]), kU48, 1e-9 * kU48);
  EXPECT_EQ(db::to_text(kb[column(*t, "value +- U")]), reports::plus_minus(kKb48, kU48));
  EXPECT_EQ(reports::plus_minus(kKb48, kU48), "9.043e-5 ± 0.054e-5");  // U to two figures
  EXPECT_EQ(reports::plus_minus(9.54e-5, 0.52e-5), "9.54e-5 ± 0.52e-5");
  EXPECT_EQ(reports::plus_minus(1.148, 0.067), "1.148 ± 0.067");
  EXPECT_EQ(reports::plus_minus(6060, 526), "6060 ± 526");
  EXPECT_EQ(db::to_text(kb[column(*t, "from")]),
            "monotone 32-48-64-cell triplet (middle grid, GCI32), study conv");
  const auto& du = t->rows[1];
  EXPECT_EQ(db::to_text(du[column(*t, "quantity")]), "dU_x_mps");
  EXPECT_NEAR(db::to_double(du[column(*t, "U")]), 0.015, 1e-12);
  EXPECT_EQ(db::to_text(du[column(*t, "value +- U")]), "1.010 ± 0.015");
  EXPECT_EQ(db::to_text(du[column(*t, "from")]),
            "oscillatory 32-48-64-cell triplet (middle grid), study conv");
}

// 40 cells is not one of "conv"'s grids: the run says so and gives no U, in the table and in Fig. 2a.
TEST(GridUncertaintyReport, ARunOnAnotherGridHasNone) {
  const UncertaintyFixture f;
  const Report r = f.report({"sweep40"});
  const reports::Section& s = section_of(r, "sweep40: coupled");
  const reports::Table* t = table_of(s, "Grid uncertainty");
  ASSERT_TRUE(t);
  ASSERT_EQ(t->rows.size(), 2u);
  for (const auto& row : t->rows) {
    EXPECT_EQ(row[column(*t, "U")], db::Value(nullptr));
    EXPECT_EQ(db::to_text(row[column(*t, "from")]),
              "no uncertainty for this grid (study conv covers 24/32/48/64)");
  }
  const reports::Figure* f2a = figure(s, "Fig. 2a");
  ASSERT_TRUE(f2a);
  EXPECT_EQ(f2a->vega_lite.dump().find("errorbar"), std::string::npos);
}

// Fig. 2a: an errorbar layer on the 420-J point, I +- U_kb E with I = k_b E, none on the 100-J point
// (no study of its case), no band on the fit (it needs every run's U); the beside-the-paper table
// gives the run's k_b +- U and its difference to the paper's 1.1e-4 +- U/1.1e-4.
TEST(GridUncertaintyReport, Fig2aErrorbarAndBesideThePaper) {
  const UncertaintyFixture f;
  const Report r = f.report({"sweep"});
  const reports::Section& s = section_of(r, "sweep: coupled");
  const reports::Figure* f2a = figure(s, "Fig. 2a");
  ASSERT_TRUE(f2a);
  const json& layers = f2a->vega_lite.at("vconcat").at(0).at("layer");
  const json* bar = nullptr;
  for (const json& l : layers)
    if (l.at("mark").at("type") == "errorbar") bar = &l;
  ASSERT_TRUE(bar);
  EXPECT_EQ(bar->at("encoding").at("y").at("field"), "impulse_lo_Ns");
  EXPECT_EQ(bar->at("encoding").at("y2").at("field"), "impulse_hi_Ns");
  int with = 0;
  for (const json& p : bar->at("data").at("values")) {
    if (!p.contains("impulse_lo_Ns")) {
      EXPECT_EQ(p.at("energy_J"), 100.0);
      continue;
    }
    ++with;
    EXPECT_EQ(p.at("energy_J"), 420.0);
    EXPECT_NEAR(p.at("impulse_lo_Ns").get<double>(), 420 * (kKb48 - kU48), 1e-9 * 420 * kU48);
    EXPECT_NEAR(p.at("impulse_hi_Ns").get<double>(), 420 * (kKb48 + kU48), 1e-9 * 420 * kU48);
  }
  EXPECT_EQ(with, 1);
  for (const json& l : layers) EXPECT_NE(l.at("mark").at("type"), "area");
  EXPECT_NE(f2a->caption.find("1 of the 2 runs"), std::string::npos) << f2a->caption;
  const reports::Table* paper = table_of(s, "Beside the paper");
  ASSERT_TRUE(paper);
  ASSERT_EQ(paper->rows.size(), 4u);
  const auto& run = paper->rows[1];
  EXPECT_EQ(db::to_text(run[0]), "k_b of the run at E0");
  EXPECT_NEAR(db::to_double(run[2]), kKb48, 1e-15);
  EXPECT_EQ(db::to_text(run[column(*paper, "beamride +- U")]), reports::plus_minus(kKb48, kU48));
  EXPECT_EQ(db::to_text(run[column(*paper, "relative difference +- U")]),
            reports::plus_minus(100 * (kKb48 - 1.1e-4) / 1.1e-4, 100 * kU48 / 1.1e-4) + " %");
  EXPECT_EQ(db::to_text(run[column(*paper, "grid uncertainty")]),
            "monotone 32-48-64-cell triplet (middle grid, GCI32), study conv");
  // the fit over both energies: one run of two has a U, so none
  EXPECT_EQ(paper->rows[0][column(*paper, "beamride +- U")], db::Value(nullptr));
  EXPECT_NE(db::to_text(paper->rows[0][column(*paper, "grid uncertainty")]).find("on 1 of the 2 runs: none"),
            std::string::npos);
  // the figure's CSV carries the uncertainty columns
  const auto files = reports::figure_files(r);
  const auto csv =
      std::find_if(files.begin(), files.end(), [](const auto& x) { return x.title.starts_with("Fig. 2a"); });
  ASSERT_NE(csv, files.end());
  const std::string header = csv->csv.substr(0, csv->csv.find('\n'));
  for (const char* c : {"impulse_u_Ns", "impulse_lo_Ns", "impulse_hi_Ns", "impulse_u_from"})
    EXPECT_NE(header.find(c), std::string::npos) << header;
}

// Named studies replace the search and are checked: one that does not exist, one of another kind and
// an incomplete one are OptionErrors naming --uncertainty-from and the study; naming "other" (300 J)
// leaves the 420-J run without a study; naming "conv" gives the same rows as the search.
TEST(GridUncertaintyReport, NamedStudiesAreCheckedAndReplaceTheSearch) {
  const UncertaintyFixture f;
  for (const char* bad : {"nope", "sweep40", "partial"}) {
    try {
      f.report({"sweep"}, {bad});
      ADD_FAILURE() << bad << " accepted";
    } catch (const reports::OptionError& e) {
      EXPECT_EQ(e.option, "--uncertainty-from");
      EXPECT_NE(e.found.find(bad), std::string::npos) << e.found;
    }
  }
  const Report other = f.report({"sweep"}, {"other"});
  ASSERT_EQ(other.grid_studies.size(), 1u);
  EXPECT_TRUE(other.grid_studies[0].named);
  EXPECT_FALSE(table_of(section_of(other, "sweep: coupled"), "Grid uncertainty"));
  const Report conv = f.report({"sweep"}, {"conv"});
  const reports::Table* t = table_of(section_of(conv, "sweep: coupled"), "Grid uncertainty");
  ASSERT_TRUE(t);
  EXPECT_EQ(t->rows.size(), 2u);
}

// The convergence report: the quantity against h with an errorbar on the finest and the middle grid
// of the finest triplet (phi +- U, the numbers the other reports quote) and the fine grid's strip.
TEST(GridUncertaintyReport, ConvergenceFigureHasTheBarsOfBothGrids) {
  const UncertaintyFixture f;
  const Report r = f.report({"conv"});
  const reports::Section& s = section_of(r, "conv: grid convergence");
  const reports::Figure* kb = figure(s, "kb_NsJ against the grid spacing");
  ASSERT_TRUE(kb);
  bool errorbar = false;
  for (const json& l : kb->vega_lite.at("layer"))
    errorbar = errorbar || l.at("mark").at("type") == "errorbar";
  EXPECT_TRUE(errorbar);
  std::map<int, json> bars;
  int strips = 0;
  for (const json& v : kb->vega_lite.at("data").at("values")) {
    if (v.at("what") == "band") bars[v.at("grid").get<int>()] = v;
    if (v.at("what") == "strip") ++strips;
  }
  ASSERT_EQ(bars.size(), 2u);
  EXPECT_EQ(strips, 1);
  const double h64 = 0.05 / 64, u64 = 1.25 * beamride::testing::kUncertaintyKbC * h64 * h64;
  EXPECT_NEAR(bars[1].at("u").get<double>(), u64, 1e-9 * u64);
  EXPECT_NEAR(bars[2].at("u").get<double>(), kU48, 1e-9 * kU48);
  EXPECT_NEAR(bars[2].at("hi").get<double>() - bars[2].at("lo").get<double>(), 2 * kU48, 1e-9 * kU48);
}

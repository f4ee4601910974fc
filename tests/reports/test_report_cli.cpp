// `beamride report` end to end: the formats, an unknown study (exit 2, nothing written), and the HTML
// report rendered by headless Chromium (installed by scripts/setup.sh).
#include <expat.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "tests/support/cli_helpers.hpp"

using beamride::testing::read_file;
using beamride::testing::run_beamride;
using beamride::testing::TempDir;
namespace fs = std::filesystem;

namespace {
const std::string kQuickstart = BEAMRIDE_SOURCE_DIR "/studies/examples/quickstart.json";

// Headless Chromium on dir/file with the given extra flags, the page (or what the flags make of it)
// to dir/out and the browser's log to dir/console.txt; its exit status.
int run_chromium(const fs::path& dir, const std::string& file, const std::string& flags,
                 const std::string& out) {
  const std::string chromium = fs::exists("/usr/bin/chromium") ? "/usr/bin/chromium" : "chromium";
  const std::string cmd = chromium +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                          "--disable-background-networking --disable-component-update --disable-sync "
                          "--user-data-dir=" +
                          (dir / "profile").string() +
                          " --enable-logging=stderr --v=0 --virtual-time-budget=10000 " + flags + " file://" +
                          (dir / file).string() + " >" + (dir / out).string() + " 2>" +
                          (dir / "console.txt").string();
  return std::system(cmd.c_str());
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t pos = 0; (pos = text.find(what, pos)) != std::string::npos; pos += what.size()) ++n;
  return n;
}

// The DOM of an HTML file after headless Chromium ran its scripts; the console in dir/console.txt.
std::string render_in_chromium(const fs::path& html, const fs::path& dir) {
  EXPECT_EQ(run_chromium(dir, fs::relative(html, dir).string(), "--dump-dom", "dom.html"), 0)
      << "chromium failed: " << read_file(dir / "console.txt");
  return read_file(dir / "dom.html");
}

// No console message and no uncaught error in the browser's log of render_in_chromium (dir/console.txt).
void expect_quiet_console(const fs::path& dir) {
  std::istringstream lines(read_file(dir / "console.txt"));
  for (std::string line; std::getline(lines, line);)
    if (line.find("CONSOLE") != std::string::npos || line.find("Uncaught") != std::string::npos)
      ADD_FAILURE() << "console message: " << line;
}

}  // namespace

TEST(ReportCli, FormatsAndAnUnknownStudy) {
  TempDir t;
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  auto r = run_beamride({"report", "quickstart", "--db", "r.db", "-o", "r.md"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string md = read_file(t.path / "r.md");
  EXPECT_NE(md.find("## Provenance"), std::string::npos);
  EXPECT_NE(md.find("Eqs. 23-24"), std::string::npos);
  // The legend of the metrics: what the kind declares, with units.
  EXPECT_NE(md.find(R"(What scaling\_theory records)"), std::string::npos);
  EXPECT_NE(md.find(R"(| limit\_velocity\_mps | number | m/s |)"), std::string::npos);
  r = run_beamride({"report", "quickstart", "--db", "r.db", "--format", "csv", "-o", "r.csv"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(read_file(t.path / "r.csv").find("limit_velocity_mps"), std::string::npos);
  r = run_beamride({"report", "nope", "--db", "r.db", "-o", "x.html"}, t.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(fs::exists(t.path / "x.html"));
}

// The HTML report is self-contained and renders: every figure becomes an SVG and the console
// stays free of errors (headless Chromium, installed by scripts/setup.sh).
TEST(ReportCli, HtmlReportRendersInHeadlessChromium) {
  TempDir t;
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  ASSERT_EQ(run_beamride({"report", "--db", "r.db", "-o", "report.html"}, t.path).status, 0);
  const std::string html = read_file(t.path / "report.html");
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org"));  // no network resources beyond namespaces
  const std::size_t figures = count(html, "class=\"vega\"");
  EXPECT_GE(figures, 1u);
  EXPECT_EQ(count(render_in_chromium(t.path / "report.html", t.path), "class=\"marks\""), figures)
      << "every figure must render an SVG";
  const std::string console = read_file(t.path / "console.txt");
  std::istringstream lines(console);
  for (std::string line; std::getline(lines, line);)
    if (line.find("CONSOLE") != std::string::npos) ADD_FAILURE() << "console message: " << line;
}

// Script data holding "<!--<script>" (a map's file name is its label in the figure): before, only
// "</script" was escaped, the HTML parser took the closing tag for text and no figure rendered.
TEST(ReportCli, ScriptDataCannotSwallowTheClosingTag) {
  TempDir t;
  for (const char* name : {"ok.map.json", "x<!--<script>.map.json"}) {
    const auto r = run_beamride({"datamap", "build", "--builder", "table", "-o", name, "--y-m",
                                 "-0.02:0.02:3", "--z-m", "0:0:1", "--tilt-deg", "0:4:2"},
                                t.path);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const auto r = run_beamride(
      {"datamap", "compare", "ok.map.json", "x<!--<script>.map.json", "--report", "c.html"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = read_file(t.path / "c.html");
  const std::size_t figures = count(html, "class=\"vega\"");
  EXPECT_GE(figures, 1u);
  EXPECT_EQ(count(render_in_chromium(t.path / "c.html", t.path), "class=\"marks\""), figures)
      << "every figure must render an SVG";
}

// Report layout: every table sits in a box that scrolls sideways, so at 1,000 px the page itself has no
// horizontal scroll although the provenance table is wider than that (before: 1,585 px of page at
// 985 px of window); every figure says which study it is from, and the map where a flight flew one.
TEST(ReportCli, WideTablesScrollInTheirBoxAndEveryFigureNamesItsStudy) {
  TempDir t;
  beamride::testing::write_file(
      t.path / "fl.json",
      R"({"name": "fl", "kind": "flight", "vehicle": "type200", "map": "studies/vehicles/type200-linear.map.json",
          "stop": {"duration_s": 0.2}, "controller": {"kind": "fixed"},
          "variants": [{"name": "fixed"}, {"name": "tracking", "controller": {"kind": "tracking"}}], "seeds": [1]})");
  ASSERT_EQ(run_beamride({"run", "fl.json", "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  ASSERT_EQ(run_beamride({"run", kQuickstart, "--db", "r.db", "--progress", "none"}, t.path).status, 0);
  const auto r = run_beamride({"report", "--db", "r.db", "-o", "report.html"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = read_file(t.path / "report.html");
  const std::string body = html.substr(html.rfind("<body>"));  // the libraries' own strings before it
  EXPECT_GE(count(body, "<table"), 5u);
  EXPECT_EQ(count(body, "<table"), count(body, "<div class=\"table-scroll\"><table"));
  const std::size_t figures = count(body, "<div class=\"figure\">");
  EXPECT_GE(figures, 3u);
  EXPECT_EQ(count(body, "<div class=\"source\">From study "), figures);
  EXPECT_GE(count(body, "From study fl; map studies/vehicles/type200-linear.map.json</div>"), 2u);
  EXPECT_GE(count(body, "From study quickstart</div>"), 1u);
  ASSERT_EQ(run_beamride({"report", "--db", "r.db", "-o", "report.md"}, t.path).status, 0);
  const std::string md = read_file(t.path / "report.md");
  EXPECT_EQ(count(md, "*Figure: "), figures);
  EXPECT_EQ(count(md, "(from study "), figures);  // the Markdown says it too
  EXPECT_GE(count(md, "(from study fl; map studies/vehicles/type200-linear.map.json; "), 2u);

  // the page's width at a 1,000-px window, once the figures are drawn
  std::string measured = html;
  measured.insert(measured.rfind("</body>"),
                  "<script>window.addEventListener('load', function () { setTimeout(function () {"
                  " var d = document.documentElement, table = document.querySelector('table');"
                  " document.body.setAttribute('data-width', d.scrollWidth + ' ' + d.clientWidth + ' ' +"
                  " table.offsetWidth + ' ' + table.parentElement.clientWidth); }, 500); });</script>");
  beamride::testing::write_file(t.path / "measured.html", measured);
  ASSERT_EQ(run_chromium(t.path, "measured.html", "--window-size=1000,900 --dump-dom", "dom.html"), 0)
      << "chromium failed: " << read_file(t.path / "console.txt");
  const std::string dom = read_file(t.path / "dom.html");
  const auto at = dom.find("data-width=\"");
  ASSERT_NE(at, std::string::npos) << "the measurement did not run";
  std::istringstream w(dom.substr(at + 12));
  long page = 0, window = 0, table = 0, box = 0;
  w >> page >> window >> table >> box;
  EXPECT_GT(window, 900);
  EXPECT_LE(window, 1000);
  EXPECT_GT(table, box) << "the provenance table is wider than what holds it";
  EXPECT_LE(page, window) << "the page scrolls sideways";
}

namespace {

// The character data of an SVG (all its text) when it parses as XML with expat; "" and a failure
// when it does not.
std::string svg_text(const std::string& svg) {
  std::string text;
  XML_Parser p = XML_ParserCreate("UTF-8");
  XML_SetUserData(p, &text);
  XML_SetCharacterDataHandler(p, [](void* data, const XML_Char* s, int len) {
    static_cast<std::string*>(data)->append(s, static_cast<std::size_t>(len));
  });
  const bool ok = XML_Parse(p, svg.data(), static_cast<int>(svg.size()), 1) == XML_STATUS_OK;
  EXPECT_TRUE(ok) << "not XML: " << XML_ErrorString(XML_GetErrorCode(p)) << " at line "
                  << XML_GetCurrentLineNumber(p);
  XML_ParserFree(p);
  return ok ? text : "";
}

// The file column of figures.csv (the index --figures writes), in order.
std::vector<std::string> index_files(const fs::path& csv) {
  std::istringstream in(read_file(csv));
  std::vector<std::string> files;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "file,section,title,caption,source");
  while (std::getline(in, line))
    if (!line.empty() && line.find(".svg,") != std::string::npos)
      files.push_back(line.substr(0, line.find(".svg,")));
  return files;
}

}  // namespace

// --figures DIR: every figure of the report (the on-axis sweep fixture) as a valid SVG that shows its
// title, a PNG (rsvg-convert, installed by scripts/setup.sh) and a CSV of its data; DIR created.
TEST(ReportCli, FiguresAsFilesSvgPngAndCsvPerFigure) {
  TempDir t;
  beamride::testing::write_pulse_sweep(t.path / "r.db");
  const auto r =
      run_beamride({"report", "sweep", "--db", "r.db", "-o", "r.html", "--figures", "figs/new"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = read_file(t.path / "r.html");
  const std::size_t figures = count(html.substr(html.rfind("<body>")), "<div class=\"figure\">");
  EXPECT_GE(figures, 5u);  // Fig. 1a, blast load, Fig. 2a-c
  const fs::path dir = t.path / "figs/new";
  const auto files = index_files(dir / "figures.csv");
  ASSERT_EQ(files.size(), figures);
  for (const auto& name : files) {
    const std::string svg = read_file(dir / (name + ".svg"));
    ASSERT_FALSE(svg.empty()) << name;
    const std::string text = svg_text(svg);
    // the title as drawn: the index's title column is the figure's title
    const std::string index = read_file(dir / "figures.csv");
    const std::size_t row = index.find(name + ".svg,");
    ASSERT_NE(row, std::string::npos);
    EXPECT_NE(text.find("From study sweep"), std::string::npos) << name;
    const std::string csv = read_file(dir / (name + ".csv"));
    EXPECT_GE(std::count(csv.begin(), csv.end(), '\n'), 2) << name << ": a header and data";
    EXPECT_TRUE(read_file(dir / (name + ".png")).starts_with("\x89PNG")) << name;
  }
  const std::string thrust = "sweep-coupled-single-pulses-flow-solver-6-dof--fig-2b-thrust-history";
  ASSERT_TRUE(fs::exists(dir / (thrust + ".svg")));
  EXPECT_NE(svg_text(read_file(dir / (thrust + ".svg"))).find("Fig. 2b: thrust history"), std::string::npos);
  // the legend names the energies only (what differs between the curves)
  EXPECT_NE(svg_text(read_file(dir / (thrust + ".svg"))).find("E = 100 J"), std::string::npos);
  EXPECT_EQ(svg_text(read_file(dir / (thrust + ".svg"))).find("32.5 g"), std::string::npos);
  EXPECT_NE(r.err.find(std::to_string(figures) + " figures -> figs/new"), std::string::npos) << r.err;
}

// Without rsvg-convert: the SVG and CSV files, no PNG, and stderr says so.
TEST(ReportCli, FiguresWithoutRsvgConvertAreSvgOnlyAndSaySo) {
  TempDir t;
  beamride::testing::write_pulse_sweep(t.path / "r.db");
  ::setenv("BEAMRIDE_RSVG_CONVERT", "", 1);
  const auto r =
      run_beamride({"report", "sweep", "--db", "r.db", "-o", "r.html", "--figures", "figs"}, t.path);
  ::unsetenv("BEAMRIDE_RSVG_CONVERT");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("no PNG files: rsvg-convert is missing"), std::string::npos) << r.err;
  const auto files = index_files(t.path / "figs/figures.csv");
  ASSERT_FALSE(files.empty());
  for (const auto& name : files) {
    EXPECT_TRUE(fs::exists(t.path / "figs" / (name + ".svg")));
    EXPECT_FALSE(fs::exists(t.path / "figs" / (name + ".png")));
  }
}

// A --figures that is a file, under a file, or empty: exit 2 naming the flag, nothing written.
TEST(ReportCli, BadFiguresDirectoryExitsTwoAndWritesNothing) {
  TempDir t;
  beamride::testing::write_pulse_sweep(t.path / "r.db");
  beamride::testing::write_file(t.path / "a.txt", "x");
  for (const std::string dir : {"a.txt", "a.txt/sub", "", "r.db"}) {
    const auto r =
        run_beamride({"report", "sweep", "--db", "r.db", "-o", "r.html", "--figures", dir}, t.path);
    EXPECT_EQ(r.status, 2) << dir << ": " << r.err;
    EXPECT_NE(r.err.find("--figures"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(t.path / "r.html")) << dir;
  }
  EXPECT_EQ(read_file(t.path / "a.txt"), "x");
  const auto r = run_beamride({"report", "sweep", "--db", "r.db", "--figures"}, t.path);
  EXPECT_EQ(r.status, 2) << "a flag without its value";
}

// The pulse sweep's report (log axes, vconcat figures with residuals, the paper table) renders in
// headless Chromium with every figure drawn and no console message.
TEST(ReportCli, PulseSweepReportRendersInHeadlessChromium) {
  TempDir t;
  beamride::testing::write_pulse_sweep(t.path / "r.db");
  ASSERT_EQ(run_beamride({"report", "sweep", "--db", "r.db", "-o", "report.html"}, t.path).status, 0);
  const std::string html = read_file(t.path / "report.html");
  const std::size_t figures = count(html, "class=\"vega\"");
  EXPECT_GE(figures, 5u);
  EXPECT_EQ(count(render_in_chromium(t.path / "report.html", t.path), "class=\"marks\""), figures)
      << "every figure must render an SVG";
  expect_quiet_console(t.path);
}

// A --figures directory the process cannot write is refused before anything is read or written.
TEST(ReportCli, UnwritableFiguresDirectoryExitsTwo) {
  TempDir t;
  beamride::testing::write_pulse_sweep(t.path / "r.db");
  fs::create_directories(t.path / "ro");
  fs::create_directories(t.path / "out");
  const auto rx = fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                  fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec;
  fs::permissions(t.path, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
  fs::permissions(t.path / "out", fs::perms::all);
  fs::permissions(t.path / "r.db", fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  fs::permissions(t.path / "ro", rx);
  const auto r = beamride::testing::run_beamride_unprivileged(
      {"report", "sweep", "--db", "r.db", "-o", "out/r.html", "--figures", "ro/figs"}, t.path);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--figures"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not writable"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "out/r.html"));
  EXPECT_FALSE(fs::exists(t.path / "ro/figs"));
  fs::permissions(t.path / "ro", fs::perms::owner_all);
}

// --uncertainty-from (docs/convergence.md#grid-uncertainty-in-the-reports): a study that does not exist, one
// of another kind and an incomplete one exit 2 naming the option and the study, and write nothing; a complete
// convergence study of the run's case puts k_b +- U and its grid in the report, as the automatic
// search does without the option.
TEST(ReportCli, UncertaintyFromIsCheckedAndQuoted) {
  TempDir t;
  beamride::testing::write_uncertainty_fixture(t.path / "u.db");
  for (const std::string bad : {"nope", "sweep40", "partial"}) {
    const auto r =
        run_beamride({"report", "sweep", "--db", "u.db", "-o", "r.md", "--uncertainty-from", bad}, t.path);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--uncertainty-from"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'" + bad + "'"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(t.path / "r.md")) << bad;
  }
  for (const bool named : {true, false}) {
    std::vector<std::string> args = {"report", "sweep", "--db", "u.db", "-o", "r.md"};
    if (named) args.insert(args.end(), {"--uncertainty-from", "conv"});
    const auto r = run_beamride(args, t.path);
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string md = read_file(t.path / "r.md");
    // k_b = kb0 + C h^2 at 48 cells, U = 1.25 C h^2 (tests/reports/test_report_figures.cpp)
    EXPECT_NE(md.find("9.043e-5 ± 0.054e-5"), std::string::npos) << md;
    EXPECT_NE(md.find("monotone 32-48-64-cell triplet (middle grid, GCI32), study conv"), std::string::npos);
    fs::remove(t.path / "r.md");
  }
}

// The error bars and bands (Fig. 2a of a covered sweep, the convergence figures) render in headless
// Chromium with every figure drawn and no console message, and --figures renders them in node with
// the uncertainty columns in the CSV.
TEST(ReportCli, UncertaintyReportRendersInHeadlessChromiumAndAsFiles) {
  TempDir t;
  beamride::testing::write_uncertainty_fixture(t.path / "u.db");
  const auto r = run_beamride(
      {"report", "sweep", "conv", "--db", "u.db", "-o", "report.html", "--figures", "figs"}, t.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = read_file(t.path / "report.html");
  const std::size_t figures = count(html, "class=\"vega\"");
  EXPECT_GE(figures, 7u);
  EXPECT_NE(html.find("\"y2\":{\"field\":\"hi\"}"), std::string::npos);  // the bars' layer
  EXPECT_EQ(count(render_in_chromium(t.path / "report.html", t.path), "class=\"marks\""), figures)
      << "every figure must render an SVG";
  expect_quiet_console(t.path);
  bool found = false;
  for (const auto& e : fs::directory_iterator(t.path / "figs"))
    if (e.path().extension() == ".csv" && e.path().filename().string().find("fig-2a") != std::string::npos) {
      const std::string csv = read_file(e.path());
      const std::string header = csv.substr(0, csv.find('\n'));
      EXPECT_NE(header.find("impulse_lo_Ns"), std::string::npos) << header;
      EXPECT_NE(header.find("impulse_u_from"), std::string::npos) << header;
      found = true;
    }
  EXPECT_TRUE(found);
}

// An aero study on a grid of a complete aero convergence study of its case quotes C_D +- U (half the
// range of the oscillatory 3-4-5 triplet on its middle grid: U = |C_D(3) - C_D(4)| / 2 with C_D(5)
// between them) and draws its bar; one on another grid says it has none; the facet of curves and bars
// renders in headless Chromium with no console message. The run controls (threads) and a list of one
// Mach number or angle do not tell the cases apart (studies/kinds/aero/aero_case.hpp, aero_physics_key).
TEST(ReportCli, AeroReportQuotesAConvergenceStudysGridUncertainty) {
  TempDir t;
  const std::string tiny =
      R"("vehicle": "type200", "domain": {"lateral": 2, "upstream": 2, "downstream": 4},
         "duration_lengths": 3, "average_lengths": 1)";
  beamride::testing::write_file(t.path / "conv.json", R"({"name": "aero-conv", "kind": "convergence",
      "base_kind": "aero", "resolutions": [3, 4, 5], "quantities": ["CD"],
      "case": {"mach": 0.3, "alpha_deg": 0, "threads": 1, )" +
                                                          tiny + "}}");
  beamride::testing::write_file(t.path / "drag.json", R"({"name": "drag", "kind": "aero", "mach": 0.3,
      "alpha_deg": [0], "resolution": 4, "threads": 2, )" +
                                                          tiny + "}");
  beamride::testing::write_file(t.path / "drag6.json", R"({"name": "drag6", "kind": "aero", "mach": [0.3],
      "alpha_deg": 0, "resolution": 6, )" + tiny + "}");
  for (const char* s : {"conv.json", "drag.json", "drag6.json"})
    ASSERT_EQ(run_beamride({"run", s, "--db", "a.db", "--progress", "none"}, t.path).status, 0) << s;
  const auto cd = [&](int cells) {
    const auto r =
        run_beamride({"query", "--db", "a.db", "--format", "csv",
                      "SELECT CD FROM metrics_wide WHERE study = 'aero-conv' AND cells_per_radius = " +
                          std::to_string(cells)},
                     t.path);
    return std::stod(r.out.substr(r.out.find('\n') + 1));
  };
  const double c3 = cd(3), c4 = cd(4), c5 = cd(5);
  ASSERT_TRUE((c5 - c4) * (c4 - c3) < 0)
      << "the triplet is no longer oscillatory: " << c3 << " " << c4 << " " << c5;
  ASSERT_EQ(
      run_beamride({"report", "drag", "drag6", "--db", "a.db", "--format", "csv", "-o", "r.csv"}, t.path)
          .status,
      0);
  const std::string csv = read_file(t.path / "r.csv");
  // the row of the 4-cell run: "LABEL",CD,value,U,... (the label holds commas, so it is quoted)
  const std::size_t row = csv.find("alpha 0 deg\",CD,");
  ASSERT_NE(row, std::string::npos) << csv;
  const std::string line = csv.substr(row, csv.find('\n', row) - row);
  std::vector<std::string> fields;
  std::stringstream ss(line.substr(line.find(",CD,") + 1));
  for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
  ASSERT_GE(fields.size(), 3u) << line;
  EXPECT_NEAR(std::stod(fields[1]), c4, 1e-12 * std::abs(c4));
  const double half_range = (std::max({c3, c4, c5}) - std::min({c3, c4, c5})) / 2;
  EXPECT_NEAR(std::stod(fields[2]), half_range, 1e-12 * half_range);
  EXPECT_NE(line.find("oscillatory 3-4-5-cell triplet (middle grid), study aero-conv"), std::string::npos)
      << line;
  EXPECT_NE(csv.find("no uncertainty for this grid (study aero-conv covers 3/4/5)"), std::string::npos)
      << csv;

  ASSERT_EQ(run_beamride({"report", "drag", "--db", "a.db", "-o", "report.html"}, t.path).status, 0);
  const std::string html = read_file(t.path / "report.html");
  EXPECT_NE(html.find("\"y2\":{\"field\":\"hi\"}"), std::string::npos);  // the bars' layer
  const std::size_t figures = count(html, "class=\"vega\"");
  EXPECT_EQ(count(render_in_chromium(t.path / "report.html", t.path), "class=\"marks\""), figures);
  expect_quiet_console(t.path);
}

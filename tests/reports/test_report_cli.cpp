// `beamride report` end to end: the formats, an unknown study (exit 2, nothing written), and the HTML
// report rendered by headless Chromium (installed by scripts/setup.sh).
#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>

#include "tests/support/cli_helpers.hpp"

using beamride::testing::read_file;
using beamride::testing::run_beamride;
using beamride::testing::TempDir;
namespace fs = std::filesystem;

namespace {
const std::string kQuickstart = BEAMRIDE_SOURCE_DIR "/studies/examples/quickstart.json";

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t pos = 0; (pos = text.find(what, pos)) != std::string::npos; pos += what.size()) ++n;
  return n;
}

// The DOM of an HTML file after headless Chromium ran its scripts; the console in dir/console.txt.
std::string render_in_chromium(const fs::path& html, const fs::path& dir) {
  const std::string chromium = fs::exists("/usr/bin/chromium") ? "/usr/bin/chromium" : "chromium";
  const std::string cmd = chromium +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                          "--disable-background-networking --disable-component-update --disable-sync "
                          "--user-data-dir=" +
                          (dir / "profile").string() +
                          " --enable-logging=stderr --v=0 --virtual-time-budget=10000 --dump-dom 'file://" +
                          html.string() + "' >" + (dir / "dom.html").string() + " 2>" +
                          (dir / "console.txt").string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "chromium failed: " << read_file(dir / "console.txt");
  return read_file(dir / "dom.html");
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

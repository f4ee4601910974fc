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
  const std::string chromium = fs::exists("/usr/bin/chromium") ? "/usr/bin/chromium" : "chromium";
  const std::string cmd = chromium +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                          "--disable-background-networking --disable-component-update --disable-sync "
                          "--user-data-dir=" +
                          (t.path / "profile").string() +
                          " --enable-logging=stderr --v=0 --virtual-time-budget=10000 --dump-dom file://" +
                          (t.path / "report.html").string() + " >" + (t.path / "dom.html").string() + " 2>" +
                          (t.path / "console.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "chromium failed: " << read_file(t.path / "console.txt");
  const std::string dom = read_file(t.path / "dom.html");
  std::size_t figures = 0, pos = 0;
  while ((pos = html.find("class=\"vega\"", pos)) != std::string::npos) ++figures, ++pos;
  std::size_t plots = 0;
  pos = 0;
  while ((pos = dom.find("class=\"marks\"", pos)) != std::string::npos) ++plots, ++pos;
  EXPECT_GE(figures, 1u);
  EXPECT_EQ(plots, figures) << "every figure must render an SVG";
  const std::string console = read_file(t.path / "console.txt");
  std::istringstream lines(console);
  for (std::string line; std::getline(lines, line);)
    if (line.find("CONSOLE") != std::string::npos) ADD_FAILURE() << "console message: " << line;
}

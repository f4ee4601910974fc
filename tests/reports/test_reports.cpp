// The report library: the renderers (HTML escaped and self-contained, Markdown tables that hold any
// cell, CSV quoting), the run summary every study gets, and the helpers the kinds share.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "db/query.hpp"
#include "db/writer.hpp"
#include "reports/report.hpp"

using namespace beamride;
using reports::Report;

namespace {

// A report of one section with one table and one figure, the cells as given.
Report one_table(std::vector<std::vector<db::Value>> rows,
                 std::vector<std::string> columns = {"name", "value"}) {
  Report r;
  r.title = "t";
  reports::Section s;
  s.title = "section";
  s.tables.push_back({"the table", std::move(columns), std::move(rows), ""});
  r.sections.push_back(std::move(s));
  return r;
}

// The lines of text.
std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Cells of a Markdown table row: the "|" not escaped by a backslash.
std::size_t markdown_cells(const std::string& row) {
  std::size_t bars = 0;
  for (std::size_t i = 0; i < row.size(); ++i)
    if (row[i] == '|' && (i == 0 || row[i - 1] != '\\')) ++bars;
  return bars - 1;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = 0; (p = text.find(what, p)) != std::string::npos; p += what.size()) ++n;
  return n;
}

// Study names, titles, paragraphs and cells that try to become markup.
reports::Report hostile_report() {
  reports::Report r;
  r.title = "report <b>of</b> *everything*";
  reports::StudyInfo s;
  s.name = "a|b";
  s.kind = "flight";
  s.file_path = "<img src=x onerror=alert(1)>";
  s.file_hash = "0123456789abcdef0123";
  r.studies.push_back(s);
  reports::Section sec;
  sec.title = "Runs\n# injected heading";
  sec.paragraphs = {"<script>alert(1)</script>\n# not a heading\n| not | a | table |"};
  reports::Table t;
  t.title = "errors [link](javascript:alert(1))";
  t.columns = {"run", "error"};
  t.rows = {{std::int64_t{1}, std::string("first line\nsecond | line with <b>html</b>\r\nthird")},
            {std::int64_t{2}, std::string("ok")}};
  sec.tables.push_back(t);
  r.sections.push_back(sec);
  return r;
}

}  // namespace

TEST(Render, MarkdownTableCellsMayHoldBarsAndLineBreaks) {
  // Was: a cell with "|" split into two cells, one with a line break ended the row (a failed run's
  // error message in "Runs that did not complete" can hold either).
  const std::string md = reports::render_markdown(
      one_table({{std::string("a|b"), 1.5}, {std::string("error: line one\nline two"), std::int64_t{2}}}));
  std::vector<std::string> rows;
  for (const auto& l : lines(md))
    if (!l.empty() && l[0] == '|' && l.find("---") == std::string::npos &&
        l.find("study") == std::string::npos)
      rows.push_back(l);
  ASSERT_EQ(rows.size(), 3u);  // header and two rows
  for (const auto& row : rows) EXPECT_EQ(markdown_cells(row), 2u) << row;
  EXPECT_EQ(rows[1], "| a\\|b | 1.5 |");
  EXPECT_EQ(rows[2], "| error: line one line two | 2 |");
}

TEST(Render, CsvQuotesWhatNeedsItAndKeepsEveryDigit) {
  const std::string csv = reports::render_csv(one_table({{std::string("plain"), 0.1},
                                                         {std::string("a,b"), nullptr},
                                                         {std::string("say \"hi\""), 1e-300},
                                                         {std::string("two\nlines"), std::int64_t{-3}}}));
  EXPECT_EQ(csv,
            "# section: the table\n"
            "name,value\n"
            "plain,0.1\n"
            "\"a,b\",\n"
            "\"say \"\"hi\"\"\",1e-300\n"
            "\"two\nlines\",-3\n"
            "\n");
}

TEST(Render, HtmlEscapesTextAndKeepsItsScriptsClosed) {
  Report r = one_table({{std::string("<b>&"), 2.0}});
  r.sections[0].paragraphs.push_back("x < y & \"z\"");
  // A string in a figure's data that would end the script element early.
  r.sections[0].figures.push_back(
      {"fig", {{"data", {{"values", {{{"label", "</script><script>alert(1)</script>"}}}}}}}, "caption"});
  const std::string html = reports::render_html(r);
  EXPECT_NE(html.find("<p>x &lt; y &amp; &quot;z&quot;</p>"), std::string::npos);
  EXPECT_NE(html.find("<td>&lt;b&gt;&amp;</td>"), std::string::npos);
  // The three inlined libraries and the figures' script end, the data's does not: every '<', '>' and
  // '&' of the figures' JSON is a JSON escape, so the data holds no "</script", "<!--" or "<script".
  EXPECT_EQ(count(html, "</script>"), 4u);
  EXPECT_NE(html.find("\\u003c/script\\u003e\\u003cscript\\u003ealert(1)\\u003c/script\\u003e"),
            std::string::npos);
  EXPECT_EQ(count(html, "class=\"vega\""), 1u);
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org"));  // no network resources: works offline
}

TEST(Report, EveryStudyGetsItsRunSummaryOverTheCompleteRuns) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("beamride-reports-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "r.db").string();
  {
    db::Writer w(path);
    const auto sid = w.open_study({"toy", "toy_kind", "", "toy.json", "abc", "{}"}, false);
    // A kind without section builder: only the summary. x = 1, 2, 3, 4 over complete runs.
    for (int i = 1; i <= 5; ++i) {
      const auto run = w.begin_run(sid, {"k" + std::to_string(i), i, "a", 1, "{}", {}, "abc", "w"});
      const bool failed = i == 5;
      w.finish_run(run, failed ? "failed" : "complete", failed ? "it broke" : "", 0.5,
                   {{"x", failed ? 100.0 : double(i), std::nullopt}});
    }
  }
  const db::ReadOnlyDatabase db(path);
  const Report r = reports::build_report(db, {"toy"});
  EXPECT_EQ(r.title, "beamride report: toy");
  ASSERT_EQ(r.sections.size(), 1u);
  const auto& tables = r.sections[0].tables;
  ASSERT_EQ(tables.size(), 3u);  // runs, metrics, runs that did not complete
  const auto& runs = tables[0].rows.at(0);
  EXPECT_EQ(runs[1], db::Value(std::int64_t{5}));  // runs
  EXPECT_EQ(runs[2], db::Value(std::int64_t{4}));  // complete
  EXPECT_EQ(runs[3], db::Value(std::int64_t{1}));  // failed
  EXPECT_DOUBLE_EQ(db::to_double(runs[5]), 2.5);   // wall_s summed
  // n, median, q1, q3, min, max of x over the four complete runs (the failed run's 100 left out).
  const std::vector<db::Value> expected = {
      std::string("a"), std::string("x"), std::int64_t{4}, 2.5, 1.75, 3.25, 1.0, 4.0};
  EXPECT_EQ(tables[1].rows.at(0), expected);
  EXPECT_EQ(db::to_text(tables[2].rows.at(0)[3]), "it broke");
  EXPECT_THROW(reports::build_report(db, {"nope"}), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST(Helpers, QuantilesMassLabelsAndNumbers) {
  const std::vector<double> v = {1, 2, 3, 4};
  EXPECT_EQ(reports::quantile(v, 0.5), 2.5);
  EXPECT_EQ(reports::quantile(v, 0.25), 1.75);
  EXPECT_EQ(reports::quantile(v, 0.0), 1.0);
  EXPECT_EQ(reports::quantile(v, 1.0), 4.0);
  EXPECT_EQ(reports::quantile({7}, 0.3), 7.0);
  EXPECT_TRUE(std::isnan(reports::quantile({}, 0.5)));
  EXPECT_EQ(reports::mass_label(0.0325), "32.5 g");
  EXPECT_EQ(reports::mass_label(1.0), "1 kg");
  EXPECT_EQ(reports::mass_label(10.0), "10 kg");
  EXPECT_EQ(db::to_double(db::Value(std::int64_t{3})), 3.0);
  EXPECT_EQ(db::to_double(db::Value(0.25)), 0.25);
  EXPECT_TRUE(std::isnan(db::to_double(db::Value(nullptr))));
  EXPECT_TRUE(std::isnan(db::to_double(db::Value(std::string("1.5")))));
}

// Raw HTML, injected headings and links from the database stay text in the Markdown report.
TEST(Markdown, RawHtmlIsEscaped) {
  const std::string md = reports::render_markdown(hostile_report());
  for (const char* raw : {"<script>", "<img", "<b>"}) EXPECT_EQ(md.find(raw), std::string::npos) << raw;
  // The link's brackets are escaped, so it stays text.
  EXPECT_NE(md.find("\\[link\\](javascript"), std::string::npos) << md;
  EXPECT_NE(md.find("&lt;script&gt;"), std::string::npos);
  EXPECT_NE(md.find("&lt;img src=x onerror=alert(1)&gt;"), std::string::npos);
}

TEST(Markdown, TextFromTheDatabaseCannotInjectHeadingsOrCells) {
  const std::string md = reports::render_markdown(hostile_report());
  std::istringstream in(md);
  std::string line;
  int table_rows = 0, provenance_rows = 0;
  while (std::getline(in, line)) {
    EXPECT_NE(line.rfind("# injected", 0), 0u) << line;
    EXPECT_NE(line.rfind("# not a heading", 0), 0u) << line;
    EXPECT_NE(line.rfind("| not", 0), 0u) << line;
    if (line.rfind("| 1 |", 0) == 0 || line.rfind("| 2 |", 0) == 0) {
      ++table_rows;
      EXPECT_EQ(markdown_cells(line), 2u) << line;
    }
    if (line.rfind("| a\\|b |", 0) == 0) {
      ++provenance_rows;
      EXPECT_EQ(markdown_cells(line), 10u) << line;  // the provenance columns
    }
  }
  EXPECT_EQ(table_rows, 2);
  EXPECT_EQ(provenance_rows, 1);
  EXPECT_NE(md.find("first line second \\| line with &lt;b&gt;html&lt;/b&gt; third"), std::string::npos)
      << md;
}

// Every kind's report reads its metrics through its kind's declarations: a name the kind does not
// declare (or declares with the other type) throws, naming it; a declared one reads as recorded.
TEST(Report, KindSectionsReadOnlyTheMetricsTheKindDeclares) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("beamride-declared-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "r.db").string();
  {
    db::Writer w(path);
    const auto sid = w.open_study({"a", "aero", "", "a.json", "abc", "{}"}, false);
    const auto run = w.begin_run(sid, {"k1", 1, "", 1, "{}", {}, "abc", "w"});
    w.finish_run(run, "complete", "", 0.5, {{"mach", 2.0, std::nullopt}, {"alpha_deg", 4.0, std::nullopt}});
  }
  const db::ReadOnlyDatabase db(path);
  using Q = db::Quantity;
  // The aero report reads mach, resolution and method for each curve's name, then alpha_deg.
  const db::Quantities partial(std::vector<Q>{{Q::Type::number, "mach", "", "Mach number"},
                                              {Q::Type::text, "resolution", "", "cells per radius"},
                                              {Q::Type::text, "method", "", "solver"}});
  const auto declared = [&](const std::string&) { return &partial; };
  try {
    reports::build_report(db, {"a"}, declared);
    ADD_FAILURE() << "a report reading an undeclared metric built";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("kind aero reads number metric 'alpha_deg'"), std::string::npos)
        << e.what();
  }
  reports::StudyInfo study;
  study.name = "a";
  study.kind = "aero";
  study.declared = &partial;
  const auto runs = reports::complete_runs(db, study);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].number("mach"), 2.0);
  EXPECT_EQ(runs[0].text("method"), "");                        // declared, not recorded
  EXPECT_THROW(runs[0].number("alpha_deg"), std::logic_error);  // recorded, not declared
  EXPECT_THROW(runs[0].text("mach"), std::logic_error);         // declared as a number
  std::filesystem::remove_all(dir);
}

// The text beside a value with its grid uncertainty says when the triplet's grid steps lie within its
// lattice shifts' scatter (db::steps_resolved false), and only then.
TEST(Uncertainty, SourceTextSaysWhenTheStepsAreWithinTheLatticeScatter) {
  reports::GridStudy study;
  study.name = "conv";
  reports::ValueUncertainty v;
  v.study = &study;
  v.value = 1.0;
  db::GridUncertainty g;
  g.cls = db::ConvergenceClass::monotone;
  g.cells = {64, 48, 32};
  g.gci = 0.01;
  g.u = 0.01;
  for (const std::optional<bool> resolved :
       {std::optional<bool>(true), std::optional<bool>(), std::optional<bool>(false)}) {
    g.steps_resolved = resolved;
    v.grid = g;
    const std::string text = v.source_text();
    EXPECT_NE(text.find("monotone 32-48-64-cell triplet (fine grid, GCI21)"), std::string::npos) << text;
    EXPECT_EQ(text.find("within the lattice shifts' scatter") != std::string::npos, resolved == false)
        << text;
    EXPECT_NE(text.find("study conv"), std::string::npos) << text;
  }
}

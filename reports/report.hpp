// The report model: sections of text, tables and Vega-Lite figures, rendered to a self-contained
// HTML file (libraries inlined), Markdown or CSV. Each study kind contributes its own sections
// (reports/kinds/<kind>.cpp, listed in reports/kinds/registry.cpp).
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "db/grid_convergence.hpp"
#include "db/quantities.hpp"
#include "db/query.hpp"

namespace beamride::reports {

struct Table {
  std::string title;
  std::vector<std::string> columns;
  std::vector<std::vector<db::Value>> rows;
  std::string caption;
};

struct Figure {
  std::string title;
  nlohmann::json vega_lite;  // a complete Vega-Lite spec, data inline ("data": {"values": […]})
  std::string caption;
  // Where it is from: "study NAME" and the data-maps its runs flew ("; map PATH"); build_report fills
  // it for the figures of the kinds' sections.
  std::string source = {};
};

struct Section {
  std::string title;
  std::vector<std::string> paragraphs;  // plain text (escaped on output)
  std::vector<Table> tables;
  std::vector<Figure> figures;
};

// One study's row of `studies` with its provenance.
struct StudyInfo {
  std::int64_t id = 0;
  std::string name, kind, file_path, file_hash, tool_version, git_commit, host, created_at;
  nlohmann::json definition;  // the study file as stored (canonical JSON)
  std::int64_t runs = 0, complete = 0, failed = 0;
  const db::Quantities* declared = nullptr;  // what the kind records (nullptr: a kind this binary lacks)
};

// The physics of a run's case without its grid (the reported kind's parameters, or a convergence
// study's base case): equal keys are the same case on different grids; nullopt for a kind without
// one. The CLI gives the kinds' (studies/kinds/single_pulse/pulse_case.hpp, pulse_physics_key).
using CaseKey =
    std::function<std::optional<nlohmann::json>(const std::string& kind, const nlohmann::json& params)>;

// A completed convergence study whose grid uncertainties the report's other sections may quote
// (docs/convergence.md#grid-uncertainty-in-the-reports): per variant its base case's key and analysis.
struct GridStudy {
  std::string name, base_kind;
  bool named = false;  // given by --uncertainty-from (else found in the database)
  db::ConvergenceStudy analysis;
  std::vector<double> cells;  // every grid of the study, coarse to fine
  // per variant of the study: the key of its base case (with the values its runs recorded for what
  // the vehicle file fills: resolve_case_key)
  std::map<std::string, nlohmann::json> keys;
};

struct Report {
  std::string title;
  std::vector<StudyInfo> studies;
  std::vector<Section> sections;
  std::vector<GridStudy> grid_studies;  // what the kinds' sections may take uncertainties from
  CaseKey case_key;
};

// A report option that names something unusable (--uncertainty-from with a study that does not
// exist, is of another kind or is not complete): the CLI's exit 2 naming the option.
struct OptionError : std::invalid_argument {
  OptionError(std::string option_, std::string expected_, std::string found_)
      : std::invalid_argument(option_ + ": expected " + expected_ + ", found " + found_),
        option(std::move(option_)),
        expected(std::move(expected_)),
        found(std::move(found_)) {}
  std::string option, expected, found;
};

// Adds the sections of one kind for all the report's studies of that kind.
using SectionBuilder =
    std::function<void(const db::ReadOnlyDatabase&, const std::vector<StudyInfo>&, Report&)>;
const std::map<std::string, SectionBuilder>& section_builders();

// The metrics and series a kind declares (StudyKind::quantities), or nullptr for an unknown kind.
using KindQuantities = std::function<const db::Quantities*(const std::string& kind)>;

// Builds the report of the named studies (all studies when empty); throws for an unknown name.
// Each study's summary lists its kind's declared quantities as the legend of its metrics.
Report build_report(const db::ReadOnlyDatabase& db, const std::vector<std::string>& study_names,
                    const KindQuantities& declared = {});
// The same with the grid uncertainties (docs/convergence.md#grid-uncertainty-in-the-reports): the convergence
// studies named in uncertainty_from (each must exist, be of kind convergence and be complete: OptionError
// otherwise), or when none is named every complete convergence study in the database; a kind's
// section quotes one for a run whose case key (case_key) equals the study's base case's and whose
// grid is one of the study's (uncertainty_for).
struct ReportOptions {
  KindQuantities declared;
  CaseKey case_key;
  std::vector<std::string> uncertainty_from;
};
Report build_report(const db::ReadOnlyDatabase& db, const std::vector<std::string>& study_names,
                    const ReportOptions& options);

// The grid uncertainty of one reported value: the study that covers the run's case and quantity
// (nullptr: none does) and, when the run's grid is one its rule applies to, what it gives.
struct ValueUncertainty {
  const GridStudy* study = nullptr;
  std::optional<db::GridUncertainty> grid;
  double value = 0;  // the reported value
  // "9.54e-5 +- 0.52e-5" (the value with U), or the value alone when there is none
  std::string value_text() const;
  // "oscillatory 32-48-64 (middle grid), study NAME" or "no uncertainty for this grid (study NAME
  // covers 16/24/32/48/64/96)" or "divergent 48-64-96 (fine grid): no uncertainty, study NAME"
  std::string source_text() const;
  bool has_u() const { return grid && grid->u; }
  double u() const { return grid && grid->u ? *grid->u : std::nan(""); }
};
// key: the run's case key (resolve_case_key; null: none, and no study), cells: its cells per radius. Named
// studies come first (in their order), then the others in the database's order; the first whose key matches
// and that judges the quantity is the one.
ValueUncertainty uncertainty_for(const Report& report, const nlohmann::json& key, const std::string& quantity,
                                 double cells, double value);
// A kind's case key completed with the values its run recorded for what its parameters may leave
// to a file or an automatic choice (single_pulse: mass_kg, energy_J, inertia_exponent and mode), so
// that a case that names 420 J and one that takes the vehicle file's 420 J compare equal.
nlohmann::json resolve_case_key(const std::string& kind, nlohmann::json key,
                                const std::function<double(const std::string&)>& number,
                                const std::function<std::string(const std::string&)>& text);
class CompleteRun;
// One reported run as the grid-uncertainty table sees it: its label, its case key (resolve_case_key;
// null: no study can cover it), its resolution as recorded and its values by metric name.
struct KeyedRun {
  std::string label;
  nlohmann::json key;
  std::string resolution;
  std::function<double(const std::string&)> number;
};
// The key of a run of a `kind` study (Report::case_key of its parameters, resolve_case_key with its
// metrics), or null when the report has no grid study, the kind no key, or the parameters cannot be
// read by this binary.
nlohmann::json run_case_key(const Report& report, const std::string& kind, const CompleteRun& run);
// Every quantity some grid study judges for a run of this key, in the studies' order.
std::vector<std::string> covered_quantities(const Report& report, const nlohmann::json& key);
// The table "Grid uncertainty": per run and covered quantity the value, U, U %, value ± U, the
// resolution and where U comes from. Empty (no rows) when no study covers any run.
Table grid_uncertainty_table(const Report& report, const std::vector<KeyedRun>& runs);

// "9.54e-5 ± 0.52e-5" or "1.148 ± 0.067": U to two significant figures and the value to as many
// decimals (at least three figures), both in the value's power of ten when it is below 0.01 or from 1e5.
std::string plus_minus(double value, double u);

std::string render_html(const Report& report);  // self-contained, offline
std::string render_markdown(const Report& report);
std::string render_csv(const Report& report);  // every table, each preceded by its title

// Figures as files (beamride report --figures DIR): each figure under a stable name made of its
// section's and its own title ("SECTION--FIGURE", slug(); a repeated name gets "-2", "-3"), its
// Vega-Lite spec with the title set (what the files show; the HTML has it as a heading), and its data
// as CSV (every inline data set; a "dataset" column numbers them when there are several).
struct FigureFile {
  std::string name;  // without extension
  std::string section, title, caption, source;
  nlohmann::json spec;
  std::string csv;
};
std::vector<FigureFile> figure_files(const Report& report);
// The index of the figure files: file, section, title, caption, source (CSV).
std::string figure_index_csv(const std::vector<FigureFile>& files);
// Each spec rendered to SVG by Vega-Lite and Vega in node (the npm packages the HTML inlines, found
// as render_html finds them; no network): throws std::runtime_error saying what failed.
std::vector<std::string> render_svg(const std::vector<nlohmann::json>& specs);

// Helpers for kinds.
Table table_from_query(const db::QueryResult& result, std::string title);
nlohmann::json rows_to_values(const db::QueryResult& result);  // [{column: value}, …] for Vega-Lite
// Quantile q of sorted values, linear between order statistics; NaN when there are none.
double quantile(const std::vector<double>& sorted, double q);
std::string mass_label(double kg);  // "32.5 g" below 0.1 kg, else "1 kg", "10 kg"
// What differs between the curves of a figure and what they share. Each item (a run, a curve) lists
// its parameters as (name, text as a legend shows it: "E = 100 J"); a parameter whose text differs
// between the items varies and names the curves, one with the same text everywhere goes to the
// caption (docs/architecture.md#reports).
using Parameters = std::vector<std::pair<std::string, std::string>>;
struct ParameterSplit {
  std::vector<std::string> labels;   // per item, its varying parameters joined ("E = 100 J"); "" if none
  std::vector<std::string> varying;  // the names of the varying parameters, in the items' order
  std::string shared;                // the shared parameters' texts joined ("32.5 g, y = 0 mm")
  // The legend's title: the varying names joined ("E, y"), or `fallback` when nothing varies.
  std::string legend_title(const std::string& fallback = "run") const;
  // "All curves: 32.5 g, y = 0 mm." (empty when nothing is shared), for a caption.
  std::string shared_sentence(const std::string& what = "curves") const;
};
ParameterSplit split_parameters(const std::vector<Parameters>& items);
// Whether a figure's values say anything: false when every |value| is at most rel_tol * scale (all
// zero up to rounding, scale being the figure's reference magnitude) or when there are none.
bool nonzero(const std::vector<double>& values, double scale, double rel_tol = 1e-9);
// The one line a section says for a figure it leaves out: "Not drawn: TITLE (WHY)."
std::string not_drawn(const std::string& title, const std::string& why);
// A caption with the shared sentence appended (either may be empty).
std::string with_shared(const std::string& caption, const ParameterSplit& split,
                        const std::string& what = "curves");
// A file name from a title: lower-case ASCII letters and digits, every other run of characters one
// '-', no leading or trailing '-', at most 80 characters (stable: the same title, the same name).
std::string slug(const std::string& title);

// A Vega-Lite spec with its schema, size and inline data; a kind adds mark and encoding (or layers).
nlohmann::json vega_lite(nlohmann::json values, int width = 560, int height = 300);

// The named metrics of the study's complete runs (db::metric_columns: run_id, variant, seed, then
// one column per name); throws std::logic_error for a name the study's kind does not declare.
db::QueryResult declared_metrics(const db::ReadOnlyDatabase& db, const StudyInfo& study,
                                 const std::vector<std::string>& names);

// One complete run of a study with its metrics, read by name through the study's kind's declarations
// (StudyInfo::declared): number() and text() throw std::logic_error for a name the kind does not
// declare as a number (a text), naming it; a declared name the run did not record reads NaN ("").
class CompleteRun {
 public:
  std::int64_t id = 0;
  std::string variant;
  std::int64_t seed = 0;

  double number(const std::string& name) const;
  std::string text(const std::string& name) const;
  bool has_numbers() const { return !numbers_.empty(); }
  // The run's parameters as recorded (the runs table's JSON text).
  const std::string& params() const { return params_; }

 private:
  friend std::vector<CompleteRun> complete_runs(const db::ReadOnlyDatabase& db, const StudyInfo& study);
  std::string kind_;
  const db::Quantities* declared_ = nullptr;
  std::map<std::string, double> numbers_;     // value not NULL
  std::map<std::string, std::string> texts_;  // text not NULL
  std::string params_;
};

// The complete runs of a study that recorded metrics, in run order.
std::vector<CompleteRun> complete_runs(const db::ReadOnlyDatabase& db, const StudyInfo& study);

}  // namespace beamride::reports

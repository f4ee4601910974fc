#include "reports/report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

namespace beamride::reports {

using nlohmann::json;

namespace {

json value_json(const db::Value& v) {
  if (std::holds_alternative<std::int64_t>(v)) return std::get<std::int64_t>(v);
  if (std::holds_alternative<double>(v)) {
    const double x = std::get<double>(v);
    return std::isfinite(x) ? json(x) : json(nullptr);
  }
  if (std::holds_alternative<std::string>(v)) return std::get<std::string>(v);
  return nullptr;
}

// Every study gets a summary: per variant and metric, the median and spread over its runs
// (seeds and matrix points), and how many runs completed.
void add_run_summary(const db::ReadOnlyDatabase& db, const StudyInfo& s, Report& report) {
  Section sec;
  sec.title = s.name + ": runs by variant";
  const auto runs = db.query(
      "SELECT variant, count(*), sum(status = 'complete'), sum(status = 'failed'), sum(status NOT IN "
      "('complete','failed')), sum(wall_s) FROM runs WHERE study_id = ?1 GROUP BY variant ORDER BY "
      "min(run_index)",
      {s.id});
  Table t = table_from_query(runs, "Runs");
  t.columns = {"variant", "runs", "complete", "failed", "other", "wall_s (sum)"};
  sec.tables.push_back(std::move(t));
  const auto m = db.query(
      "SELECT r.variant, m.name, m.value FROM metrics m JOIN runs r ON r.id = m.run_id WHERE r.study_id = ?1 "
      "AND "
      "r.status = 'complete' AND m.value IS NOT NULL ORDER BY r.run_index, m.seq",
      {s.id});
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::pair<std::string, std::string>, std::vector<double>> values;
  for (const auto& row : m.rows) {
    auto key = std::make_pair(db::to_text(row[0]), db::to_text(row[1]));
    if (!values.count(key)) order.push_back(key);
    values[key].push_back(std::get<double>(row[2]));
  }
  Table stats;
  stats.title = "Metrics over the complete runs (median, interquartile range, extremes)";
  stats.columns = {"variant", "metric", "n", "median", "q1", "q3", "min", "max"};
  for (const auto& key : order) {
    auto& v = values[key];
    std::sort(v.begin(), v.end());
    stats.rows.push_back({key.first, key.second, static_cast<std::int64_t>(v.size()), quantile(v, 0.5),
                          quantile(v, 0.25), quantile(v, 0.75), *std::min_element(v.begin(), v.end()),
                          *std::max_element(v.begin(), v.end())});
  }
  // One run per variant has no spread: its values alone, and the one line that says why.
  bool single = !order.empty();
  for (const auto& key : order) single = single && values[key].size() == 1;
  if (single) {
    Table one;
    one.title = "Metrics of the complete runs (one run per variant)";
    one.columns = {"variant", "metric", "value"};
    for (const auto& key : order) one.rows.push_back({key.first, key.second, values[key].front()});
    one.caption = "No spread table: every variant has n = 1 complete run.";
    sec.tables.push_back(std::move(one));
  } else if (!stats.rows.empty()) {
    sec.tables.push_back(std::move(stats));
  }
  if (s.declared && !s.declared->list().empty()) {
    Table legend;
    legend.title =
        "What " + s.kind + " records (metrics and series; {a|b} and {n} stand for the names they make)";
    legend.columns = {"name", "type", "unit", "description"};
    for (const db::Quantity& q : s.declared->list())
      legend.rows.push_back({q.name, db::to_string(q.type), q.unit, q.description});
    sec.tables.push_back(std::move(legend));
  }
  const auto failures = db.query(
      "SELECT variant, seed, status, error FROM runs WHERE study_id = ?1 AND status != 'complete' ORDER BY "
      "run_index",
      {s.id});
  if (!failures.rows.empty()) sec.tables.push_back(table_from_query(failures, "Runs that did not complete"));
  report.sections.push_back(std::move(sec));
}

}  // namespace

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::nan("");
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

std::string mass_label(double kg) {
  char buf[32];
  if (kg < 0.1)
    std::snprintf(buf, sizeof buf, "%.1f g", kg * 1000);
  else
    std::snprintf(buf, sizeof buf, "%g kg", kg);
  return buf;
}

std::string ParameterSplit::legend_title(const std::string& fallback) const {
  if (varying.empty()) return fallback;
  std::string out;
  for (const auto& v : varying) out += (out.empty() ? "" : ", ") + v;
  return out;
}

std::string ParameterSplit::shared_sentence(const std::string& what) const {
  if (shared.empty()) return "";
  return "All " + what + ": " + shared + ".";
}

ParameterSplit split_parameters(const std::vector<Parameters>& items) {
  ParameterSplit out;
  out.labels.assign(items.size(), "");
  // names in the order of first appearance; an item without a parameter counts as a different text
  std::vector<std::string> names;
  for (const auto& item : items)
    for (const auto& [name, text] : item)
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  auto text_of = [](const Parameters& item, const std::string& name) -> const std::string* {
    for (const auto& [n, t] : item)
      if (n == name) return &t;
    return nullptr;
  };
  for (const auto& name : names) {
    const std::string* first = items.empty() ? nullptr : text_of(items.front(), name);
    bool varies = false;
    for (const auto& item : items) {
      const std::string* t = text_of(item, name);
      if (!first || !t || *t != *first) varies = true;
    }
    if (!varies) {
      if (!first->empty()) out.shared += (out.shared.empty() ? "" : ", ") + *first;
      continue;
    }
    out.varying.push_back(name);
    for (std::size_t i = 0; i < items.size(); ++i)
      if (const std::string* t = text_of(items[i], name); t && !t->empty())
        out.labels[i] += (out.labels[i].empty() ? "" : ", ") + *t;
  }
  return out;
}

bool nonzero(const std::vector<double>& values, double scale, double rel_tol) {
  for (double v : values)
    if (std::isfinite(v) && std::abs(v) > rel_tol * std::abs(scale)) return true;
  return false;
}

std::string not_drawn(const std::string& title, const std::string& why) {
  return "Not drawn: " + title + " (" + why + ").";
}

std::string with_shared(const std::string& caption, const ParameterSplit& split, const std::string& what) {
  const std::string shared = split.shared_sentence(what);
  if (shared.empty()) return caption;
  if (caption.empty()) return shared;
  return caption + " " + shared;
}

std::string slug(const std::string& title) {
  std::string out;
  bool dash = false;
  for (unsigned char c : title) {
    if (std::isalnum(c) && c < 128) {
      if (dash && !out.empty()) out += '-';
      dash = false;
      out += static_cast<char>(std::tolower(c));
    } else {
      dash = true;
    }
  }
  if (out.size() > 80) out.resize(80);
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "figure" : out;
}

json vega_lite(json values, int width, int height) {
  return {{"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
          {"width", width},
          {"height", height},
          {"data", {{"values", std::move(values)}}}};
}

namespace {

[[noreturn]] void undeclared(const std::string& kind, const std::string& name, const char* type) {
  throw std::logic_error("the report of study kind " + kind + " reads " + type + "metric '" + name +
                         "', which the kind does not declare");
}

}  // namespace

db::QueryResult declared_metrics(const db::ReadOnlyDatabase& db, const StudyInfo& study,
                                 const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (!study.declared || (!study.declared->find(db::Quantity::Type::number, n) &&
                            !study.declared->find(db::Quantity::Type::text, n)))
      undeclared(study.kind, n, "");
  return db::metric_columns(db, study.name, names);
}

double CompleteRun::number(const std::string& name) const {
  if (!declared_ || !declared_->find(db::Quantity::Type::number, name)) undeclared(kind_, name, "number ");
  const auto it = numbers_.find(name);
  return it == numbers_.end() ? std::nan("") : it->second;
}

std::string CompleteRun::text(const std::string& name) const {
  if (!declared_ || !declared_->find(db::Quantity::Type::text, name)) undeclared(kind_, name, "text ");
  const auto it = texts_.find(name);
  return it == texts_.end() ? std::string() : it->second;
}

std::vector<CompleteRun> complete_runs(const db::ReadOnlyDatabase& db, const StudyInfo& study) {
  const auto rows = db.query(
      "SELECT r.id, r.variant, r.seed, m.name, m.value, m.text FROM runs r JOIN studies st ON st.id = "
      "r.study_id JOIN metrics m ON m.run_id = r.id WHERE st.name = ?1 AND r.status = 'complete' ORDER BY "
      "r.run_index, m.name",
      {study.name});
  std::vector<CompleteRun> runs;
  std::map<std::int64_t, std::size_t> position;
  for (const auto& row : rows.rows) {
    const auto id = std::get<std::int64_t>(row[0]);
    auto [it, fresh] = position.emplace(id, runs.size());
    if (fresh) {
      CompleteRun& r = runs.emplace_back();
      r.id = id;
      r.variant = db::to_text(row[1]);
      r.seed = std::get<std::int64_t>(row[2]);
      r.kind_ = study.kind;
      r.declared_ = study.declared;
    }
    CompleteRun& r = runs[it->second];
    const std::string name = db::to_text(row[3]);
    if (!std::holds_alternative<std::nullptr_t>(row[4])) r.numbers_[name] = db::to_double(row[4]);
    if (!std::holds_alternative<std::nullptr_t>(row[5])) r.texts_[name] = db::to_text(row[5]);
  }
  // the parameters in one query (not one per run, nor repeated on every metric row)
  const auto params = db.query(
      "SELECT r.id, r.params FROM runs r JOIN studies st ON st.id = r.study_id WHERE st.name = ?1 AND "
      "r.status = 'complete'",
      {study.name});
  for (const auto& row : params.rows)
    if (const auto it = position.find(std::get<std::int64_t>(row[0])); it != position.end())
      runs[it->second].params_ = db::to_text(row[1]);
  return runs;
}

Table table_from_query(const db::QueryResult& result, std::string title) {
  Table t;
  t.title = std::move(title);
  t.columns = result.columns;
  t.rows = result.rows;
  return t;
}

json rows_to_values(const db::QueryResult& result) {
  json out = json::array();
  for (const auto& row : result.rows) {
    json o = json::object();
    for (std::size_t i = 0; i < result.columns.size(); ++i) o[result.columns[i]] = value_json(row[i]);
    out.push_back(std::move(o));
  }
  return out;
}

namespace {

// The data-maps a study's runs fly: "map" at the top level, in its variants and its matrix.
std::vector<std::string> maps_of(const json& definition) {
  std::vector<std::string> maps;
  auto add = [&](const json& v) {
    if (v.is_string() && std::find(maps.begin(), maps.end(), v.get<std::string>()) == maps.end())
      maps.push_back(v.get<std::string>());
  };
  if (!definition.is_object()) return maps;
  if (auto it = definition.find("map"); it != definition.end()) add(*it);
  if (auto it = definition.find("variants"); it != definition.end() && it->is_array())
    for (const auto& v : *it)
      if (v.is_object() && v.contains("map")) add(v.at("map"));
  if (auto it = definition.find("matrix"); it != definition.end() && it->is_object() && it->contains("map"))
    for (const auto& v : it->at("map")) add(v);
  return maps;
}

std::string source_of(const StudyInfo& s) {
  std::string out = "study " + s.name;
  const std::vector<std::string> maps = maps_of(s.definition);
  for (std::size_t i = 0; i < maps.size(); ++i) out += (i == 0 ? "; map " : ", ") + maps[i];
  return out;
}

// A kind's section is one study's when its title starts with "NAME:" (every kind's own sections);
// otherwise (a comparison) its figures are from all the kind's studies.
void label_figures(Section& sec, const std::vector<StudyInfo>& studies) {
  const StudyInfo* own = nullptr;
  for (const auto& s : studies)
    if (sec.title.starts_with(s.name + ":") && (!own || s.name.size() > own->name.size())) own = &s;
  std::string source;
  if (own) {
    source = source_of(*own);
  } else {
    for (const auto& s : studies) source += (source.empty() ? "" : " · ") + source_of(s);
  }
  for (auto& f : sec.figures)
    if (f.source.empty()) f.source = source;
}

}  // namespace

namespace {

std::string fmt_count(const StudyInfo& s) {
  return "'" + s.name + "' with " + std::to_string(s.complete) + " complete runs of " +
         std::to_string(s.runs);
}

// The grid studies of a report: the named ones, each checked, or every complete convergence study of
// the database (docs/convergence.md#grid-uncertainty-in-the-reports).
std::vector<GridStudy> grid_studies(const db::ReadOnlyDatabase& db,
                                    const std::map<std::string, StudyInfo>& by_name,
                                    const std::vector<std::string>& order, const ReportOptions& options) {
  std::vector<std::string> wanted;
  for (const std::string& n : options.uncertainty_from)
    if (std::find(wanted.begin(), wanted.end(), n) == wanted.end()) wanted.push_back(n);
  const bool named = !wanted.empty();
  if (!named)
    for (const std::string& n : order)
      if (by_name.at(n).kind == "convergence") wanted.push_back(n);
  std::vector<GridStudy> out;
  for (const std::string& n : wanted) {
    const auto it = by_name.find(n);
    if (it == by_name.end())
      throw OptionError("--uncertainty-from", "a convergence study in " + db.path(),
                        "'" + n + "' (no such study)");
    const StudyInfo& s = it->second;
    if (s.kind != "convergence") {
      if (named)
        throw OptionError("--uncertainty-from", "a study of kind convergence",
                          "'" + n + "' of kind " + s.kind);
      continue;
    }
    GridStudy g;
    g.name = s.name, g.named = named;
    g.base_kind = s.definition.value("base_kind", std::string());
    const bool complete = s.runs > 0 && s.complete == s.runs;
    if (complete)
      g.analysis = db::analyse_convergence_study(
          s.definition, declared_metrics(db, s, db::convergence_metric_names(s.definition)));
    if (!complete || g.analysis.grids() < 3) {
      if (named)
        throw OptionError("--uncertainty-from",
                          "a complete convergence study (every run complete, three grids or more)",
                          fmt_count(s));
      continue;
    }
    for (const db::ConvergenceAnalysis& a : g.analysis.analyses)
      for (const db::GridLevel& l : a.levels)
        if (std::find(g.cells.begin(), g.cells.end(), l.cells_per_radius) == g.cells.end())
          g.cells.push_back(l.cells_per_radius);
    std::sort(g.cells.begin(), g.cells.end());
    // per variant: the base case (a variant's "case" replaces the study's) completed with what its
    // first complete run recorded
    if (options.case_key)
      for (const CompleteRun& r : complete_runs(db, s)) {
        if (g.keys.count(r.variant)) continue;
        json base = s.definition.value("case", json::object());
        for (const json& v : s.definition.value("variants", json::array()))
          if (v.value("name", "") == r.variant && v.contains("case")) base = v.at("case");
        std::optional<json> key;
        try {
          key = options.case_key(g.base_kind, base);
        } catch (const std::exception&) {
          // a base case this binary cannot read (another version's): it covers no run
        }
        if (key)
          g.keys[r.variant] = resolve_case_key(
              g.base_kind, *key, [&](const std::string& m) { return r.number(m); },
              [&](const std::string& m) { return r.text(m); });
      }
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace

Report build_report(const db::ReadOnlyDatabase& db, const std::vector<std::string>& names,
                    const KindQuantities& declared) {
  return build_report(db, names, ReportOptions{declared, {}, {}});
}

Report build_report(const db::ReadOnlyDatabase& db, const std::vector<std::string>& names,
                    const ReportOptions& options) {
  const KindQuantities& declared = options.declared;
  Report report;
  report.case_key = options.case_key;
  const auto all = db.query(
      "SELECT s.id, s.name, s.kind, s.file_path, s.file_sha256, s.tool_version, s.git_commit, s.host, "
      "s.created_at, "
      "s.definition, max(coalesce(s.runs_expected, 0), count(r.id)), sum(r.status = 'complete'), "
      "sum(r.status = 'failed') FROM studies s LEFT "
      "JOIN "
      "runs r ON r.study_id = s.id GROUP BY s.id ORDER BY s.id");
  std::map<std::string, StudyInfo> by_name;
  std::vector<std::string> order;
  for (const auto& row : all.rows) {
    StudyInfo s;
    s.id = std::get<std::int64_t>(row[0]);
    s.name = db::to_text(row[1]);
    s.kind = db::to_text(row[2]);
    s.file_path = db::to_text(row[3]);
    s.file_hash = db::to_text(row[4]);
    s.tool_version = db::to_text(row[5]);
    s.git_commit = db::to_text(row[6]);
    s.host = db::to_text(row[7]);
    s.created_at = db::to_text(row[8]);
    s.definition = json::parse(db::to_text(row[9]), nullptr, false);
    s.runs = std::get<std::int64_t>(row[10]);
    s.complete = std::holds_alternative<std::int64_t>(row[11]) ? std::get<std::int64_t>(row[11]) : 0;
    s.failed = std::holds_alternative<std::int64_t>(row[12]) ? std::get<std::int64_t>(row[12]) : 0;
    if (declared) s.declared = declared(s.kind);
    order.push_back(s.name);
    by_name.emplace(s.name, std::move(s));
  }
  // A study named twice is reported once, where it was first named.
  std::vector<std::string> wanted;
  for (const auto& n : names.empty() ? order : names)
    if (std::find(wanted.begin(), wanted.end(), n) == wanted.end()) wanted.push_back(n);
  for (const auto& n : wanted) {
    auto it = by_name.find(n);
    if (it == by_name.end()) {
      std::string known;
      for (const auto& k : order) known += (known.empty() ? "" : ", ") + k;
      throw std::invalid_argument("no study named '" + n + "' in " + db.path() +
                                  (known.empty() ? " (it has no studies)" : " (studies: " + known + ")"));
    }
    report.studies.push_back(it->second);
  }
  if (report.studies.empty())
    throw std::invalid_argument("the database " + db.path() + " has no studies to report");
  report.grid_studies = grid_studies(db, by_name, order, options);
  report.title = report.studies.size() == 1
                     ? "beamride report: " + report.studies[0].name
                     : "beamride report: " + std::to_string(report.studies.size()) + " studies";
  // Kind sections, one builder call per kind with all of its studies (for comparisons).
  std::vector<std::string> kinds;
  std::map<std::string, std::vector<StudyInfo>> of_kind;
  for (const auto& s : report.studies) {
    if (!of_kind.count(s.kind)) kinds.push_back(s.kind);
    of_kind[s.kind].push_back(s);
  }
  for (const auto& k : kinds) {
    auto b = section_builders().find(k);
    if (b == section_builders().end()) continue;
    const std::size_t first = report.sections.size();
    b->second(db, of_kind[k], report);
    for (std::size_t i = first; i < report.sections.size(); ++i)
      label_figures(report.sections[i], of_kind[k]);
  }
  for (const auto& s : report.studies) add_run_summary(db, s, report);
  return report;
}

}  // namespace beamride::reports

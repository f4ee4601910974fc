// Report sections of `optimizer_benchmark` studies: convergence (median and interquartile band
// over seeds of the best-so-far error against evaluations, per variant and problem), the
// fraction of runs that reached the target against evaluations (an ECDF, as in COCO's
// runtime distributions), and a summary table.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

namespace {

std::vector<double> sorted_finite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  std::sort(v.begin(), v.end());
  return v;
}

// About 60 evaluation counts from 1 to n, evenly spaced in log scale.
std::vector<std::int64_t> log_grid(std::int64_t n) {
  std::set<std::int64_t> g;
  for (int i = 0; i <= 60; ++i)
    g.insert(std::max<std::int64_t>(1, std::llround(std::pow(static_cast<double>(n), i / 60.0))));
  g.insert(n);
  return {g.begin(), g.end()};
}

struct BenchmarkRun {
  std::int64_t id = 0;
  std::string variant, problem;
  std::int64_t seed = 0;
  CompleteRun metrics;             // through the checked reader: a name the kind does not declare is an error
  std::vector<double> best_error;  // best feasible f − f* after k + 1 evaluations (inf before any)

  double get(const char* name) const { return metrics.number(name); }
};
using BenchmarkRuns = std::map<std::int64_t, BenchmarkRun>;
// The runs of one (problem, variant).
using Groups = std::map<std::pair<std::string, std::string>, std::vector<const BenchmarkRun*>>;

constexpr double kFloor = 1e-16;  // errors below are drawn at the floor of the log axis

// The complete runs, each with its problem ("rosenbrock 4-D", from its run_params).
BenchmarkRuns load_benchmark_runs(const db::ReadOnlyDatabase& db, const std::string& study) {
  const auto rows = db.query(
      "SELECT r.id, r.variant, r.seed, f.text, d.value FROM runs r JOIN studies s ON s.id = r.study_id "
      "LEFT JOIN run_params f ON f.run_id = r.id AND f.name = 'function' "
      "LEFT JOIN run_params d ON d.run_id = r.id AND d.name = 'dimension' "
      "WHERE s.name = ?1 AND r.status = 'complete' ORDER BY r.id",
      {study});
  BenchmarkRuns runs;
  for (const auto& row : rows.rows) {
    BenchmarkRun r;
    r.id = std::get<std::int64_t>(row[0]);
    r.variant = db::to_text(row[1]);
    r.seed = static_cast<std::int64_t>(db::to_double(row[2]));
    r.problem = db::to_text(row[3]) + " " + db::to_text(row[4]) + "-D";
    runs[r.id] = std::move(r);
  }
  return runs;
}

// Numeric metrics and text metrics (optimizer_status, …) of those runs.
void load_metrics(const db::ReadOnlyDatabase& db, const StudyInfo& study, BenchmarkRuns& runs) {
  for (CompleteRun& c : complete_runs(db, study))
    if (auto it = runs.find(c.id); it != runs.end()) it->second.metrics = std::move(c);
}

// The best feasible error so far after each evaluation (a failed or infeasible one changes nothing).
void load_best_errors(const db::ReadOnlyDatabase& db, const std::string& study, BenchmarkRuns& runs) {
  const auto rows = db.query(
      "SELECT e.run_id, e.seq, e.f, e.status, x.value FROM evaluations e JOIN runs r ON r.id = e.run_id "
      "JOIN studies s ON s.id = r.study_id LEFT JOIN evaluation_extras x ON x.run_id = e.run_id AND "
      "x.seq = e.seq AND x.name = 'violation' WHERE s.name = ?1 AND r.status = 'complete' "
      "ORDER BY e.run_id, e.seq",
      {study});
  for (const auto& row : rows.rows) {
    auto it = runs.find(std::get<std::int64_t>(row[0]));
    if (it == runs.end()) continue;
    BenchmarkRun& r = it->second;
    const double f_opt = std::isnan(r.get("f_opt")) ? 0.0 : r.get("f_opt");
    double best = r.best_error.empty() ? INFINITY : r.best_error.back();
    const bool feasible = std::holds_alternative<std::nullptr_t>(row[4]) || db::to_double(row[4]) == 0.0;
    const double f = db::to_double(row[2]);
    if (db::to_text(row[3]) == "ok" && feasible && std::isfinite(f)) best = std::min(best, f - f_opt);
    r.best_error.push_back(best);
  }
}

// Median and quartiles over seeds of the best-so-far error, per problem and variant, on a log grid
// of evaluation counts (a run that stopped early keeps its final error).
json convergence_values(const Groups& groups) {
  json values = json::array();
  for (const auto& [key, members] : groups) {
    std::int64_t n = 0;
    for (const BenchmarkRun* r : members)
      n = std::max<std::int64_t>(n, static_cast<std::int64_t>(r->best_error.size()));
    if (n == 0) continue;
    for (std::int64_t k : log_grid(n)) {
      std::vector<double> v;
      for (const BenchmarkRun* r : members)
        if (!r->best_error.empty())
          v.push_back(
              r->best_error[static_cast<std::size_t>(std::min<std::int64_t>(k, r->best_error.size()) - 1)]);
      v = sorted_finite(v);
      if (v.empty()) continue;
      auto at = [&](double q) { return std::max(kFloor, quantile(v, q)); };
      values.push_back({{"problem", key.first},
                        {"variant", key.second},
                        {"evaluations", k},
                        {"median", at(0.5)},
                        {"q1", at(0.25)},
                        {"q3", at(0.75)},
                        {"runs", v.size()}});
    }
  }
  return values;
}

Figure convergence_figure(json values) {
  Figure f;
  f.title = "Convergence: best-so-far error against evaluations";
  const json x = {{"field", "evaluations"},
                  {"type", "quantitative"},
                  {"scale", {{"type", "log"}}},
                  {"title", "evaluations"}};
  f.vega_lite = {
      {"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
      {"data", {{"values", std::move(values)}}},
      {"facet", {{"column", {{"field", "problem"}, {"type", "nominal"}, {"title", nullptr}}}}},
      {"resolve", {{"scale", {{"y", "independent"}}}}},
      {"spec",
       {{"width", 260},
        {"height", 200},
        {"layer",
         {{{"mark", {{"type", "area"}, {"opacity", 0.2}}},
           {"encoding",
            {{"x", x},
             {"y",
              {{"field", "q1"}, {"type", "quantitative"}, {"scale", {{"type", "log"}}}, {"title", "f - f*"}}},
             {"y2", {{"field", "q3"}}},
             {"color", {{"field", "variant"}, {"type", "nominal"}}}}}},
          {{"mark", {{"type", "line"}}},
           {"encoding",
            {{"x", x},
             {"y", {{"field", "median"}, {"type", "quantitative"}, {"scale", {{"type", "log"}}}}},
             {"color", {{"field", "variant"}, {"type", "nominal"}}},
             {"tooltip", json::array({{{"field", "variant"}},
                                      {{"field", "evaluations"}},
                                      {{"field", "median"}},
                                      {{"field", "q1"}},
                                      {{"field", "q3"}},
                                      {{"field", "runs"}}})}}}}}}}}};
  f.caption = "Median (line) and interquartile band (shaded) over seeds, per variant; log-log axes.";
  return f;
}

// Per variant, over every problem and seed: the fraction of runs that had reached the target after
// k evaluations.
json ecdf_values(const BenchmarkRuns& runs) {
  std::map<std::string, std::vector<double>> to_target;  // variant -> evaluations (inf = never)
  std::int64_t n_max = 1;
  for (const auto& [id, r] : runs) {
    const double to = r.get("evaluations_to_target");
    to_target[r.variant].push_back(std::isnan(to) ? INFINITY : to);
    n_max = std::max<std::int64_t>(n_max, static_cast<std::int64_t>(r.best_error.size()));
  }
  json values = json::array();
  for (const auto& [variant, v] : to_target)
    for (std::int64_t k : log_grid(n_max)) {
      const auto reached =
          std::count_if(v.begin(), v.end(), [&](double e) { return e <= static_cast<double>(k); });
      values.push_back({{"variant", variant},
                        {"evaluations", k},
                        {"fraction", static_cast<double>(reached) / static_cast<double>(v.size())}});
    }
  return values;
}

Figure ecdf_figure(json values) {
  Figure f;
  f.title = "Runs that reached the target against evaluations (ECDF)";
  f.vega_lite = {{"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
                 {"data", {{"values", std::move(values)}}},
                 {"width", 420},
                 {"height", 240},
                 {"mark", {{"type", "line"}, {"interpolate", "step-after"}}},
                 {"encoding",
                  {{"x", {{"field", "evaluations"}, {"type", "quantitative"}, {"scale", {{"type", "log"}}}}},
                   {"y",
                    {{"field", "fraction"},
                     {"type", "quantitative"},
                     {"scale", {{"domain", {0, 1}}}},
                     {"title", "fraction of runs at the target"}}},
                   {"color", {{"field", "variant"}, {"type", "nominal"}}}}}};
  f.caption =
      "Over every problem and seed of each variant; the target is f* + target_gap unless the study sets "
      "it.";
  return f;
}

// One row per problem and variant: runs, reached, medians and quartiles over seeds, statuses.
Table summary_table(const Groups& groups) {
  Table t;
  t.title = "Per problem and variant, over seeds";
  t.columns = {"problem",       "variant",  "runs",     "reached target",     "median best f",
               "median error",  "error q1", "error q3", "median evaluations", "median evals to target",
               "median wall s", "statuses"};
  for (const auto& [key, members] : groups) {
    std::vector<double> best, err, evals, tt, wall;
    std::map<std::string, int> statuses;
    int reached = 0;
    for (const BenchmarkRun* r : members) {
      best.push_back(r->get("best_f"));
      err.push_back(r->get("error"));
      evals.push_back(r->get("evaluations"));
      wall.push_back(r->get("wall_s"));
      if (r->get("target_reached") == 1.0) {
        ++reached;
        tt.push_back(r->get("evaluations_to_target"));
      }
      const std::string st = r->metrics.text("optimizer_status");
      ++statuses[st.empty() ? "?" : st];
    }
    best = sorted_finite(best);
    err = sorted_finite(err);
    evals = sorted_finite(evals);
    tt = sorted_finite(tt);
    wall = sorted_finite(wall);
    std::string st;
    for (const auto& [name, count] : statuses)
      st += (st.empty() ? "" : ", ") + name + " " + std::to_string(count);
    auto cell = [](double v) { return std::isfinite(v) ? db::Value(v) : db::Value(nullptr); };
    t.rows.push_back({key.first, key.second, static_cast<std::int64_t>(members.size()),
                      std::to_string(reached) + "/" + std::to_string(members.size()),
                      cell(quantile(best, 0.5)), cell(quantile(err, 0.5)), cell(quantile(err, 0.25)),
                      cell(quantile(err, 0.75)), cell(quantile(evals, 0.5)), cell(quantile(tt, 0.5)),
                      cell(quantile(wall, 0.5)), st});
  }
  t.caption = "error = best feasible f − f*; evaluations to target over the runs that reached it.";
  return t;
}

}  // namespace

void optimizer_benchmark_sections(const db::ReadOnlyDatabase& db, const std::vector<StudyInfo>& studies,
                                  Report& report) {
  for (const auto& s : studies) {
    BenchmarkRuns runs = load_benchmark_runs(db, s.name);
    load_metrics(db, s, runs);
    load_best_errors(db, s.name, runs);
    Groups groups;
    for (const auto& [id, r] : runs) groups[{r.problem, r.variant}].push_back(&r);

    Section sec;
    sec.title = s.name + ": optimizer benchmark";
    sec.paragraphs.push_back(
        "Each run puts one optimizer variant on one test problem from one seed. Error = best feasible "
        "objective value found so far minus the known optimum f*. The band is the interquartile range over "
        "seeds, the line the median; a run that stopped early keeps its final error. Errors below 1e-16 are "
        "drawn at 1e-16.");
    if (json conv = convergence_values(groups); !conv.empty())
      sec.figures.push_back(convergence_figure(std::move(conv)));
    if (json ecdf = ecdf_values(runs); !ecdf.empty()) sec.figures.push_back(ecdf_figure(std::move(ecdf)));
    sec.tables.push_back(summary_table(groups));
    if (runs.empty()) sec.paragraphs.push_back("No complete runs yet.");
    report.sections.push_back(std::move(sec));
  }
}

}  // namespace beamride::reports

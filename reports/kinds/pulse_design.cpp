// Report sections of `pulse_design` studies (docs/pulse_design.md): the design problem; the
// objective against the evaluation for each optimizer (every evaluation and the best feasible so
// far); a table of each optimizer's best design, its cost and its use of the evaluation cache; the
// best designs' parameters and pulse results beside the reference design's; and the best design's
// pulse (axial and lateral force histories) beside the reference's.
#include <cmath>
#include <map>
#include <string>

#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

namespace {

std::string problem_text(const json& d) {
  const json& o = d.value("objective", json::object());
  std::string s =
      std::string(o.value("goal", "") == "maximize" ? "Maximise " : "Minimise ") +
      (o.value("absolute", false) ? "|" + o.value("quantity", "?") + "|" : o.value("quantity", "?")) +
      " of the coupled pulse over ";
  std::string vars;
  for (const auto& v : d.value("design", json::array()))
    vars += (vars.empty() ? "" : ", ") + v.value("name", "?") + " in [" + v.at("lower").dump() + ", " +
            v.at("upper").dump() + "]";
  s += vars;
  std::string cons;
  for (const auto& c : d.value("constraints", json::array())) {
    std::string b;
    for (const char* k : {"min", "max", "min_fraction_of_reference", "max_fraction_of_reference"})
      if (c.contains(k)) b = std::string(k) + " " + c.at(k).dump();
    cons += (cons.empty() ? "" : "; ") + c.value("quantity", "?") + " " + b;
  }
  if (!cons.empty()) s += ", subject to " + cons;
  const json& pulse = d.value("pulse", json::object());
  s += ". Reference design: the vehicle file " + pulse.value("vehicle", std::string("?")) +
       " at resolution " + pulse.value("resolution", json("coarse")).dump() + ", source " +
       pulse.value("source", std::string("rays")) +
       ". The objective f is the quantity (negated when maximised) divided by " +
       (o.value("scale", 0.0) > 0
            ? "the study's scale " + o.at("scale").dump()
            : std::string("its magnitude at the reference design (so f = -1 or +1 there; 1 "
                          "when that magnitude is 0)")) +
       "; the reference's f is the metric reference_objective. Every evaluation is one coupled flow-solver "
       "pulse, read from the evaluation cache when the same design was computed before.";
  return s;
}

// A text metric as a table cell: NULL when the run did not record it.
db::Value text_cell(const CompleteRun& c, const std::string& name) {
  const std::string t = c.text(name);
  return t.empty() ? db::Value{nullptr} : db::Value{t};
}

}  // namespace

void pulse_design_sections(const db::ReadOnlyDatabase& db, const std::vector<StudyInfo>& studies,
                           Report& report) {
  for (const auto& s : studies) {
    Section sec;
    sec.title = s.name + ": design with the coupled pulse as the objective";
    sec.paragraphs.push_back(problem_text(s.definition));
    // The metrics through the checked reader: a name pulse_design does not declare is an error.
    const std::vector<CompleteRun> runs = complete_runs(db, s);
    if (runs.empty()) {
      sec.paragraphs.push_back("No complete runs.");
      report.sections.push_back(std::move(sec));
      continue;
    }
    const json design = s.definition.value("design", json::array());
    const json objective = s.definition.value("objective", json::object());
    const std::string quantity = objective.value("quantity", "");

    // Cost and cache use per run.
    Table cost;
    cost.title = "Optimizers: best objective, evaluations and the evaluation cache";
    cost.columns = {"variant",  "seed",           "optimizer", "best_objective", "improvement",
                    "feasible", "evaluations",    "computed",  "cache_hits",     "replayed",
                    "failed",   "s_per_computed", "status"};
    // The best designs beside the reference.
    Table designs;
    designs.title = "Best design of each optimizer against the reference";
    designs.columns = {"design"};
    for (const auto& v : design) designs.columns.push_back(v.value("name", "?"));
    const std::vector<std::string> results = {quantity, "impulse_x_Ns", "impulse_y_Ns", "dOmega_z_radps",
                                              "interaction_time_s"};
    for (std::size_t k = 0; k < results.size(); ++k)
      if (k == 0 || results[k] != quantity) designs.columns.push_back(results[k]);
    auto design_row = [&](const CompleteRun& c, const std::string& label, const std::string& prefix) {
      std::vector<db::Value> row{label};
      for (const auto& v : design) row.push_back(c.number(prefix + v.value("name", "?")));
      for (std::size_t k = 0; k < results.size(); ++k)
        if (k == 0 || results[k] != quantity) row.push_back(c.number(prefix + results[k]));
      return row;
    };
    json convergence = json::array(), forces = json::array();
    bool reference_done = false;
    for (const CompleteRun& c : runs) {
      const std::int64_t run = c.id;
      const std::string variant = c.variant.empty() ? "run " + std::to_string(run) : c.variant;
      cost.rows.push_back({c.variant, c.seed, text_cell(c, "optimizer"), c.number("best_objective"),
                           c.number("improvement"), c.number("feasible"), c.number("evaluations"),
                           c.number("computed_evaluations"), c.number("cache_hits"),
                           c.number("replayed_evaluations"), c.number("failed_evaluations"),
                           c.number("seconds_per_computed_evaluation"), text_cell(c, "optimizer_status")});
      if (!reference_done) designs.rows.push_back(design_row(c, "reference", "reference."));
      designs.rows.push_back(design_row(c, variant + " best", "best."));

      // Objective against evaluation: each one, and the best feasible so far.
      const auto ev = db.query(
          "SELECT e.seq, e.status, (SELECT value FROM evaluation_extras WHERE run_id = e.run_id AND seq = "
          "e.seq AND "
          "name = 'objective'), (SELECT value FROM evaluation_extras WHERE run_id = e.run_id AND seq = e.seq "
          "AND "
          "name = 'violation'), (SELECT value FROM evaluation_extras WHERE run_id = e.run_id AND seq = e.seq "
          "AND "
          "name = 'cache_hit') FROM evaluations e WHERE e.run_id = ?1 ORDER BY e.seq",
          {run});
      double best = INFINITY;
      for (const auto& e : ev.rows) {
        const double f = db::to_double(e[2]), violation = db::to_double(e[3]);
        const bool ok = db::to_text(e[1]) == "ok" && std::isfinite(f);
        const bool feasible = ok && !(violation > 1e-9);
        if (feasible) best = std::min(best, f);
        json p = {{"evaluation", std::get<std::int64_t>(e[0]) + 1},
                  {"variant", variant},
                  {"feasible", feasible ? "feasible"
                               : ok     ? "infeasible"
                                        : "failed"},
                  {"cached", db::to_double(e[4]) > 0 ? "from the cache" : "computed"}};
        if (ok) p["objective"] = f;
        if (std::isfinite(best)) p["best_so_far"] = best;
        convergence.push_back(p);
      }
      // Pulse histories: the reference once, every run's best.
      const auto series = db.query(
          "SELECT name, t, value FROM series WHERE run_id = ?1 AND name IN ('reference.Fx_N', "
          "'reference.Fy_N', "
          "'best.Fx_N', 'best.Fy_N') ORDER BY name, i",
          {run});
      for (const auto& sr : series.rows) {
        const std::string name = db::to_text(sr[0]);
        const bool is_reference = name.rfind("reference.", 0) == 0;
        if (is_reference && reference_done) continue;
        forces.push_back(
            {{"t_ms", 1e3 * db::to_double(sr[1])},
             {"force_N", db::to_double(sr[2])},
             {"component", name.substr(name.find('.') + 1) == "Fx_N" ? "axial Fx" : "lateral Fy"},
             {"design", is_reference ? std::string("reference") : variant + " best"}});
      }
      reference_done = true;
    }
    cost.caption =
        "best_objective: the scaled objective f of the best feasible design (the reference has -1 when "
        "maximising, "
        "+1 when minimising); improvement = f(reference) - best_objective. computed: pulses this run "
        "computed; "
        "cache_hits: evaluations read from the evaluation cache (replayed: recorded by a killed attempt of "
        "the same "
        "run); s_per_computed: wall seconds per computed pulse.";
    sec.tables.push_back(std::move(cost));
    designs.caption =
        "Design variables and pulse results (N s, rad/s, s) of the reference and of each best design.";
    sec.tables.push_back(std::move(designs));

    Figure conv;
    conv.title = "Objective against evaluation, per optimizer";
    conv.caption =
        "Points: every evaluation (scaled objective, without penalty); line: the best feasible so far. "
        "Failed "
        "evaluations (invalid designs) have no point.";
    json spec = vega_lite(json::array());
    spec.erase("data");
    spec["data"] = {{"values", convergence}};
    json points = {
        {"mark", {{"type", "point"}, {"size", 25}}},
        {"encoding",
         {{"x", {{"field", "evaluation"}, {"type", "quantitative"}}},
          {"y", {{"field", "objective"}, {"type", "quantitative"}, {"title", "scaled objective f"}}},
          {"color", {{"field", "variant"}, {"type", "nominal"}}},
          {"shape", {{"field", "feasible"}, {"type", "nominal"}}},
          {"tooltip", json::array({{{"field", "variant"}},
                                   {{"field", "evaluation"}},
                                   {{"field", "objective"}},
                                   {{"field", "cached"}}})}}}};
    json line = {{"mark", {{"type", "line"}, {"interpolate", "step-after"}}},
                 {"encoding",
                  {{"x", {{"field", "evaluation"}, {"type", "quantitative"}}},
                   {"y", {{"field", "best_so_far"}, {"type", "quantitative"}}},
                   {"color", {{"field", "variant"}, {"type", "nominal"}}}}}};
    spec["layer"] = json::array({points, line});
    conv.vega_lite = spec;
    sec.figures.push_back(std::move(conv));

    if (!forces.empty()) {
      Figure f;
      f.title = "The best designs' pulses beside the reference's";
      f.caption =
          "Blast force on the vehicle against time during the pulse (tilt-aligned frame, histories sampled "
          "for the cache).";
      json fs = vega_lite(forces);
      fs["mark"] = {{"type", "line"}};
      fs["encoding"] = {{"x", {{"field", "t_ms"}, {"type", "quantitative"}, {"title", "time (ms)"}}},
                        {"y", {{"field", "force_N"}, {"type", "quantitative"}, {"title", "force (N)"}}},
                        {"color", {{"field", "design"}, {"type", "nominal"}}},
                        {"row", {{"field", "component"}, {"type", "nominal"}}}};
      fs["resolve"] = {{"scale", {{"y", "independent"}}}};
      fs["height"] = 200;
      f.vega_lite = fs;
      sec.figures.push_back(std::move(f));
    }
    report.sections.push_back(std::move(sec));
  }
}

}  // namespace beamride::reports

// Report sections of `reference_area_scaling` studies: the mismatch against β with each
// optimizer's optimum and the analytic β = 1 (Eq. 36); vertical velocity and altitude histories of
// the reference and of each mass under geometric scaling and under the found law (the paper's
// Fig. 3b, then corrected); a table of optima per optimizer with the evaluations used.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "reports/paper.hpp"
#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

namespace {}  // namespace

void reference_area_scaling_sections(const db::ReadOnlyDatabase& db, const std::vector<StudyInfo>& studies,
                                     Report& report) {
  for (const auto& s : studies) {
    Section sec;
    sec.title = s.name + ": reference-area law for equivalent multi-pulse flights";
    sec.paragraphs.push_back(
        "Each candidate set of scaling exponents flies the scaled vehicle and the 32.5-g reference with the "
        "same "
        "deterministic controller from offsets scaled by r/r0; the objective is the mean over pulses of the "
        "squared, "
        "scaled differences of altitude, vertical velocity, lateral offset / r and angular offset "
        "(docs/flight.md). "
        "Eq. 36 with Phi_d/Phi_d0 = k^(beta-1) = 1 gives beta = 1 analytically; geometric scaling is beta = "
        "2/3.");
    // run_id, variant, seed, then the metrics in this order
    const auto runs =
        declared_metrics(db, s,
                         {"mass_kg", "area_exponent", "mismatch", "mismatch_geometric", "mismatch_analytic",
                          "evaluations", "status", "design", "map_similarity"});
    if (runs.rows.empty()) {
      sec.paragraphs.push_back("No complete runs.");
      report.sections.push_back(std::move(sec));
      continue;
    }
    Table t;
    t.title = "Optima per optimizer";
    t.columns = {"variant",         "seed",          "mass_kg",     "design", "area_exponent", "mismatch",
                 "mismatch_at_2/3", "mismatch_at_1", "evaluations", "status", "map_similarity"};
    json curve = json::array(), optima = json::array();
    for (const auto& row : runs.rows) {
      const std::string variant = db::to_text(row[1]);
      const double mass = db::to_double(row[3]);
      t.rows.push_back(
          {row[1], row[2], row[3], row[10], row[4], row[5], row[6], row[7], row[8], row[9], row[11]});
      const std::string label = mass_label(mass);
      if (!std::isnan(db::to_double(row[4])))
        optima.push_back({{"beta", db::to_double(row[4])},
                          {"mismatch", std::max(db::to_double(row[5]), 1e-12)},
                          {"mass", label},
                          {"variant", variant}});
      // The objective along beta: every evaluation of runs whose only design variable is beta.
      if (db::to_text(row[10]) != "area") continue;
      const auto ev = db.query("SELECT x0, f FROM evaluations WHERE run_id = ?1 AND nx > 0 ORDER BY x0",
                               {std::get<std::int64_t>(row[0])});
      for (const auto& e : ev.rows)
        curve.push_back({{"beta", db::to_double(e[0])},
                         {"mismatch", std::max(db::to_double(e[1]), 1e-12)},
                         {"mass", label},
                         {"variant", variant}});
    }
    t.caption =
        "map_similarity: how the data-map holds for the found law's vehicle: exact when it is dynamically "
        "similar to the map's (the paper's length, inertia and energy exponents), extrapolated when the "
        "increments are carried by the impulse laws (docs/datamap.md#scaling-to-another-vehicle).";
    sec.tables.push_back(std::move(t));
    std::vector<paper::Comparison> cmp;
    for (const auto& row : runs.rows)
      if (const double beta = db::to_double(row[4]); std::isfinite(beta))
        cmp.push_back({"beta found, " + mass_label(db::to_double(row[3])) + " " + db::to_text(row[1]),
                       paper::kAreaExponent.value, beta, "", paper::kAreaExponent.where});
    if (!cmp.empty())
      sec.tables.push_back(paper::beside_the_paper(
          cmp,
          "The paper's beta = 1 is Eq. 36's analytic answer (Phi_d/Phi_d0 = k^(beta-1) = 1); beamride's is "
          "each optimizer's optimum of the flight mismatch."));
    if (!curve.empty()) {
      Figure f;
      f.title = "Mismatch against the reference-area exponent beta";
      f.caption =
          "Every evaluation (small points), each optimizer's optimum (large marks), "
          "geometric scaling beta = 2/3 and the analytic beta = 1 (rules).";
      json spec = vega_lite(json::array());
      spec.erase("data");
      json points = {
          {"data", {{"values", curve}}},
          {"mark", {{"type", "point"}, {"filled", true}, {"size", 20}}},
          {"encoding",
           {{"x", {{"field", "beta"}, {"type", "quantitative"}, {"title", "beta (S = k^beta S0)"}}},
            {"y",
             {{"field", "mismatch"},
              {"type", "quantitative"},
              {"scale", {{"type", "log"}}},
              {"title", "mismatch"}}},
            {"color", {{"field", "mass"}, {"type", "nominal"}}},
            {"shape", {{"field", "variant"}, {"type", "nominal"}}}}}};
      json marks = {
          {"data", {{"values", optima}}},
          {"mark", {{"type", "point"}, {"size", 160}, {"strokeWidth", 2}}},
          {"encoding",
           {{"x", {{"field", "beta"}, {"type", "quantitative"}}},
            {"y", {{"field", "mismatch"}, {"type", "quantitative"}, {"scale", {{"type", "log"}}}}},
            {"color", {{"field", "mass"}, {"type", "nominal"}}},
            {"shape", {{"field", "variant"}, {"type", "nominal"}}},
            {"tooltip",
             json::array({{{"field", "variant"}}, {{"field", "beta"}}, {{"field", "mismatch"}}})}}}};
      json rules = {
          {"data",
           {{"values", json::array({{{"beta", 2.0 / 3.0}, {"law", "geometric 2/3"}},
                                    {{"beta", 1.0}, {"law", "analytic 1 (Eq. 36)"}}})}}},
          {"mark", {{"type", "rule"}, {"strokeDash", {4, 4}}}},
          {"encoding",
           {{"x", {{"field", "beta"}, {"type", "quantitative"}}}, {"tooltip", {{"field", "law"}}}}}};
      spec["layer"] = json::array({points, marks, rules});
      f.vega_lite = spec;
      sec.figures.push_back(std::move(f));
    }
    // Histories of the first run per mass: reference, geometric, found.
    std::map<double, std::int64_t> first_run;
    for (const auto& row : runs.rows)
      first_run.emplace(db::to_double(row[3]), std::get<std::int64_t>(row[0]));
    json hist = json::array();
    bool reference_done = false;
    for (const auto& [mass, id] : first_run) {
      const auto series = db.query(
          "SELECT name, t, value FROM series WHERE run_id = ?1 AND (name LIKE '%.vertical_velocity_mps' OR "
          "name LIKE "
          "'%.altitude_m') ORDER BY name, i",
          {id});
      for (const auto& row : series.rows) {
        const std::string name = db::to_text(row[0]);
        const std::string which = name.substr(0, name.find('.'));
        const std::string quantity = name.substr(name.find('.') + 1);
        if (which == "reference" && reference_done) continue;
        const std::string curve_name =
            which == "reference" ? "32.5 g reference"
                                 : mass_label(mass) + (which == "found" ? " found law" : " geometric");
        hist.push_back({{"t_s", db::to_double(row[1])},
                        {"value", db::to_double(row[2])},
                        {"quantity", quantity},
                        {"curve", curve_name}});
      }
      reference_done = true;
    }
    for (const char* quantity : {"vertical_velocity_mps", "altitude_m"}) {
      json values = json::array();
      for (const auto& v : hist)
        if (v["quantity"] == quantity) values.push_back(v);
      if (values.empty()) continue;
      Figure f;
      const bool vel = std::string(quantity) == "vertical_velocity_mps";
      f.title = vel ? "Vertical velocity: geometric scaling (Fig. 3b) and the found law"
                    : "Altitude: geometric scaling and the found law";
      f.caption =
          "At the pulses (state before each pulse). Under geometric scaling the heavier vehicles are faster; "
          "with the found area law their histories lie on the reference's.";
      json spec = vega_lite(values);
      spec["mark"] = {{"type", "line"}};
      spec["encoding"] = {{"x", {{"field", "t_s"}, {"type", "quantitative"}, {"title", "time (s)"}}},
                          {"y",
                           {{"field", "value"},
                            {"type", "quantitative"},
                            {"title", vel ? "vertical velocity (m/s)" : "altitude (m)"}}},
                          {"color", {{"field", "curve"}, {"type", "nominal"}}}};
      f.vega_lite = spec;
      sec.figures.push_back(std::move(f));
    }
    report.sections.push_back(std::move(sec));
  }
}

}  // namespace beamride::reports

// Report sections of `scaling_theory` studies: the scaled vehicles (the paper's Eqs. 23–24), a
// comparison with the values the paper prints, and a log–log plot of r, S, E, I against mass.
#include <cmath>
#include <map>

#include "reports/paper.hpp"
#include "reports/report.hpp"

namespace beamride::reports {

using nlohmann::json;

namespace {

double number(const db::QueryResult& r, const std::vector<db::Value>& row, const std::string& column) {
  const int i = r.column(column);
  if (i < 0) return std::nan("");
  return db::to_double(row[i]);
}

// Values printed in the paper (Eqs. 23, 24, 34, 37), kept in reports/paper.hpp.
constexpr double kPaperLimitVelocity = paper::kLimitVelocity.value;

}  // namespace

void scaling_theory_sections(const db::ReadOnlyDatabase& db, const std::vector<StudyInfo>& studies,
                             Report& report) {
  for (const auto& s : studies) {
    Section sec;
    sec.title = s.name + ": scaling theory";
    sec.paragraphs.push_back(
        "Each run scales the reference vehicle to one mass with r = k^a r0, S = k^beta S0, I = k^xi I0, E = "
        "k^eps E0 "
        "(k = m/m0; Eqs. 14, 15, 22), t* from Eq. 25, the interaction time from Eq. 31, the limit velocity "
        "from "
        "Eq. 29 with the impulse k_b E (Eq. 30), and the drag-term ratio Phi_d/Phi_d0 = k^(beta-1) (Eq. "
        "37).");
    const auto m = db::metrics_table(db, s.name);
    Table t;
    t.title = "Scaled vehicles (Eqs. 23-24 for 10 kg and 1 kg)";
    t.columns = {"variant",
                 "seed",
                 "mass_kg",
                 "radius_m",
                 "area_m2",
                 "energy_J",
                 "Ixx_kgm2",
                 "Iyy_kgm2",
                 "Izz_kgm2",
                 "tstar_s",
                 "interaction_time_s",
                 "limit_velocity_mps",
                 "drag_term_ratio"};
    json points = json::array();
    Table cmp;
    cmp.title = "Against the values printed in the paper";
    cmp.columns = {"mass_kg", "quantity", "paper", "beamride", "relative difference"};
    for (const auto& row : m.rows) {
      const int status = m.column("status");
      if (status >= 0 && db::to_text(row[status]) != "complete") continue;
      std::vector<db::Value> out = {row[m.column("variant")], row[m.column("seed")]};
      const std::string mass_col = m.column("metric.mass_kg") >= 0 ? "metric.mass_kg" : "mass_kg";
      const double mass = number(m, row, mass_col);
      out.emplace_back(mass);
      for (std::size_t c = 3; c < t.columns.size(); ++c) out.emplace_back(number(m, row, t.columns[c]));
      t.rows.push_back(std::move(out));
      const std::map<std::string, std::string> quantities = {
          {"radius_m", "r"}, {"area_m2", "S"}, {"energy_J", "E"}, {"Ixx_kgm2", "Ixx"}, {"Iyy_kgm2", "Iyy"}};
      for (const auto& [col, label] : quantities) {
        points.push_back(
            {{"study", s.name}, {"mass_kg", mass}, {"quantity", label}, {"value", number(m, row, col)}});
      }
      for (const auto& p : paper::kScaledVehicles) {
        if (std::abs(mass - p.mass_kg) > 1e-9 * p.mass_kg) continue;
        auto add = [&](const char* q, double printed, double ours) {
          cmp.rows.push_back(
              {mass, std::string(q), printed, ours, paper::relative_difference(ours, printed)});
        };
        add("energy_J", p.energy_J, number(m, row, "energy_J"));
        add("Ixx_kgm2", p.ixx, number(m, row, "Ixx_kgm2"));
        add("Iyy_kgm2", p.iyy, number(m, row, "Iyy_kgm2"));
        add("drag_term_ratio", p.drag_ratio, number(m, row, "drag_term_ratio"));
        add("limit_velocity_mps", kPaperLimitVelocity, number(m, row, "limit_velocity_mps"));
      }
    }
    sec.tables.push_back(std::move(t));
    if (!cmp.rows.empty()) {
      cmp.caption =
          "The paper rounds E to two figures (1.3e4, 1.3e5 J) and quotes u_lim = 104 m/s; 0.319 and 0.148 "
          "are "
          "(m0/m)^(1/3) of Eq. 37.";
      sec.tables.push_back(std::move(cmp));
    }
    Figure f;
    f.title = "Scaled quantities against vehicle mass (log-log)";
    f.caption =
        "Slopes are the scaling exponents: 1/3 for r, 2/3 for S, 1 for E and 4/3 for I with the paper's "
        "laws.";
    f.vega_lite = {{"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
                   {"width", 520},
                   {"height", 320},
                   {"data", {{"values", points}}},
                   {"mark", {{"type", "line"}, {"point", true}}},
                   {"encoding",
                    {{"x",
                      {{"field", "mass_kg"},
                       {"type", "quantitative"},
                       {"scale", {{"type", "log"}}},
                       {"title", "mass (kg)"}}},
                     {"y",
                      {{"field", "value"},
                       {"type", "quantitative"},
                       {"scale", {{"type", "log"}}},
                       {"title", "value (SI units)"}}},
                     {"color", {{"field", "quantity"}, {"type", "nominal"}}}}}};
    sec.figures.push_back(std::move(f));
    report.sections.push_back(std::move(sec));
  }
}

}  // namespace beamride::reports

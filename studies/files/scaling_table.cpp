#include "studies/files/scaling_table.hpp"

#include <fmt/core.h>

#include <cmath>

#include "core/dynamics/atmosphere.hpp"
#include "core/vehicle/scaling.hpp"
#include "studies/files/input_error.hpp"

namespace beamride::studies {

db::QueryResult scaling_table(const vehicle::Vehicle& reference, const std::vector<double>& masses_kg,
                              const vehicle::ScalingExponents& exponents, double ambient_density_kgm3,
                              const std::string& source, const std::string& mass_field) {
  db::QueryResult table;
  table.columns = {"mass_kg",  "mass_ratio",         "radius_m",           "area_m2",
                   "energy_J", "Ixx_kgm2",           "Iyy_kgm2",           "Izz_kgm2",
                   "tstar_s",  "interaction_time_s", "limit_velocity_mps", "drag_term_ratio"};
  for (double m : masses_kg)
    if (!(m > 0) || !std::isfinite(m))
      throw InputError(source, InputIssue{mass_field, "a finite mass > 0 kg", fmt::format("{}", m)});
  for (double m : masses_kg) {
    const auto s = vehicle::scale(reference, m, exponents, ambient_density_kgm3);
    const std::vector<double> values = {
        s.mass_kg,  s.mass_ratio,         s.radius_m,           s.area_m2,
        s.energy_J, s.inertia_kgm2[0],    s.inertia_kgm2[1],    s.inertia_kgm2[2],
        s.tstar_s,  s.interaction_time_s, s.limit_velocity_mps, s.drag_term_ratio};
    // A mass (or exponent) whose scaled quantities overflow a double has no answer to print.
    for (std::size_t i = 0; i < values.size(); ++i)
      if (!std::isfinite(values[i]))
        throw InputError(
            source,
            InputIssue{mass_field, "a mass whose scaled quantities are finite numbers with these exponents",
                       fmt::format("{} kg ({} = {})", m, table.columns[i], values[i])});
    std::vector<db::Value> cells;
    for (double v : values) cells.emplace_back(v);
    table.rows.push_back(std::move(cells));
  }
  return table;
}

double scaling_air_density(double altitude_m, std::optional<double> density_kgm3, const std::string& source,
                           const std::string& altitude_field, const std::string& density_field) {
  if (!(altitude_m >= dynamics::ussa_bottom_altitude_m && altitude_m <= dynamics::ussa_top_altitude_m))
    throw InputError(source, InputIssue{altitude_field,
                                        "an altitude from -5000 to 86000 m (the US Standard Atmosphere 1976)",
                                        fmt::format("{}", altitude_m)});
  if (density_kgm3 && !(*density_kgm3 > 0 && std::isfinite(*density_kgm3)))
    throw InputError(
        source, InputIssue{density_field, "a finite density > 0 kg/m^3", fmt::format("{}", *density_kgm3)});
  return density_kgm3.value_or(dynamics::ussa1976(altitude_m).density_kgm3);
}

}  // namespace beamride::studies

// The table of `beamride scaling` and beamride.scaling (docs/python.md): the scaled quantities of a
// vehicle at each mass (core/vehicle/scaling.hpp, Eqs. 14-37), one row per mass.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/vehicle/vehicle.hpp"
#include "db/query.hpp"

namespace beamride::studies {

// Columns mass_kg, mass_ratio, radius_m, area_m2, energy_J, Ixx_kgm2, Iyy_kgm2, Izz_kgm2, tstar_s,
// interaction_time_s, limit_velocity_mps, drag_term_ratio. Throws InputError(source) at mass_field for a
// mass that is not a finite number > 0 or whose scaled quantities overflow a double.
db::QueryResult scaling_table(const vehicle::Vehicle& reference, const std::vector<double>& masses_kg,
                              const vehicle::ScalingExponents& exponents, double ambient_density_kgm3,
                              const std::string& source, const std::string& mass_field);

// The air of t* and u_lim (docs/models.md, "Beam, atmosphere and gravity"): the US Standard Atmosphere
// 1976 at the launch altitude, or the named density (the paper's Eq. 34 takes 1.0). Throws
// InputError(source) at altitude_field for an altitude outside -5000 to 86000 m and at density_field
// for a density that is not a finite number > 0.
double scaling_air_density(double altitude_m, std::optional<double> density_kgm3, const std::string& source,
                           const std::string& altitude_field, const std::string& density_field);

}  // namespace beamride::studies

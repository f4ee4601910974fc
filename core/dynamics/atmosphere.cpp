#include "core/dynamics/atmosphere.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace beamride::dynamics {

namespace {

constexpr double g0 = 9.80665;                 // m/s²
constexpr double r_star = 8.31432;             // J/(mol K), the 1976 standard's value
constexpr double molar_mass = 0.0289644;       // kg/mol
constexpr double r_air = r_star / molar_mass;  // 287.053 J/(kg K)
constexpr double r_earth_ussa = 6356766.0;     // m, for the geopotential altitude
constexpr double gamma_air = 1.4;
constexpr double gmr = g0 * molar_mass / r_star;  // K/m, hydrostatic constant

struct Layer {
  double base_m;     // geopotential H_b
  double base_K;     // T_b
  double lapse_Kpm;  // L_b
  double base_Pa;    // p_b
};

// docs/models.md#beam-optics-and-thrust-decay; base pressures are re-derived from the layer formulas and
// agree with the table.
constexpr Layer layers[] = {
    {0.0, 288.15, -0.0065, 101325.0},     {11000.0, 216.65, 0.0, 22632.06},
    {20000.0, 216.65, 0.0010, 5474.889},  {32000.0, 228.65, 0.0028, 868.0187},
    {47000.0, 270.65, 0.0, 110.9063},     {51000.0, 270.65, -0.0028, 66.93887},
    {71000.0, 214.65, -0.0020, 3.956420},
};

void check_range(double z) {
  if (!(z >= ussa_bottom_altitude_m && z <= ussa_top_altitude_m))
    throw std::out_of_range("US Standard Atmosphere 1976: altitude " + std::to_string(z) +
                            " m is outside -5 km ... 86 km");
}

const Layer& layer_of(double h) {
  int b = 6;
  while (b > 0 && h < layers[b].base_m) --b;
  return layers[b];
}

void temperature_pressure(double z, double& t, double& p) {
  const double h = geopotential_altitude_m(z);
  const Layer& l = layer_of(h);
  t = l.base_K + l.lapse_Kpm * (h - l.base_m);
  if (l.lapse_Kpm != 0.0)
    p = l.base_Pa * std::pow(l.base_K / t, gmr / l.lapse_Kpm);
  else
    p = l.base_Pa * std::exp(-gmr * (h - l.base_m) / l.base_K);
}

}  // namespace

double geopotential_altitude_m(double z) {
  return r_earth_ussa * z / (r_earth_ussa + z);
}

AtmosphereState ussa1976(double z) {
  check_range(z);
  AtmosphereState s;
  temperature_pressure(z, s.temperature_K, s.pressure_Pa);
  s.density_kgm3 = s.pressure_Pa / (r_air * s.temperature_K);
  s.sound_speed_mps = std::sqrt(gamma_air * r_air * s.temperature_K);
  s.viscosity_Pas = 1.458e-6 * std::pow(s.temperature_K, 1.5) / (s.temperature_K + 110.4);  // Sutherland
  return s;
}

double ussa1976_density_kgm3(double z) {
  check_range(z);
  double t = 0, p = 0;
  temperature_pressure(z, t, p);
  return p / (r_air * t);
}

}  // namespace beamride::dynamics

// U.S. Standard Atmosphere 1976, 0–86 km geometric altitude (docs/models.md#beam-optics-and-thrust-decay,
// after the NOAA/NASA/USAF 1976 report): seven layers of linear temperature in geopotential altitude,
// hydrostatic pressure, ideal-gas density, sound speed and Sutherland viscosity.
#pragma once

namespace beamride::dynamics {

struct AtmosphereState {
  double temperature_K = 0;
  double pressure_Pa = 0;
  double density_kgm3 = 0;
  double sound_speed_mps = 0;
  double viscosity_Pas = 0;
};

constexpr double ussa_top_altitude_m = 86000.0;  // geometric; 84,852 m geopotential
constexpr double ussa_bottom_altitude_m = -5000.0;

// Geopotential altitude H = r0 Z / (r0 + Z), r0 = 6,356,766 m.
double geopotential_altitude_m(double geometric_altitude_m);

// Throws std::out_of_range outside [-5 km, 86 km] (below 0 the first layer is continued, as the
// standard itself does down to -5 km).
AtmosphereState ussa1976(double geometric_altitude_m);
double ussa1976_density_kgm3(double geometric_altitude_m);  // the density alone, for the flight loop

}  // namespace beamride::dynamics

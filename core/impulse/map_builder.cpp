#include "core/impulse/map_builder.hpp"

#include <cstdio>

#include "core/dynamics/atmosphere.hpp"

namespace beamride::impulse {

DataMap blank_map(const vehicle::Vehicle& v, const Axes& axes, std::string builder, Outside outside,
                  double altitude_m) {
  DataMap m;
  m.axes = axes;
  m.mass_kg = v.mass_kg;
  m.energy_J = v.pulse.energy_J;
  m.reference_radius_m = v.reference_radius_m;
  m.inertia_kgm2 = v.inertia_kgm2;
  const dynamics::AtmosphereState air = dynamics::ussa1976(altitude_m);
  m.ambient_density_kgm3 = air.density_kgm3;
  m.ambient_pressure_Pa = air.pressure_Pa;
  m.vehicle = v.name;
  m.builder = std::move(builder);
  m.outside = outside;
  m.allocate();
  return m;
}

std::string provenance_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace beamride::impulse

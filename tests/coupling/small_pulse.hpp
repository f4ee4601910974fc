// The small coupled pulse the coupling tests share: the type 200 of the vehicle file (or scaled to
// mass_kg with the given inertia exponent), 8 cells per radius, 3 t* at most, one thread, a coarse ray
// bundle. The properties tested on it hold at any resolution.
#pragma once

#include "core/coupling/pulse.hpp"
#include "core/vehicle/scaling.hpp"

namespace beamride::coupling {

inline PulseSetup small_case(double mass_kg = 0.0325, double inertia_exponent = 4.0 / 3.0) {
  PulseSetup s;
  const vehicle::Vehicle ref;  // the type-200 defaults of the vehicle file
  vehicle::ScalingExponents e = ref.scaling;
  e.inertia = inertia_exponent;
  s.vehicle = vehicle::scaled_vehicle(ref, mass_kg, e);
  s.geometry = vehicle::LightcraftGeometry{}.scaled(s.vehicle.reference_radius_m / ref.reference_radius_m);
  s.cells_per_radius = 8;
  s.max_tstar = 3.0;
  s.end_quiet_tstar = 1.0;
  s.solver.threads = 1;
  s.rays_rings = 24;
  s.rays_azimuths = 32;
  return s;
}

}  // namespace beamride::coupling

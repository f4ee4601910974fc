#include "core/vehicle/scaling.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace beamride::vehicle {

double blast_time_s(double radius_m, double density_kgm3, double absorbed_energy_J) {
  return std::pow(radius_m, 2.5) * std::sqrt(density_kgm3 / absorbed_energy_J);  // Eq. 25
}

ScaledVehicle scale(const Vehicle& ref, double mass_kg, const ScalingExponents& e, double rho) {
  if (!(mass_kg > 0) || !std::isfinite(mass_kg))
    throw std::invalid_argument("scaling: mass must be a finite number > 0 kg, got " +
                                std::to_string(mass_kg));
  if (!(rho > 0) || !std::isfinite(rho))
    throw std::invalid_argument("scaling: ambient density must be a finite number > 0 kg/m^3, got " +
                                std::to_string(rho));
  ScaledVehicle s;
  const double k = mass_kg / ref.mass_kg;
  s.mass_kg = mass_kg;
  s.mass_ratio = k;
  s.radius_m = std::pow(k, e.length) * ref.reference_radius_m;  // Eq. 14
  s.area_m2 = std::pow(k, e.area) * ref.reference_area_m2;      // Eq. 14 (β = 2/3)
  s.energy_J = std::pow(k, e.energy) * ref.pulse.energy_J;      // Eq. 22
  for (int i = 0; i < 3; ++i) s.inertia_kgm2[i] = std::pow(k, e.inertia) * ref.inertia_kgm2[i];  // Eq. 15
  s.tstar_s = blast_time_s(s.radius_m, rho, ref.pulse.absorption * s.energy_J);                  // Eq. 25
  // Eq. 31: the interaction time scales as t*.
  s.interaction_time_s = ref.pulse.interaction_time_s * std::pow(s.radius_m / ref.reference_radius_m, 2.5) *
                         std::sqrt(ref.pulse.energy_J / s.energy_J);
  const double impulse = ref.pulse.impulse_coupling_Ns_per_J * s.energy_J;  // Eq. 30
  s.limit_velocity_mps =
      std::sqrt(impulse / (s.interaction_time_s * 0.5 * rho * s.area_m2 * ref.drag_coefficient));  // Eq. 29
  s.drag_term_ratio = std::pow(k, e.area - 1.0);                       // Eq. 37 generalised
  s.thrust_term_ratio = std::pow(k, e.energy - 1.0);                   // Eq. 20
  s.moment_term_ratio = std::pow(k, e.energy + e.length - e.inertia);  // Eq. 21
  return s;
}

Vehicle scaled_vehicle(const Vehicle& ref, double mass_kg, const ScalingExponents& e) {
  // The geometric quantities only: t* and u_lim (the density's) are not fields of Vehicle.
  const ScaledVehicle s = scale(ref, mass_kg, e, 1.0);
  Vehicle v = ref;
  v.mass_kg = s.mass_kg;
  v.inertia_kgm2 = s.inertia_kgm2;
  v.reference_radius_m = s.radius_m;
  v.reference_area_m2 = s.area_m2;
  v.pulse.energy_J = s.energy_J;
  v.pulse.interaction_time_s = s.interaction_time_s;
  v.beam.radius_m = ref.beam.radius_m * (s.radius_m / ref.reference_radius_m);
  v.scaling = e;
  return v;
}

}  // namespace beamride::vehicle

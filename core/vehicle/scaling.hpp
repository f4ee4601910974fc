// Scaling theory for dynamical equivalence (Section III.A–C, Eqs. 14–37), with the generalised
// exponents (a, β, ξ, ε): a vehicle of mass m = k m0 gets
//   r = k^a r0, S = k^β S0, I_i = k^ξ I_i0, E = k^ε E0                     (Eqs. 14, 15, 22)
//   t* = r^{5/2} (ρ/(μE))^{1/2}                                             (Eq. 25)
//   Δt_b = Δt_b0 (r/r0)^{5/2} (E0/E)^{1/2}                                  (Eq. 31; Eq. 32 when a = ε/3)
//   u_lim = sqrt(k_b E / (Δt_b ½ ρ S C_D))                                   (Eqs. 29–30; Eq. 34)
//   Φ_d/Φ_d0 = (S/S0)(m0/m) = k^{β−1}                                       (Eq. 37 for β = 2/3)
// plus the single-pulse equivalence ratios Φ_t/Φ_t0 = k^{ε−1} (Eq. 20) and
// Φ_a/Φ_a0 = k^{ε+a−ξ} (Eq. 21, with M_b ∝ rE).
#pragma once

#include <array>

#include "core/vehicle/vehicle.hpp"

namespace beamride::vehicle {

struct ScaledVehicle {
  double mass_kg = 0;
  double mass_ratio = 0;  // k = m/m0
  double radius_m = 0;
  double area_m2 = 0;
  double energy_J = 0;
  std::array<double, 3> inertia_kgm2{};
  double tstar_s = 0;
  double interaction_time_s = 0;
  double limit_velocity_mps = 0;
  double drag_term_ratio = 0;    // Φ_d/Φ_d0
  double thrust_term_ratio = 0;  // Φ_t/Φ_t0
  double moment_term_ratio = 0;  // Φ_a/Φ_a0
};

// ambient_density_kgm3: ρ of Eqs. 25 and 34, the air the pulses are fired in (the applications pass
// the US Standard Atmosphere 1976 at the launch altitude, docs/models.md#one-ambient-state). Throws
// std::invalid_argument for a non-positive or non-finite mass or density.
ScaledVehicle scale(const Vehicle& reference, double mass_kg, const ScalingExponents& exponents,
                    double ambient_density_kgm3);
inline ScaledVehicle scale(const Vehicle& reference, double mass_kg, double ambient_density_kgm3) {
  return scale(reference, mass_kg, reference.scaling, ambient_density_kgm3);
}

// The reference vehicle scaled to mass_kg: every field of Vehicle scaled consistently
// (radius, inertia, pulse energy and interaction time, beam radius), for the flight simulator.
Vehicle scaled_vehicle(const Vehicle& reference, double mass_kg, const ScalingExponents& exponents);

// Characteristic blast time t* of Eq. 25 for a length r and absorbed energy μE.
double blast_time_s(double radius_m, double density_kgm3, double absorbed_energy_J);

}  // namespace beamride::vehicle

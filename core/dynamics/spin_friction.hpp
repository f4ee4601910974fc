// Axial friction torque of the spinning vehicle and the decay of its spin (docs/flight.md#spin-decay).
// The law is the rotating disk's in air at rest (Schlichting & Gersten, Boundary-Layer Theory, 9th ed.,
// Springer, 2017: the "free disk", both faces wetted):
//   T = ½ C_M ρ ω² a⁵,   C_M = c Re^(−n),   Re = ω a²/ν,   n = 1/2 laminar (c = 3.87), 1/5 turbulent (c =
//   0.146),
// so T = ½ c ρ ν^n a^(5−2n) ω^(2−n) and, with Ixx P' = −T (the axisymmetric body's axial equation, Eq. 5
// with Iyy = Izz), P' = −k P^m, m = 2 − n, k = ½ c ρ ν^n a^(5−2n) / Ixx. At fixed ρ and ν its solution is
//   P(t) = (P0^(1−m) + (m − 1) k t)^(1/(1−m)).
// The coefficient c is calibrated to beamride's own friction torque on the spinning type 200
// (docs/viscous.md), not the disk's: the lightcraft is not a disk.
#pragma once

namespace beamride::dynamics {

enum class SpinFrictionModel { off, laminar, turbulent };
const char* to_string(SpinFrictionModel m);
SpinFrictionModel spin_friction_model_from_string(const char* s);  // throws std::invalid_argument

// The law's exponent n of C_M = c Re^(−n): 1/2 laminar, 1/5 turbulent (0 when off).
double moment_exponent(SpinFrictionModel m);

struct SpinFriction {
  SpinFrictionModel model = SpinFrictionModel::off;
  double coefficient = 0.0;  // c of C_M = c Re^(−n)
  double radius_m = 0.0612;  // a: the vehicle's reference radius
  void validate() const;     // throws std::invalid_argument naming the field
};

// Where the coefficient comes from: beamride's torque on the type 200 (r = 6.12 cm) spinning at
// 10,000 rpm in sea-level air of USSA-76 (docs/viscous.md#speed and #limits-and-what-is-not-here):
// laminar 1.72e-3 N m (24 cells per radius, axisymmetric, 20,000 LU-SGS iterations, unconverged),
// Spalart–Allmaras 2.74e-2 N m (8 cells per radius, 60,000 iterations, unconverged).
struct SpinFrictionCalibration {
  double torque_Nm;
  double spin_radps;
  double density_kgm3;
  double viscosity_Pas;
  double radius_m;
};
SpinFrictionCalibration beamride_calibration(SpinFrictionModel m);
// c such that the law gives calibration.torque_Nm at the calibration's condition.
double calibrated_coefficient(SpinFrictionModel m, const SpinFrictionCalibration& calibration);
// The friction for a vehicle of reference radius a, calibrated to beamride's torque.
SpinFriction calibrated_spin_friction(SpinFrictionModel m, double radius_m);

// |T| at spin rate |omega| (N m; 0 when off); the torque opposes the spin.
double spin_friction_torque_Nm(const SpinFriction& f, double density_kgm3, double viscosity_Pas,
                               double omega_radps);
// The spin after time t at fixed ρ and ν, exactly (the solution above; the sign of omega kept).
double decayed_spin_radps(const SpinFriction& f, double density_kgm3, double viscosity_Pas,
                          double inertia_xx_kgm2, double omega_radps, double t_s);

}  // namespace beamride::dynamics

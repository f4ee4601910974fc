#include "core/dynamics/spin_friction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace beamride::dynamics {

const char* to_string(SpinFrictionModel m) {
  switch (m) {
    case SpinFrictionModel::off:
      return "off";
    case SpinFrictionModel::laminar:
      return "laminar";
    case SpinFrictionModel::turbulent:
      return "turbulent";
  }
  return "off";
}

SpinFrictionModel spin_friction_model_from_string(const char* s) {
  const std::string v = s;
  if (v == "off") return SpinFrictionModel::off;
  if (v == "laminar") return SpinFrictionModel::laminar;
  if (v == "turbulent") return SpinFrictionModel::turbulent;
  throw std::invalid_argument("spin decay: must be off, laminar or turbulent, got '" + v + "'");
}

double moment_exponent(SpinFrictionModel m) {
  switch (m) {
    case SpinFrictionModel::laminar:
      return 0.5;
    case SpinFrictionModel::turbulent:
      return 0.2;
    case SpinFrictionModel::off:
      return 0.0;
  }
  return 0.0;
}

void SpinFriction::validate() const {
  if (model == SpinFrictionModel::off) return;
  if (!(coefficient >= 0) || !std::isfinite(coefficient))
    throw std::invalid_argument("spin friction: coefficient must be a finite number >= 0");
  if (!(radius_m > 0) || !std::isfinite(radius_m))
    throw std::invalid_argument("spin friction: radius must be > 0 m");
}

SpinFrictionCalibration beamride_calibration(SpinFrictionModel m) {
  // Sea level of USSA-76: ρ = 1.225 kg/m³, μ = 1.7894e-5 Pa s (Sutherland at 288.15 K).
  const double omega = 10000.0 * 2.0 * M_PI / 60.0;
  const double rho = 1.225, mu = 1.458e-6 * std::pow(288.15, 1.5) / (288.15 + 110.4);
  if (m == SpinFrictionModel::turbulent) return {2.74e-2, omega, rho, mu, 0.0612};
  return {1.72e-3, omega, rho, mu, 0.0612};
}

namespace {

// ½ ρ ν^n a^(5−2n): T = c × this × ω^(2−n).
double torque_scale(SpinFrictionModel m, double density, double viscosity, double radius) {
  const double n = moment_exponent(m);
  const double nu = viscosity / density;
  return 0.5 * density * std::pow(nu, n) * std::pow(radius, 5.0 - 2.0 * n);
}

}  // namespace

double calibrated_coefficient(SpinFrictionModel m, const SpinFrictionCalibration& c) {
  if (m == SpinFrictionModel::off) return 0.0;
  const double n = moment_exponent(m);
  return c.torque_Nm /
         (torque_scale(m, c.density_kgm3, c.viscosity_Pas, c.radius_m) * std::pow(c.spin_radps, 2.0 - n));
}

SpinFriction calibrated_spin_friction(SpinFrictionModel m, double radius_m) {
  SpinFriction f;
  f.model = m;
  f.radius_m = radius_m;
  f.coefficient = calibrated_coefficient(m, beamride_calibration(m));
  return f;
}

double spin_friction_torque_Nm(const SpinFriction& f, double density, double viscosity, double omega) {
  if (f.model == SpinFrictionModel::off || !(density > 0)) return 0.0;
  const double n = moment_exponent(f.model);
  return f.coefficient * torque_scale(f.model, density, viscosity, f.radius_m) *
         std::pow(std::abs(omega), 2.0 - n);
}

double decayed_spin_radps(const SpinFriction& f, double density, double viscosity, double ixx, double omega,
                          double t) {
  if (f.model == SpinFrictionModel::off || !(density > 0) || omega == 0.0) return omega;
  const double m = 2.0 - moment_exponent(f.model);  // P' = −k |P|^m, m > 1
  const double k = f.coefficient * torque_scale(f.model, density, viscosity, f.radius_m) / ixx;
  const double w = std::pow(std::pow(std::abs(omega), 1.0 - m) + (m - 1.0) * k * t, 1.0 / (1.0 - m));
  return std::copysign(w, omega);
}

}  // namespace beamride::dynamics

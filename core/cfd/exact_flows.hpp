// Exact and empirical references for the wall verification cases of `beamride cfd`
// (docs/cfd.md, "Wall verification cases"): the isentropic supersonic vortex between concentric arcs
// (Aftosmis, Gaitonde & Tavares, AIAA J. 33(11), 1995), the normal- and oblique-shock relations
// (the theta-beta-M relation; e.g. Anderson, Modern Compressible Flow, 3rd ed., 2003, ch. 4) and
// Billig's correlations of the bow shock ahead of a cylinder and a sphere (F. S. Billig,
// J. Spacecraft Rockets 4(6), 1967). Header-only: no state, no allocation.
#pragma once

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/cfd/state.hpp"

namespace beamride::cfd {

// A steady, homentropic, irrotational vortex u_theta = a_i M_i r_i / r about the z axis, turning
// counter-clockwise. Total enthalpy is uniform, so the temperature ratio is
//   T/T_i = 1 + (gamma - 1)/2 M_i^2 (1 - r_i^2 / r^2),
// and, isentropic, rho = rho_i (T/T_i)^(1/(gamma-1)), p = p_i (rho/rho_i)^gamma. The radial momentum
// balance dp/dr = rho u_theta^2 / r then holds identically.
struct IsentropicVortex {
  double gamma = 1.4;
  double r_inner = 1.0;
  double mach_inner = 2.25;
  double rho_inner = 1.0;
  double p_inner = 1.0 / 1.4;

  double sound_inner() const { return std::sqrt(gamma * p_inner / rho_inner); }
  // T/T_i; not positive below the radius where the flow would reach its limiting speed.
  double temperature_ratio(double r) const {
    const double q = r_inner / r;
    return 1.0 + 0.5 * (gamma - 1.0) * mach_inner * mach_inner * (1.0 - q * q);
  }
  double density(double r) const { return rho_inner * std::pow(temperature_ratio(r), 1.0 / (gamma - 1.0)); }
  double pressure(double r) const { return p_inner * std::pow(density(r) / rho_inner, gamma); }
  double speed(double r) const { return sound_inner() * mach_inner * r_inner / r; }
  double mach(double r) const { return speed(r) / (sound_inner() * std::sqrt(temperature_ratio(r))); }
  // The state at x (its distance from the z axis is the radius).
  Primitive state(const Vec3& x) const {
    const double r = std::hypot(x[0], x[1]);
    const double u = speed(r);
    return {density(r), {-u * x[1] / r, u * x[0] / r, 0.0}, pressure(r)};
  }
};

// p2/p1 across a shock whose upstream normal Mach number is mn (Rankine-Hugoniot).
inline double shock_pressure_ratio(double mn, double gamma) {
  return 1.0 + 2.0 * gamma / (gamma + 1.0) * (mn * mn - 1.0);
}

// The flow deflection (rad) behind an oblique shock of angle beta (rad) at Mach m: the theta-beta-M
// relation tan theta = 2 cot beta (m^2 sin^2 beta - 1) / (m^2 (gamma + cos 2 beta) + 2).
inline double oblique_deflection(double m, double beta, double gamma) {
  const double s = std::sin(beta);
  return std::atan(2.0 / std::tan(beta) * (m * m * s * s - 1.0) /
                   (m * m * (gamma + std::cos(2.0 * beta)) + 2.0));
}

// The shock angle (rad) of the largest deflection at Mach m (> 1): the maximum of
// oblique_deflection over beta in (Mach angle, pi/2), by golden-section search (the deflection is
// unimodal there).
inline double detachment_shock_angle(double m, double gamma) {
  double a = std::asin(1.0 / m), b = 0.5 * std::numbers::pi;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 200; ++it) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (oblique_deflection(m, c, gamma) > oblique_deflection(m, d, gamma))
      b = d;
    else
      a = c;
  }
  return 0.5 * (a + b);
}

// The largest deflection (rad) an attached oblique shock turns a Mach m flow through.
inline double max_deflection(double m, double gamma) {
  return oblique_deflection(m, detachment_shock_angle(m, gamma), gamma);
}

// The weak oblique-shock angle (rad) that deflects a Mach m flow by theta (rad): bisection of the
// theta-beta-M relation between the Mach angle and the detachment angle, where the deflection
// increases monotonically. Throws std::invalid_argument for a detached shock (theta >= the largest
// deflection) or m <= 1.
inline double oblique_shock_angle(double m, double theta, double gamma) {
  if (!(m > 1.0)) throw std::invalid_argument("oblique_shock_angle: the flow must be supersonic");
  double lo = std::asin(1.0 / m), hi = detachment_shock_angle(m, gamma);
  if (!(theta > 0.0 && theta < oblique_deflection(m, hi, gamma)))
    throw std::invalid_argument("oblique_shock_angle: the shock is detached at this deflection");
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (oblique_deflection(m, mid, gamma) < theta ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Billig's correlations (J. Spacecraft Rockets 4(6), 1967) of the bow shock ahead of a blunt body of
// nose radius R at free-stream Mach m: stand-off distance on the stagnation line over R, and the
// radius of curvature of the shock at its vertex over R.
inline double billig_standoff_cylinder(double m) {
  return 0.386 * std::exp(4.67 / (m * m));
}
inline double billig_standoff_sphere(double m) {
  return 0.143 * std::exp(3.24 / (m * m));
}
inline double billig_vertex_radius_cylinder(double m) {
  return 1.386 * std::exp(1.8 / std::pow(m - 1.0, 0.75));
}
inline double billig_vertex_radius_sphere(double m) {
  return 1.143 * std::exp(0.54 / std::pow(m - 1.0, 1.2));
}
// Billig's hyperbolic shock shape: the shock's distance from the axis a distance `downstream`
// behind its vertex, with vertex radius rc and the free-stream Mach angle as asymptote.
inline double billig_shock_height(double m, double rc, double downstream) {
  const double t2 = 1.0 / (m * m - 1.0);  // tan^2 of the Mach angle
  const double q = 1.0 + downstream * t2 / rc;
  return rc / std::sqrt(t2) * std::sqrt(q * q - 1.0);
}

}  // namespace beamride::cfd

// Blast-wave diagnostics: the Sedov-Taylor radius and the shock radius measured on a solution.
#pragma once

#include "core/cfd/solver.hpp"

namespace beamride::cfd {

// Sedov-Taylor strong-blast radius R = xi0 (E t^2 / rho0)^(1/5) (physics-notes §4; xi0 = 1.033 for
// gamma = 1.4, spherical).
double sedov_radius(double energy_J, double rho0, double t, double xi0 = 1.033);

// Shock radius about `center`: cell densities are averaged in spherical shells of half a cell, and
// the radius of the steepest fall of the shell mean outward of its peak is returned (parabolic
// interpolation between shells). A jump smeared by the scheme keeps its position at the steepest point;
// the midpoint between the (smeared, too low) peak and the ambient density is biased outward by ~0.8
// cells because the Sedov density falls steeply behind the shock.
double measured_shock_radius(const Solver& solver, const Vec3& center, double ambient_rho);

}  // namespace beamride::cfd

// Blast-wave diagnostics: the Sedov-Taylor radius and the shock radius measured on a solution.
#pragma once

#include <vector>

#include "core/cfd/solver.hpp"

namespace beamride::cfd {

// Sedov-Taylor strong-blast radius R = xi0 (E t^2 / rho0)^(1/5) (docs/models.md#blast-waves; xi0 = 1.033 for
// gamma = 1.4, spherical).
double sedov_radius(double energy_J, double rho0, double t, double xi0 = 1.033);

// Shock radius about `center`: cell densities are averaged in spherical shells of half a cell and the
// radius of the densest shell is returned, refined by a parabola through its neighbours (the usual
// measure in code tests). The captured shock smears the thin Sedov shell over ~3 cells; its density
// peak sits at the shell, while the steepest fall or the half-height point lie ahead of it, biased
// outward by 0.5-0.8 cells at 20 cells per radius (docs/cfd.md).
double measured_shock_radius(const Solver& solver, const Vec3& center, double ambient_rho);

// The same measure on cells of any size: (radius, density, weight) samples, shells `bin` wide, each
// shell's density and radius weighted means (weight 1: measured_shock_radius; the cell volume on a
// refined forest).
struct ShellSample {
  double r, rho, weight;
};
double shell_peak_radius(const std::vector<ShellSample>& samples, double bin, double ambient_rho);

}  // namespace beamride::cfd

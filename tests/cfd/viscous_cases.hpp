// Set-ups of the viscous verification cases of tests/cfd (docs/viscous.md): the constant-viscosity gas
// and the LU-SGS march the analytic flows share;
//   the zero-pressure-gradient flat plate of the NASA Turbulence Modeling Resource ("2DZP",
//   https://turbmodels.larc.nasa.gov/flatplate.html: M = 0.2, Re = 5e6 per m, T = 300 K, plate
//   0 <= x <= 2 behind a symmetry plane from x = -0.33333, domain height 1 m), laminar (Blasius) or with
//   Spalart-Allmaras, on a stretched rectilinear block;
//   a sphere in a uniform stream on a body-fitted spherical shell (standard drag curve).
#pragma once

#include <vector>

#include "core/cfd/solver.hpp"

namespace beamride::cfd {

inline constexpr double kGamma = 1.4;
// A gas of constant viscosity mu (Pa s), the other properties air's.
GasTransport constant_viscosity(double mu);
// The LU-SGS march of the viscous verification cases to a density residual drop of tol.
SteadyOptions lusgs(double tol = 1e-10);

struct FlatPlateSetup {
  double mach = 0.2, reynolds_per_m = 5e6, temperature_K = 300.0;
  double x_upstream_m = 0.33333, plate_length_m = 2.0, height_m = 1.0;
  int cells_upstream = 12, cells_plate = 56, cells_normal = 48;
  double first_spacing_m = 1e-5;         // wall-normal spacing at the plate
  double leading_edge_spacing_m = 2e-3;  // streamwise spacing at x = 0, both ways
  bool turbulent = false;                // Spalart-Allmaras (SA-neg), nu~ = 3 nu_inf in and at the inflow
  SaVariant variant = SaVariant::sa_neg;
  int threads = 1;
  SolverOptions base{};  // scheme choices (viscous and gas are set here)
};

struct FreeStream {
  double rho, u, p, mu, T;
  double nu() const { return mu / rho; }
};

FreeStream flat_plate_freestream(const FlatPlateSetup& s);
Solver make_flat_plate(const FlatPlateSetup& s);

// Skin friction along the plate: x of the wall-face centres and c_f = tau_w / (rho u^2 / 2) from the
// viscous momentum flux through the wall faces.
struct SkinFriction {
  std::vector<double> x, cf;
  double at(double x_m) const;  // linear interpolation
};
SkinFriction skin_friction(Solver& solver, const FreeStream& fs);

struct SphereSetup {
  double reynolds = 50.0, mach = 0.2, temperature_K = 300.0, diameter_m = 0.01;
  double outer_radius_diameters = 20.0;
  int cells_radial = 40, cells_polar = 24, cells_azimuth = 8;
  double first_spacing_diameters = 0.01;
  int threads = 1;
  SolverOptions base{};
};
FreeStream sphere_freestream(const SphereSetup& s);
Solver make_sphere(const SphereSetup& s);
// Drag coefficient F_x / (rho u^2 / 2 pi D^2 / 4) from the wall faces' momentum flux, and its pressure
// and viscous parts.
struct DragCoefficient {
  double total, pressure, viscous;
};
DragCoefficient sphere_drag(Solver& solver, const SphereSetup& s);

// Standard drag curve of a sphere (Clift, Grace & Weber, Bubbles, Drops and Particles, 1978, Table 5.2):
// C_D = 24/Re (1 + 0.1935 Re^0.6305) for 20 <= Re <= 260 (their fit to the experimental curve).
double sphere_drag_standard(double reynolds);

}  // namespace beamride::cfd

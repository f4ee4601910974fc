// Boundary layers: the laminar flat plate against Blasius and the Spalart-Allmaras flat plate against
// the NASA Turbulence Modeling Resource (2DZP), both on the TMR's domain shape with a symmetry plane
// ahead of the plate; and the drag of a sphere against the standard drag curve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/cfd/viscous_cases.hpp"

namespace beamride::cfd {
namespace {

SteadyOptions march(double tol, long max_it) {
  SteadyOptions o;
  o.cfl = 1e4;
  o.cfl_start = 5.0;
  o.cfl_growth = 1.05;
  o.tolerance = tol;
  o.max_iterations = max_it;
  o.history_every = 500;
  return o;
}

// Blasius: c_f = 0.664 / sqrt(Re_x). M = 0.2, Re = 2e5 per m, plate 1 m, 38 x 32 cells (6 ahead of the
// plate), first cell 1e-4 m (~20 cells across the layer at x = 0.4). MUSCL on primitive variables: the
// characteristic reconstruction's minmod switching stalls LU-SGS at a 6e-3 drop on this grid (docs).
// Tolerance 3 % for 2e4 <= Re_x <= 8e4 (measured within 0.6 % at a 1e-4 drop; compressibility at M = 0.2
// changes c_f by < 0.5 %); the last 40 % of the plate feel the outlet at its trailing edge (docs/cfd.md).
TEST(FlatPlate, LaminarSkinFrictionMatchesBlasius) {
  FlatPlateSetup s;
  s.reynolds_per_m = 2e5;
  s.plate_length_m = 1.0;
  s.height_m = 0.5;
  s.x_upstream_m = 0.2;
  s.cells_upstream = 6;
  s.cells_plate = 32;
  s.cells_normal = 32;
  s.first_spacing_m = 1e-4;
  s.leading_edge_spacing_m = 3e-3;
  s.base.reconstruction = Reconstruction::muscl_primitive;
  Solver solver = make_flat_plate(s);
  const SteadyResult r = solver.solve_steady(march(1e-4, 20000));
  ASSERT_TRUE(r.converged) << r.iterations;
  const FreeStream fs = flat_plate_freestream(s);
  const SkinFriction cf = skin_friction(solver, fs);
  for (double x : {0.1, 0.2, 0.4}) {
    const double rex = fs.rho * fs.u * x / fs.mu, blasius = 0.664 / std::sqrt(rex);
    std::printf("laminar plate: Re_x %.3g c_f %.5f Blasius %.5f (%+.2f %%)\n", rex, cf.at(x), blasius,
                100.0 * (cf.at(x) / blasius - 1.0));
    EXPECT_NEAR(cf.at(x) / blasius, 1.0, 0.03) << x;
  }
  std::printf("laminar plate: %ld LU-SGS iterations, %.1f s\n", r.iterations, r.wall_s);
}

// Spalart-Allmaras (SA-neg) on the TMR 2DZP plate: M = 0.2, Re = 5e6 per m, T = 300 K, nu~ = 3 nu_inf in
// and at the inflow; the coarsest TMR grid's shape (6 + 28 cells along x, 24 across, first cell 8e-6 m).
// TMR reference values of c_f at x = 0.97008 (Re_x = 4.85e6), FlatPlate/SA/cf_convergence.dat:
// CFL3D 0.0027957 and FUN3D 0.0026674 on the 35 x 25 grid, both 0.002705 on the finest 545 x 385.
// Here after 6000 LU-SGS iterations (c_f settles to 1e-3 while the residual stalls at a 2e-2 drop,
// concentrated in the first wall cells behind the leading edge; docs/cfd.md): within the two codes'
// coarse-grid values, and within 3 % of the grid-converged value. The 69 x 49 and 137 x 97 grids are in
// docs/cfd.md.
TEST(FlatPlate, SpalartAllmarasMatchesTmr) {
  FlatPlateSetup s;
  s.turbulent = true;
  s.cells_upstream = 6;
  s.cells_plate = 28;
  s.cells_normal = 24;
  s.first_spacing_m = 8e-6;
  s.leading_edge_spacing_m = 2e-3;
  s.base.reconstruction = Reconstruction::muscl_primitive;
  Solver solver = make_flat_plate(s);
  const SteadyResult r = solver.solve_steady(march(1e-8, 6000));
  const FreeStream fs = flat_plate_freestream(s);
  EXPECT_NEAR(fs.rho * fs.u * 0.97008 / fs.mu, 4.85e6, 0.01e6);
  const double cf = skin_friction(solver, fs).at(0.97008);
  std::printf(
      "SA plate 34x24: c_f(0.97008) = %.6f after %ld iterations (%.1f s, drop %.1e); TMR 35x25: CFL3D "
      "0.0027957, FUN3D 0.0026674; 545x385: 0.0027056 (%+.2f %%)\n",
      cf, r.iterations, r.wall_s, r.drop, 100.0 * (cf / 0.0027056 - 1.0));
  EXPECT_GT(cf, 0.0026674);
  EXPECT_LT(cf, 0.0027957);
  EXPECT_NEAR(cf / 0.0027056, 1.0, 0.03);
}

// Sphere drag at Re = 50 against the standard drag curve (Clift, Grace & Weber's fit: C_D = 1.574), a
// sanity check of the viscous solver on a body-fitted spherical shell (40 radial x 24 polar x 8
// azimuthal cells, outer radius 20 D, first cell 0.01 D) at M = 0.3, LU-SGS to a 1e-6 drop. Measured
// +11.8 %; the excess is discretisation error and shrinks with the grid (docs/cfd.md: at M = 0.2,
// 1.860 / 1.756 / 1.690 / 1.637 on 40 x 24 / 40 x 48 / 60 x 48 / 80 x 96), and the upwind scheme's
// dissipation adds more the lower the Mach number (coarse grid: 2.22 / 1.86 / 1.76 at M = 0.1 / 0.2 /
// 0.3). Tolerance 15 %.
TEST(Sphere, DragAtReynolds50IsNearTheStandardCurve) {
  SphereSetup s;
  s.mach = 0.3;
  Solver solver = make_sphere(s);
  const SteadyResult r = solver.solve_steady(march(1e-6, 20000));
  ASSERT_TRUE(r.converged) << r.iterations;
  const DragCoefficient cd = sphere_drag(solver, s);
  const double standard = sphere_drag_standard(s.reynolds);
  std::printf(
      "sphere Re %.0f M %.1f: %ld LU-SGS iterations (%.1f s): C_D %.4f (pressure %.4f, viscous %.4f), "
      "standard curve %.4f (%+.1f %%)\n",
      s.reynolds, s.mach, r.iterations, r.wall_s, cd.total, cd.pressure, cd.viscous, standard,
      100.0 * (cd.total / standard - 1.0));
  EXPECT_NEAR(cd.total / standard, 1.0, 0.15);
  EXPECT_NEAR(cd.pressure + cd.viscous, cd.total, 1e-12 * cd.total);
  EXPECT_GT(cd.pressure, 0.0);
  EXPECT_GT(cd.viscous, 0.0);
}

}  // namespace
}  // namespace beamride::cfd

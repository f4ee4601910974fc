// Viscous flow on axisymmetric blocks (x, r, one radian; the lattice's z velocity is the swirl) against
// exact solutions with a constant viscosity: Hagen-Poiseuille pipe flow (the axial stress through
// rings of growing area and the viscous heating, u and T exact) and Taylor-Couette flow between
// rotating cylinders (the swirl's stress tau_r_theta = mu (dw/dr - w/r) and its source, w = A r + B / r
// and the torque), both second order in the cell size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/cfd/solver.hpp"
#include "tests/cfd/viscous_cases.hpp"

namespace beamride::cfd {
namespace {

BoundarySide isothermal_wall(double Tw) {
  BoundarySide w(BoundaryKind::no_slip_wall);
  w.thermal = WallThermal::isothermal;
  w.wall_temperature_K = Tw;
  return w;
}

// A pipe of radius R driven by a uniform axial force density G (periodic along x): mu (r u')' / r = -G
// gives u = G (R^2 - r^2) / (4 mu), and k (r T')' / r = -mu u'^2 gives T = Tw + G^2 (R^4 - r^4) /
// (64 mu k), whatever the density.
TEST(AxisymmetricViscous, HagenPoiseuillePipe) {
  const GasTransport gas = constant_viscosity(0.04);
  const double mu = gas.viscosity_Pa_s, k = gas.cp(kGamma) * mu / gas.prandtl;
  const double R = 0.01, Tw = 300.0, p = 1e5, G = 4.0 * mu * 50.0 / (R * R);  // centre-line 50 m/s
  double eu_prev = 0.0, et_prev = 0.0;
  for (int n : {8, 16}) {
    Boundaries b = Boundaries::all(BoundaryKind::periodic);
    b.side[1][0] = BoundarySide(BoundaryKind::axis);
    b.side[1][1] = isothermal_wall(Tw);
    SolverOptions o;
    o.viscous = true;
    o.gas = gas;
    o.threads = 1;
    o.momentum_source = {G, 0.0, 0.0};
    Solver s(Grid::axisymmetric(1, n, {0.0, R / n}, {0.0, R}), o, b);
    const double rho = p / (gas.gas_constant * Tw);
    s.initialize([&](const Vec3&) { return Primitive{rho, {0.0, 0.0, 0.0}, p}; });
    const SteadyResult r = s.solve_steady(lusgs(1e-10));
    ASSERT_TRUE(r.converged) << r.iterations;
    const double umax = G * R * R / (4.0 * mu), rise = G * G * std::pow(R, 4) / (64.0 * mu * k);
    double eu = 0.0, et = 0.0;
    for (int j = 0; j < n; ++j) {
      const double y = s.grid().center(0, j, 0)[1];
      const Primitive q = s.primitive(0, j, 0);
      const double T = q.p / (q.rho * gas.gas_constant);
      eu = std::max(eu, std::fabs(q.velocity[0] - G * (R * R - y * y) / (4.0 * mu)));
      et = std::max(et, std::fabs(T - (Tw + G * G * (std::pow(R, 4) - std::pow(y, 4)) / (64.0 * mu * k))));
      EXPECT_NEAR(q.velocity[1], 0.0, 1e-6 * umax);
    }
    std::printf(
        "Hagen-Poiseuille n=%d: iterations %ld, max |u - exact| %.3e of u_max, max |T - exact| %.3e "
        "of the rise %.3f K\n",
        n, r.iterations, eu / umax, et / rise, rise);
    // second order (measured: u 3.9e-3 -> 9.8e-4 of u_max, T 4.7 % -> 1.2 % of the rise)
    EXPECT_LT(eu, (n == 8 ? 0.006 : 0.0015) * umax);
    EXPECT_LT(et, (n == 8 ? 0.07 : 0.018) * rise);
    if (eu_prev > 0.0) {
      EXPECT_GT(std::log2(eu_prev / eu), 1.8);
      EXPECT_GT(std::log2(et_prev / et), 1.8);
    }
    eu_prev = eu, et_prev = et;
  }
}

// Cylinders r1 (spinning at w1) and r2 (w2) about the x axis, isothermal: the swirl w = A r + B / r
// exactly (constant mu; the radial momentum is the centrifugal pressure gradient), no meridional flow;
// the torque on the inner cylinder is -4 pi mu B per unit length (here per radian: -2 mu B dx).
TEST(AxisymmetricViscous, TaylorCouetteBetweenCylinders) {
  const GasTransport gas = constant_viscosity(0.04);
  const double r1 = 0.01, r2 = 0.02, w1 = 2000.0, w2 = -500.0, Tw = 300.0, p = 1e5;
  const double A = (w2 * r2 * r2 - w1 * r1 * r1) / (r2 * r2 - r1 * r1);
  const double B = (w1 - w2) * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
  double err_prev = 0.0;
  for (int n : {8, 16}) {
    const double dx = (r2 - r1) / n;
    Boundaries b = Boundaries::all(BoundaryKind::periodic);
    b.side[1][0] = isothermal_wall(Tw);
    b.side[1][1] = isothermal_wall(Tw);
    b.side[1][0].wall.omega = {w1, 0.0, 0.0};
    b.side[1][1].wall.omega = {w2, 0.0, 0.0};
    SolverOptions o;
    o.viscous = true;
    o.gas = gas;
    o.threads = 1;
    Solver s(Grid::axisymmetric(1, n, {0.0, dx}, {r1, r2}), o, b);
    const double rho = p / (gas.gas_constant * Tw);
    s.initialize([&](const Vec3&) { return Primitive{rho, {0.0, 0.0, 0.0}, p}; });
    const SteadyResult r = s.solve_steady(lusgs(1e-9));
    ASSERT_TRUE(r.converged) << r.iterations;
    double err = 0.0;
    for (int j = 0; j < n; ++j) {
      const double y = s.grid().center(0, j, 0)[1];
      const Primitive q = s.primitive(0, j, 0);
      err = std::max({err, std::fabs(q.velocity[2] - (A * y + B / y)), std::fabs(q.velocity[1]),
                      std::fabs(q.velocity[0])});
    }
    double torque = 0.0;  // about x, on the inner cylinder: minus the fluid's flux of angular momentum
    for (const BoundaryFaceFlux& f : s.boundary_faces(1, 0))
      torque -= cross(f.center, {f.total[1], f.total[2], f.total[3]})[0];
    const double exact = -2.0 * gas.viscosity_Pa_s * B * dx;
    std::printf(
        "axisymmetric Taylor-Couette n=%d: iterations %ld, max |u - exact| %.3e of w1 r1, torque %.5e "
        "vs %.5e N m (%+.2f %%)\n",
        n, r.iterations, err / (w1 * r1), torque, exact, 100.0 * (torque / exact - 1.0));
    // second order (measured: 0.57 % -> 0.15 % of w1 r1; torque -0.21 % -> -0.05 %)
    EXPECT_LT(err, (n == 8 ? 0.008 : 0.0025) * w1 * r1);
    EXPECT_NEAR(torque / exact, 1.0, n == 8 ? 0.005 : 0.0015);
    if (err_prev > 0.0) {
      EXPECT_GT(std::log2(err_prev / err), 1.5);
    }
    err_prev = err;
  }
}

// The same flow with the inner cylinder an immersed solid spinning at w1 (the spinning vehicle's walls,
// docs/viscous.md) and the outer one a block wall at rest: the immersed wall's ghost states and its
// stress mu r d(w/r)/dn over the distance from the cell centre to the surface. The cylinder's radius
// falls between cell faces (a staircase): the swirl and the torque on the solid (its wall load about
// the axis, the steady_torque_Nm of a viscous pulse) are within a few per cent of the exact ones.
TEST(AxisymmetricViscous, TaylorCouetteAroundAnImmersedSpinningCylinder) {
  const GasTransport gas = constant_viscosity(0.04);
  const double r1 = 0.0103, r2 = 0.02, w1 = 2000.0, Tw = 300.0, p = 1e5;
  const double A = -w1 * r1 * r1 / (r2 * r2 - r1 * r1);
  const double B = w1 * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
  for (int n : {16, 32}) {  // cells over 0 <= r <= r2: 8 and 16 across the gap
    const double dx = r2 / n;
    Boundaries b = Boundaries::all(BoundaryKind::periodic);
    b.side[1][0].kind = BoundaryKind::axis;  // inside the solid
    b.side[1][1] = isothermal_wall(Tw);
    SolverOptions o;
    o.viscous = true;
    o.gas = gas;
    o.threads = 1;
    Solver s(Grid::axisymmetric(1, n, {0.0, dx}, {0.0, r2}), o, b);
    const double rho = p / (gas.gas_constant * Tw);
    s.initialize([&](const Vec3&) { return Primitive{rho, {0.0, 0.0, 0.0}, p}; });
    s.set_body(SolidShape{[r1](const Vec3& x) { return x[1] - r1; }, {}});
    s.set_wall_motion({{0.0, 0.0, 0.0}, {w1, 0.0, 0.0}, {0.0, 0.0, 0.0}});
    SteadyOptions so = lusgs(1e-9);
    so.beta = 1.5;  // with beta = 1 the 32-cell march stalls at a drop of 0.2 to 0.5 (CFL 1e2 ... 1e4)
    const SteadyResult r = s.solve_steady(so);
    ASSERT_TRUE(r.converged) << r.iterations << " iterations, drop " << r.drop;
    double err = 0.0;
    for (int j = 0; j < n; ++j) {
      const double y = s.grid().center(0, j, 0)[1];
      if (y < r1) continue;
      const Primitive q = s.primitive(0, j, 0);
      err = std::max({err, std::fabs(q.velocity[2] - (A * y + B / y)), std::fabs(q.velocity[1])});
    }
    const double torque = s.current_wall_load().moment[0];  // on the solid, per radian
    const double exact = -2.0 * gas.viscosity_Pa_s * B * dx;
    const double torque_err = std::fabs(torque / exact - 1.0);
    std::printf(
        "immersed Taylor-Couette n=%d: iterations %ld, max |u - exact| %.3e of w1 r1, torque %.5e vs %.5e N "
        "m "
        "(%+.2f %%)\n",
        n, r.iterations, err / (w1 * r1), torque, exact, 100.0 * (torque / exact - 1.0));
    // measured: swirl 0.59 % / 1.37 % of w1 r1, torque -3.74 % / -3.10 % (16 / 32 cells). The swirl
    // error does not fall with the cell size: the first fluid cell is 0.26 and 0.02 cells from the
    // surface, and the whole profile lags the wall by ~1 % (the staircase's first-order error moves
    // with where the surface cuts the cells). Tolerances: twice the larger of the two.
    EXPECT_LT(err, 0.03 * w1 * r1);
    EXPECT_LT(torque_err, 0.08);
    EXPECT_LT(torque / exact, 1.0);  // the lag makes the torque low, not high
  }
}

}  // namespace
}  // namespace beamride::cfd

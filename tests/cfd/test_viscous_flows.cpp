// Viscous flows with exact solutions: compressible Couette and Poiseuille flow between isothermal
// walls (constant viscosity: velocity and temperature profiles exact), Stokes' first problem (erfc),
// Taylor-Couette flow between rotating cylinders on a curvilinear annulus (u_theta = A r + B / r and the
// torque 4 pi mu B), and LU-SGS reaching the explicit scheme's steady state.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/cfd/block_grids.hpp"
#include "core/cfd/solver.hpp"
#include "tests/cfd/viscous_cases.hpp"

namespace beamride::cfd {
namespace {

SolverOptions viscous_options(const GasTransport& gas, int threads = 1) {
  SolverOptions o;
  o.viscous = true;
  o.gas = gas;
  o.threads = threads;
  return o;
}

// A channel across y (one active direction), walls at y = 0 (at rest) and y = h (moving at U along x),
// both isothermal at Tw.
struct Channel {
  int n = 8;
  double h = 0.01, U = 0.0, Tw = 300.0, p = 1e5;
};

Solver channel_solver(const Channel& c, const SolverOptions& o) {
  Boundaries b = Boundaries::all(BoundaryKind::periodic);
  for (int s = 0; s < 2; ++s) {
    BoundarySide& w = b.side[1][s];
    w = BoundarySide(BoundaryKind::no_slip_wall);
    w.thermal = WallThermal::isothermal;
    w.wall_temperature_K = c.Tw;
  }
  b.side[1][1].wall.velocity = {c.U, 0.0, 0.0};
  Solver s(Grid::uniform({1, c.n, 1}, {{{0.0, c.h}, {0.0, c.h}, {0.0, c.h}}}), o, b);
  const double rho = c.p / (o.gas.gas_constant * c.Tw);
  s.initialize([&](const Vec3&) { return Primitive{rho, {0.0, 0.0, 0.0}, c.p}; });
  return s;
}

// Compressible Couette flow, constant mu: u = U y / h exactly; k T'' + mu u'^2 = 0 gives
// T = Tw + Pr U^2 / (2 c_p) (y/h)(1 - y/h). The linear velocity is a discrete steady state to round-off;
// the temperature converges at second order (the wall ghost is a second-order condition).
TEST(Couette, CompressibleProfilesExact) {
  const GasTransport gas = constant_viscosity(0.04);
  const double cp = gas.cp(kGamma);
  double err_prev = 0.0;
  for (int n : {8, 16}) {
    Channel c;
    c.n = n;
    c.U = 60.0;
    Solver s = channel_solver(c, viscous_options(gas));
    const SteadyResult r = s.solve_steady(lusgs());
    ASSERT_TRUE(r.converged) << r.iterations;
    double err_u = 0.0, err_t = 0.0;
    const double rise = gas.prandtl * c.U * c.U / (8.0 * cp);  // at mid-channel
    for (int j = 0; j < n; ++j) {
      const double y = s.grid().center(0, j, 0)[1] / c.h;
      const Primitive q = s.primitive(0, j, 0);
      const double T = q.p / (q.rho * gas.gas_constant);
      err_u = std::max(err_u, std::fabs(q.velocity[0] - c.U * y));
      err_t = std::max(err_t, std::fabs(T - (c.Tw + 4.0 * rise * y * (1.0 - y))));
      EXPECT_NEAR(q.velocity[1], 0.0, 1e-9);
    }
    std::printf(
        "Couette n=%d: iterations %ld, max |u - exact| %.2e m/s, max |T - exact| %.3e K (rise %.3f K)\n", n,
        r.iterations, err_u, err_t, rise);
    EXPECT_LT(err_u, 1e-6 * c.U);
    EXPECT_LT(err_t, 0.05 * rise);
    if (err_prev > 0.0) {
      EXPECT_GT(std::log2(err_prev / err_t), 1.8);
    }
    err_prev = err_t;
  }
}

// Compressible Poiseuille flow driven by a uniform pressure-gradient source G along x between walls at
// rest: mu u'' = -G gives u = G y (h - y) / (2 mu) whatever the density; k T'' + mu u'^2 = 0 gives
// T = Tw + A (h^4 - (h - 2y)^4) / 48 with A = G^2 / (4 mu k). Second order in both.
TEST(Poiseuille, CompressibleProfilesExact) {
  const GasTransport gas = constant_viscosity(0.04);
  const double k = gas.cp(kGamma) * gas.viscosity_Pa_s / gas.prandtl;
  double eu_prev = 0.0, et_prev = 0.0;
  for (int n : {8, 16}) {
    Channel c;
    c.n = n;
    c.U = 0.0;
    const double G = 8.0 * gas.viscosity_Pa_s * 50.0 / (c.h * c.h);  // centre-line velocity 50 m/s
    SolverOptions o = viscous_options(gas);
    o.momentum_source = {G, 0.0, 0.0};
    Solver s = channel_solver(c, o);
    const SteadyResult r = s.solve_steady(lusgs());
    ASSERT_TRUE(r.converged) << r.iterations;
    const double A = G * G / (4.0 * gas.viscosity_Pa_s * k), h = c.h;
    double eu = 0.0, et = 0.0, umax = 0.0, rise = A * std::pow(h, 4) / 48.0;
    for (int j = 0; j < n; ++j) {
      const double y = s.grid().center(0, j, 0)[1];
      const Primitive q = s.primitive(0, j, 0);
      const double T = q.p / (q.rho * gas.gas_constant);
      const double ue = G * y * (h - y) / (2.0 * gas.viscosity_Pa_s);
      eu = std::max(eu, std::fabs(q.velocity[0] - ue));
      et = std::max(et, std::fabs(T - (c.Tw + A * (std::pow(h, 4) - std::pow(h - 2.0 * y, 4)) / 48.0)));
      umax = std::max(umax, ue);
    }
    std::printf(
        "Poiseuille n=%d: iterations %ld, max |u - exact| %.3e of u_max, max |T - exact| %.3e of the rise\n",
        n, r.iterations, eu / umax, et / rise);
    // second order: C / n^2 with the measured C ~ 1.0 (u) and ~ 8 (T)
    EXPECT_LT(eu, (n == 8 ? 0.02 : 0.005) * umax);
    EXPECT_LT(et, (n == 8 ? 0.15 : 0.04) * rise);
    if (eu_prev > 0.0) {
      EXPECT_GT(std::log2(eu_prev / eu), 1.8);
      EXPECT_GT(std::log2(et_prev / et), 1.8);
    }
    eu_prev = eu, et_prev = et;
  }
}

// Stokes' first problem: a wall set impulsively into motion at U under fluid at rest;
// u = U erfc(y / (2 sqrt(nu t))). Low Mach (U = 5 m/s), constant viscosity, adiabatic wall: viscous
// heating changes the density by 1e-4, far below the tolerance. Time-accurate explicit SSP-RK2.
TEST(StokesFirstProblem, ErfcProfile) {
  const GasTransport gas = constant_viscosity(1.2e-2);
  const double rho = 1.2, p = 1e5, U = 5.0, t_end = 0.01;
  const double nu = gas.viscosity_Pa_s / rho;
  double err_prev = 0.0;
  for (int n : {40, 80}) {
    Boundaries b = Boundaries::all(BoundaryKind::periodic);
    b.side[1][0] = BoundarySide(BoundaryKind::no_slip_wall);
    b.side[1][0].wall.velocity = {U, 0.0, 0.0};
    b.side[1][1] = BoundarySide(BoundaryKind::slip_wall);
    const double H = 0.1;  // 5 boundary-layer thicknesses 2 sqrt(nu t)
    Solver s(Grid::uniform({1, n, 1}, {{{0.0, H}, {0.0, H}, {0.0, H}}}), viscous_options(gas), b);
    s.initialize([&](const Vec3&) { return Primitive{rho, {0.0, 0.0, 0.0}, p}; });
    s.advance(t_end, 1000000);
    double err = 0.0;
    for (int j = 0; j < n; ++j) {
      const double y = s.grid().center(0, j, 0)[1];
      err = std::max(err, std::fabs(s.primitive(0, j, 0).velocity[0] -
                                    U * std::erfc(y / (2.0 * std::sqrt(nu * t_end)))));
    }
    std::printf("Stokes n=%d: %ld steps, max |u - U erfc| = %.3e U\n", n, s.steps(), err / U);
    EXPECT_LT(err, (n == 40 ? 5e-3 : 1.5e-3) * U);
    if (err_prev > 0.0) {
      EXPECT_GT(std::log2(err_prev / err), 1.5);
    }
    err_prev = err;
  }
}

// Taylor-Couette flow between an inner cylinder (r1, rotating at w1) and an outer one (r2, w2) on a
// curvilinear annulus O-grid: u_theta = A r + B / r, A = (w2 r2^2 - w1 r1^2)/(r2^2 - r1^2),
// B = (w1 - w2) r1^2 r2^2 / (r2^2 - r1^2), independent of the density for constant mu; the torque on
// the inner cylinder per unit length is 4 pi mu B (from the wall faces' viscous flux).
TEST(TaylorCouette, RotatingCylindersOnAnnulus) {
  const GasTransport gas = constant_viscosity(0.04);
  const double r1 = 0.01, r2 = 0.02, w1 = 2000.0, w2 = -500.0, Tw = 300.0, p = 1e5, dz = 1e-3;
  const double A = (w2 * r2 * r2 - w1 * r1 * r1) / (r2 * r2 - r1 * r1);
  const double B = (w1 - w2) * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
  double err_prev = 0.0;
  for (int n : {8, 16}) {
    Boundaries b = Boundaries::all(BoundaryKind::symmetry);
    b.side[1][0].kind = b.side[1][1].kind = BoundaryKind::periodic;
    for (int s = 0; s < 2; ++s) {
      BoundarySide& w = b.side[0][s];
      w = BoundarySide(BoundaryKind::no_slip_wall);
      w.thermal = WallThermal::isothermal;
      w.wall_temperature_K = Tw;
      w.wall.omega = {0.0, 0.0, s == 0 ? w1 : w2};
    }
    Solver s(annulus(uniform_nodes(r1, r2, n), 4 * n, dz), viscous_options(gas), b);
    const double rho = p / (gas.gas_constant * Tw);
    s.initialize([&](const Vec3&) { return Primitive{rho, {0.0, 0.0, 0.0}, p}; });
    const SteadyResult r = s.solve_steady(lusgs(1e-8));
    ASSERT_TRUE(r.converged) << r.iterations;
    double err = 0.0;
    for (int j = 0; j < 4 * n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 x = s.grid().center(i, j, 0);
        const double rr = std::hypot(x[0], x[1]);
        const Primitive q = s.primitive(i, j, 0);
        const double ut = (-x[1] * q.velocity[0] + x[0] * q.velocity[1]) / rr;
        const double ur = (x[0] * q.velocity[0] + x[1] * q.velocity[1]) / rr;
        err = std::max({err, std::fabs(ut - (A * rr + B / rr)), std::fabs(ur)});
      }
    // torque about z on the inner cylinder: the fluid's viscous momentum flux through the wall faces
    double torque = 0.0;
    for (const BoundaryFaceFlux& f : s.boundary_faces(0, 0))
      torque -= cross(f.center, {f.total[1], f.total[2], f.total[3]})[2];
    const double exact =
        -4.0 * std::numbers::pi * gas.viscosity_Pa_s * B * dz;  // it brakes the inner cylinder
    std::printf(
        "Taylor-Couette n=%dx%d: iterations %ld, max |u - exact| %.3e of w1 r1, torque %.5e vs %.5e N m "
        "(%+.2f %%)\n",
        n, 4 * n, r.iterations, err / (w1 * r1), torque, exact, 100.0 * (torque / exact - 1.0));
    // second order in the cell size (measured 2.0 % and 0.53 % of w1 r1; torque -1.1 % and -0.28 %)
    EXPECT_LT(err, (n == 8 ? 0.025 : 0.007) * w1 * r1);
    EXPECT_NEAR(torque / exact, 1.0, n == 8 ? 0.015 : 0.005);
    if (err_prev > 0.0) {
      EXPECT_GT(std::log2(err_prev / err), 1.5);
    }
    err_prev = err;
  }
}

}  // namespace
}  // namespace beamride::cfd

namespace beamride::cfd {
namespace {

// LU-SGS and the explicit scheme (SSP-RK2 stages with the local time step, CFL 0.5) march the same
// discrete equations, so both reach the same steady state: here a compressible Poiseuille channel,
// both to a 1e-8 drop of every residual norm; LU-SGS takes fewer iterations (the wall times are
// printed, not asserted: speed belongs in benchmarks; docs/cfd.md has the flat-plate comparison).
TEST(SteadyMarch, LuSgsReachesTheExplicitSteadyState) {
  const GasTransport gas = constant_viscosity(0.04);
  Channel c;
  c.n = 8;
  SolverOptions o = viscous_options(gas);
  o.momentum_source = {8.0 * gas.viscosity_Pa_s * 50.0 / (c.h * c.h), 0.0, 0.0};
  Solver a = channel_solver(c, o), b = channel_solver(c, o);
  const SteadyResult ri = a.solve_steady(lusgs(1e-8));
  SteadyOptions ex;
  ex.method = SteadyMethod::explicit_rk;
  ex.cfl = 0.5;
  ex.tolerance = 1e-8;
  ex.max_iterations = 1000000;
  ex.history_every = 1000;
  const SteadyResult re = b.solve_steady(ex);
  ASSERT_TRUE(ri.converged);
  ASSERT_TRUE(re.converged);
  std::printf("Poiseuille n=8 to 1e-8: LU-SGS %ld iterations %.3f s, explicit %ld iterations %.3f s\n",
              ri.iterations, ri.wall_s, re.iterations, re.wall_s);
  EXPECT_LT(ri.iterations, re.iterations);
  double umax = 0.0, diff = 0.0;
  for (int j = 0; j < c.n; ++j) {
    const Primitive p = a.primitive(0, j, 0), q = b.primitive(0, j, 0);
    umax = std::max(umax, std::fabs(p.velocity[0]));
    // velocity and temperature are unique; the density level of the closed channel is its mass, which the
    // LU-SGS transient does not conserve (dU = M^-1 R), so the pressure level may differ
    const double tp = p.p / p.rho, tq = q.p / q.rho;
    diff = std::max({diff, std::fabs(p.velocity[0] - q.velocity[0]), std::fabs(tp - tq) / tp * 50.0});
  }
  EXPECT_LT(diff, 1e-6 * umax);
  EXPECT_EQ(ri.history.back().iteration, ri.iterations);
  EXPECT_LE(ri.drop, 1e-8);
}

}  // namespace
}  // namespace beamride::cfd

namespace beamride::cfd {
namespace {

// A no-slip immersed wall: Couette flow under an immersed slab (signed distance h - y) sliding at U,
// above an isothermal block wall at rest, with the slab's face on a cell face. The immersed wall stress
// mu (u_c - U) / (dy/2) makes the linear velocity exact; the adiabatic slab gives
// T = Tw + Pr U^2 / c_p (y/h - y^2 / (2 h^2)), second order. The wall load on the slab is the shear
// mu U / h per area against its motion.
TEST(ImmersedNoSlip, CouetteUnderASlidingSlab) {
  const GasTransport gas = constant_viscosity(0.04);
  const double h = 0.01, U = 60.0, Tw = 300.0, p = 1e5, cp = gas.cp(kGamma);
  double err_prev = 0.0;
  for (int n : {8, 16}) {
    const double dy = h / n;
    Boundaries b = Boundaries::all(BoundaryKind::periodic);
    b.side[1][0] = BoundarySide(BoundaryKind::no_slip_wall);
    b.side[1][0].thermal = WallThermal::isothermal;
    b.side[1][0].wall_temperature_K = Tw;
    b.side[1][1] = BoundarySide(BoundaryKind::slip_wall);
    Solver s(Grid::uniform({1, n + 4, 1}, {{{0.0, dy}, {0.0, h + 4 * dy}, {0.0, dy}}}), viscous_options(gas),
             b);
    const double rho = p / (gas.gas_constant * Tw);
    s.initialize([&](const Vec3&) { return Primitive{rho, {0.0, 0.0, 0.0}, p}; });
    s.set_body(SolidShape{[&](const Vec3& x) { return h - x[1]; },
                          [](const Vec3&) {
                            return Vec3{0.0, -1.0, 0.0};
                          }});
    s.set_wall_motion(RigidMotion{{U, 0.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}});
    const SteadyResult r = s.solve_steady(lusgs(1e-10));
    ASSERT_TRUE(r.converged) << r.iterations;
    double err_u = 0.0, err_t = 0.0;
    const double rise = gas.prandtl * U * U / (2.0 * cp);  // at the slab
    for (int j = 0; j < n; ++j) {
      const double y = s.grid().center(0, j, 0)[1] / h;
      const Primitive q = s.primitive(0, j, 0);
      err_u = std::max(err_u, std::fabs(q.velocity[0] - U * y));
      err_t = std::max(err_t,
                       std::fabs(q.p / (q.rho * gas.gas_constant) - (Tw + 2.0 * rise * (y - 0.5 * y * y))));
    }
    s.step(1e-9);                                               // one step records the wall load
    const double shear = gas.viscosity_Pa_s * U / h * dy * dy;  // on the slab's face area dy * dy
    std::printf(
        "immersed Couette n=%d: %ld iterations, max |u - exact| %.2e m/s, max |T - exact| %.2e of the rise, "
        "load %.4e N vs %.4e N\n",
        n, r.iterations, err_u, err_t / rise, s.wall_load().force[0], -shear);
    EXPECT_LT(err_u, 1e-6 * U);
    EXPECT_LT(err_t, (n == 8 ? 0.006 : 0.0015) * rise);  // measured 3.9e-3 and 9.8e-4
    EXPECT_NEAR(s.wall_load().force[0], -shear, 1e-6 * shear);
    if (err_prev > 0.0) {
      EXPECT_GT(std::log2(err_prev / err_t), 1.8);
    }
    err_prev = err_t;
  }
}

}  // namespace
}  // namespace beamride::cfd

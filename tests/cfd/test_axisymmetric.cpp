// Axisymmetric blocks (docs/models.md#the-flow-solvers-numerics): a uniform state stays uniform (the
// geometric source balances the unequal radial faces), a solid-body rotation with its centrifugal pressure is
// an equilibrium (the swirl source), and a point blast on the axis expands at the Sedov-Taylor rate of the
// spherical blast it is.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/cfd/blast.hpp"
#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/immersed.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::cfd {
namespace {

Boundaries axis_box(BoundaryKind outer) {
  Boundaries b = Boundaries::all(outer);
  b.side[1][0].kind = BoundaryKind::axis;
  return b;
}

// At rest and in a uniform axial stream, first order and MUSCL on characteristics: unchanged to round-off
// after 40 steps (1e-12; the per-radian face areas of neighbouring rings differ by Δr Δx, which the
// source p Δr Δx cancels exactly only up to round-off in p (r_hi - r_lo) Δx).
TEST(Axisymmetric, UniformStateStaysUniform) {
  for (Reconstruction rec : {Reconstruction::first_order, Reconstruction::muscl_characteristic})
    for (double u : {0.0, 80.0}) {
      SolverOptions o;
      o.reconstruction = rec;
      o.threads = 1;
      Solver s(Grid::axisymmetric(20, 16, {0.0, 1.0}, {0.0, 0.8}), o, axis_box(BoundaryKind::outflow));
      const Primitive q{1.2, {u, 0, 0}, 1e5};
      s.initialize([&](const Vec3&) { return q; });
      s.advance(1.0, 40);
      const Extent& e = s.grid().extent();
      for (int j = 0; j < e.nj; ++j)
        for (int i = 0; i < e.ni; ++i) {
          const Primitive p = s.primitive(i, j, 0);
          ASSERT_NEAR(p.rho, q.rho, 1e-12 * q.rho) << i << " " << j;
          ASSERT_NEAR(p.p, q.p, 1e-11 * q.p) << i << " " << j;
          ASSERT_NEAR(p.velocity[0], u, 1e-9 * (u + 1.0));
          ASSERT_NEAR(p.velocity[1], 0.0, 1e-9 * 340.0);
        }
    }
}

// Solid-body rotation w = Ω r with p = p0 + ρ Ω² r²/2 (uniform ρ) is steady. The discrete balance
// is second order where the solution is smooth, so the spurious radial velocity (mean over the radius,
// after 2 ms) falls by ~4 (between 3 and 5.5) when the cells are halved; its maximum sits at the axis,
// where minmod clips the slope of the pressure minimum and the balance is first order (ratio > 1.7).
// Measured: mean 0.36 -> 0.099 m/s, max 2.3 -> 1.2 m/s for Ω R = 200 m/s.
TEST(Axisymmetric, SolidBodyRotationIsAnEquilibrium) {
  const double omega = 400.0, rho = 1.0, p0 = 1e5, R = 0.5;
  double vr_max[2], vr_mean[2];
  for (int level = 0; level < 2; ++level) {
    const int nr = 16 << level;
    SolverOptions o;
    o.threads = 1;
    Boundaries b = axis_box(BoundaryKind::periodic);
    b.side[1][1].kind = BoundaryKind::slip_wall;
    Solver s(Grid::axisymmetric(4, nr, {0.0, 0.1}, {0.0, R}), o, b);
    s.initialize([&](const Vec3& x) {
      const double r = x[1];
      return Primitive{rho, {0, 0, omega * r}, p0 + 0.5 * rho * omega * omega * r * r};
    });
    s.advance(2e-3, 100000);
    vr_max[level] = vr_mean[level] = 0.0;
    for (int j = 0; j < nr; ++j) {
      const double v = std::fabs(s.primitive(1, j, 0).velocity[1]);
      vr_max[level] = std::max(vr_max[level], v);
      vr_mean[level] += v / nr;
    }
  }
  EXPECT_GT(vr_mean[0] / vr_mean[1], 3.0) << vr_mean[0] << " " << vr_mean[1];
  EXPECT_LT(vr_mean[0] / vr_mean[1], 5.5) << vr_mean[0] << " " << vr_mean[1];
  EXPECT_GT(vr_max[0] / vr_max[1], 1.7) << vr_max[0] << " " << vr_max[1];
  EXPECT_LT(vr_max[1], 0.01 * omega * R);
}

// A blast on the axis: the Sedov-Taylor radius xi0 (E t²/rho)^(1/5) along the axis and across it,
// within 3 % at ~20 cells per radius (the 3-D octant test gets −1.32 % at 64³, docs/cfd.md); energy
// conserved to round-off (the axis carries no flux).
TEST(Axisymmetric, AxisBlastFollowsSedov) {
  const int n = 64;
  SolverOptions o;
  o.threads = 1;
  o.cfl = 0.4;
  Solver s(Grid::axisymmetric(2 * n, n, {-0.5, 0.5}, {0.0, 0.5}), o, axis_box(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e-5}; });
  const double h = 0.5 / n;
  const DepositionSource src{{0, 0, 0}, {0, 0, 0}};
  deposit_energy(s, uniform_energy_field(s.grid(), 1.0 / (2 * M_PI), 3.5 * h, src), 1.0, src);
  const double e0 = s.totals().energy;
  s.advance(0.05, 100000);
  EXPECT_NEAR(s.totals().energy, e0, 1e-12 * e0);
  const double exact = sedov_radius(1.0, 1.0, 0.05);
  // density peak along +x on the axis row, and along r in the column through the centre
  auto peak = [&](bool along_axis) {
    double best = 0.0, at = 0.0;
    for (int m = 0; m < n; ++m) {
      const int i = along_axis ? n + m : n, j = along_axis ? 0 : m;
      const double r = s.primitive(i, j, 0).rho;
      if (r > best) best = r, at = along_axis ? s.grid().center(i, j, 0)[0] : s.grid().center(i, j, 0)[1];
    }
    return at;
  };
  EXPECT_NEAR(peak(true) / exact, 1.0, 0.03);
  EXPECT_NEAR(peak(false) / exact, 1.0, 0.03);
}

// The residual R = V dU/dt (what the steady march and LU-SGS drive to zero) is the explicit update
// over its step: one forward-Euler step of a first-order scheme changes each fluid cell by dt R / V,
// to round-off, with thin walls (both sides fluid: the per-side mirror fluxes are corrections added
// after the sweep) across both lattice directions. The wall corrections of R were scaled by the
// Cartesian face area Δy Δz, not the per-radian area r Δr or r_f Δx of an axisymmetric block.
TEST(Axisymmetric, ResidualIsTheExplicitUpdateOverItsStep) {
  struct Wall {
    const char* name;
    SolidShape shape;
  };
  const double h = 0.05;                // 20 x 16 cells over 1.0 x 0.8
  auto sheet = [&](int d, double at) {  // a wall 0.6 cells thick across direction d, between two cell centres
    return SolidShape{[=](const Vec3& p) { return std::fabs(p[d] - at) - 0.3 * h; },
                      [=](const Vec3& p) {
                        Vec3 n{0, 0, 0};
                        n[d] = p[d] < at ? -1.0 : 1.0;
                        return n;
                      }};
  };
  const Wall walls[] = {{"disc across r", sheet(0, 0.55 + 0.1 * h)},
                        {"cylinder along x", sheet(1, 0.40 + 0.1 * h)}};
  for (const Wall& w : walls) {
    SolverOptions o;
    o.threads = 1;
    o.reconstruction = Reconstruction::first_order;
    o.time = TimeScheme::euler;
    Solver s(Grid::axisymmetric(20, 16, {0.0, 1.0}, {0.0, 0.8}), o, axis_box(BoundaryKind::slip_wall));
    s.initialize([](const Vec3& x) {
      const double d2 = (x[0] - 0.3) * (x[0] - 0.3) + x[1] * x[1];
      return Primitive{1.0 + 0.5 * std::exp(-d2 / 0.02),
                       {10.0 * x[1], -5.0 * x[0], 3.0},
                       1e5 * (1.0 + std::exp(-d2 / 0.02))};
    });
    s.set_body(w.shape);
    ASSERT_GT(s.body()->thin_wall_faces(), 0u) << w.name;
    Field r;
    s.residual(r);
    const Field u0 = s.conserved();
    const double dt = 0.5 * s.stable_dt();
    s.step(dt);
    const Extent& e = s.grid().extent();
    double worst = 0.0, scale = 0.0;
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, 0);
        if (!s.body()->is_fluid(c)) continue;
        for (int v = 0; v < kNumVars; ++v) {
          const double du = s.conserved().var(v)[c] - u0.var(v)[c];
          const double expected = dt * r.var(v)[c] / s.grid().volume(i, j, 0);
          worst = std::max(worst, std::fabs(du - expected) / (std::fabs(u0.var(v)[c]) + 1.0));
          scale = std::max(scale, std::fabs(du) / (std::fabs(u0.var(v)[c]) + 1.0));
        }
      }
    EXPECT_GT(scale, 1e-6) << w.name << ": the step changed nothing";
    EXPECT_LT(worst, 1e-12) << w.name;
  }
}

}  // namespace
}  // namespace beamride::cfd

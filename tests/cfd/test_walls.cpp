// Immersed solids as wall faces: thin walls are tight (no mass crosses them, whatever their thickness
// relative to the cell), the wall load balances the fluid's momentum change to round-off (the
// body-plus-fluid momentum of a periodic box is conserved), the reflected shock off an immersed wall
// has the Rankine-Hugoniot pressure, and the loads do not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>

#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/immersed.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::cfd {
namespace {

// A plane slab of thickness t through the point c with unit normal n.
SolidShape slab(const Vec3& c, const Vec3& n, double t) {
  return {[=](const Vec3& p) { return std::fabs(dot(p - c, n)) - 0.5 * t; }, {}};
}

struct Halves {
  double lower = 0, upper = 0;  // mass on either side of the plane through c with normal n
};
Halves masses(const Solver& s, const Vec3& c, const Vec3& n) {
  const Extent& e = s.grid().extent();
  Halves h;
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t cell = e.index(i, j, k);
        if (!s.body()->is_fluid(cell)) continue;
        const double m = s.conserved().var(IDN)[cell] * s.grid().volume(i, j, k);
        (dot(s.grid().center(i, j, k) - c, n) < 0 ? h.lower : h.upper) += m;
      }
  return h;
}

// A pressure jump of 10 across a wall of 0.3, 1.3 and 2.5 cells, straight and oblique, in a closed
// box: the mass on each side stays what it was to round-off over 150 steps (the flow on both sides
// is violent: a shock and an expansion run into the wall).
TEST(Walls, ThinWallIsTight) {
  const int n = 24;
  const double h = 1.0 / n;
  for (double thickness : {0.3, 1.3, 2.5})
    for (const Vec3& normal : {Vec3{1, 0, 0}, Vec3{std::cos(0.5), std::sin(0.5), 0.0}}) {
      SolverOptions o;
      o.threads = 1;
      Solver s(Grid::uniform({n, n, 4}, {{{0, 1}, {0, 1}, {0, 4 * h}}}), o,
               Boundaries::all(BoundaryKind::slip_wall));
      const Vec3 c{0.5 + 0.17 * h, 0.5, 0.0};  // off the cell faces
      s.initialize([&](const Vec3& x) {
        return dot(x - c, normal) < 0 ? Primitive{1.0, {0, 0, 0}, 10.0} : Primitive{0.125, {0, 0, 0}, 1.0};
      });
      s.set_body(slab(c, normal, thickness * h));
      if (thickness < 1.0) {
        EXPECT_GT(s.body()->thin_wall_faces(), 0u) << "no fluid-fluid wall face";
      }
      const Halves before = masses(s, c, normal);
      s.advance(1.0, 150);
      const Halves after = masses(s, c, normal);
      EXPECT_NEAR(after.lower, before.lower, 1e-13 * before.lower) << "thickness " << thickness;
      EXPECT_NEAR(after.upper, before.upper, 1e-13 * before.upper) << "thickness " << thickness;
      // the wall did work on nothing: it is pushed towards the low pressure side
      EXPECT_GT(dot(s.wall_load().force, normal), 0.0);
    }
}

// Fluid and solid in a periodic box (no boundary carries momentum): the fluid's momentum change and
// the wall impulse sum to zero to round-off, step by step, for a sphere and a disc thinner than a cell hit by
// an off-centre blast, with SSP-RK2 and SSP-RK3 (the load's stage weights).
TEST(Walls, FluidMomentumAndWallImpulseBalance) {
  for (TimeScheme ts : {TimeScheme::ssp_rk2, TimeScheme::ssp_rk3})
    for (int shape = 0; shape < 2; ++shape) {
      SolverOptions o;
      o.threads = 1;
      o.time = ts;
      const int n = 24;
      Solver s(Grid::uniform({n, n, n}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o,
               Boundaries::all(BoundaryKind::periodic));
      s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
      if (shape == 0)
        s.set_body(BodyOfRevolution::sphere({0.1, 0.05, 0.0}, 0.3, 64));
      else  // a disc thinner than a cell: a slab cut by a sphere (the max of two signed distances)
        s.set_body({[](const Vec3& p) {
                      const Vec3 c{0.2, 0.0, 0.0};
                      return std::max(std::fabs(dot(p - c, Vec3{0.8, 0.6, 0.0})) - 0.02, norm(p - c) - 0.5);
                    },
                    {}});
      RigidMotion m;
      m.center = {0.1, 0.05, 0.0};
      s.set_wall_motion(m);
      const DepositionSource src{{-0.4, -0.3, 0.2}, {0, 0, 0}};
      deposit_energy(s, uniform_energy_field(s.grid(), 5.0, 0.25, src), 5.0 / 7.0, src);
      Vec3 impulse{0, 0, 0};
      const Vec3 p0 = s.totals().momentum;
      s.advance(1.0, 60, [&] { impulse = impulse + s.last_dt() * s.wall_load().force; });
      const Vec3 dp = s.totals().momentum - p0;
      ASSERT_GT(norm(impulse), 1e-3);
      if (shape == 1) {
        EXPECT_GT(s.body()->thin_wall_faces(), 10u);
      }
      for (int m2 = 0; m2 < 3; ++m2)
        EXPECT_NEAR(dp[m2] + impulse[m2], 0.0, 1e-12 * norm(impulse))
            << m2 << " shape " << shape << " impulse " << impulse[m2];
    }
}

// A shock of Mach 2 runs into an immersed wall (a slab normal to x, 1.5 cells thick) and reflects:
// the pressure behind the reflected shock is the Rankine-Hugoniot value (p5/p1 = 10.0 for M = 2,
// gamma = 1.4; Anderson, Modern Compressible Flow, section 7.7), and the wall load per unit area is
// that pressure minus the still gas's pressure behind the wall.
TEST(Walls, ReflectedShockPressureOnImmersedWall) {
  const double gamma = 1.4, ms = 2.0;
  const double p1 = 1.0, rho1 = 1.0, a1 = std::sqrt(gamma * p1 / rho1);
  // incident shock (moving into gas at rest): state 2 behind it
  const double p2 = p1 * (1 + 2 * gamma / (gamma + 1) * (ms * ms - 1));
  const double rho2 = rho1 * (gamma + 1) * ms * ms / ((gamma - 1) * ms * ms + 2);
  const double u2 = ms * a1 * (1 - rho1 / rho2);
  // reflected shock: Mach number MR from MR/(MR^2-1) = Ms/(Ms^2-1) sqrt(1 + 2(g-1)/(g+1)^2 (Ms^2-1)(g +
  // 1/Ms^2))
  const double rhs =
      ms / (ms * ms - 1) *
      std::sqrt(1 + 2 * (gamma - 1) / ((gamma + 1) * (gamma + 1)) * (ms * ms - 1) * (gamma + 1 / (ms * ms)));
  const double mr = (1 + std::sqrt(1 + 4 * rhs * rhs)) / (2 * rhs);
  const double p5 = p2 * (1 + 2 * gamma / (gamma + 1) * (mr * mr - 1));
  // independent check of MR: the reflected shock brings the gas behind it to rest, so its velocity
  // jump 2 a2/(g+1) (MR - 1/MR) equals u2
  const double a2 = std::sqrt(gamma * p2 / rho2);
  EXPECT_NEAR(2 * a2 / (gamma + 1) * (mr - 1 / mr), u2, 1e-12 * u2);

  const int n = 400;
  SolverOptions o;
  o.threads = 1;
  Solver s(Grid::uniform({n, 1, 1}, {{{0, 1}, {0, 1.0 / n}, {0, 1.0 / n}}}), o,
           Boundaries::all(BoundaryKind::outflow));
  s.initialize([&](const Vec3& x) {
    return x[0] < 0.5 ? Primitive{rho2, {u2, 0, 0}, p2} : Primitive{rho1, {0, 0, 0}, p1};
  });
  const double wall = 0.7 + 0.3 / n;
  s.set_body(slab({wall, 0, 0}, {1, 0, 0}, 1.5 / n));
  // the incident shock reaches the wall at t = 0.085; the reflected one (lab speed ~0.98) meets the
  // contact surface (speed u2 = 1.48, from x = 0.5) at t = 0.115: look at t = 0.105
  s.advance(0.105, 100000);
  // load per unit area: p5 from the shocked side, minus p1 of the still gas behind the wall
  const double area = 1.0 / (double(n) * n);
  const double p_wall = s.wall_load().force[0] / area + p1;
  EXPECT_NEAR(p_wall / p5, 1.0, 0.02) << "p_wall " << p_wall << " p5 " << p5;
}

// Loads and flow with walls are the same on 1 and 2 threads, bit for bit.
TEST(Walls, LoadsIndependentOfThreads) {
  ForceMoment fm[2];
  std::vector<double> rho[2];
  for (int t = 0; t < 2; ++t) {
    SolverOptions o;
    o.threads = t + 1;
    Solver s(Grid::uniform({20, 18, 16}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o,
             Boundaries::all(BoundaryKind::outflow));
    s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
    s.set_body(slab({0.1, 0.0, 0.05}, {0.0, 0.6, 0.8}, 0.03));
    const DepositionSource src{{-0.3, -0.4, -0.3}, {0, 0, 0}};
    deposit_energy(s, uniform_energy_field(s.grid(), 5.0, 0.3, src), 5.0 / 7.0, src);
    s.advance(1.0, 25);
    fm[t] = s.wall_load();
    rho[t] = s.conserved().raw();
  }
  for (int m = 0; m < 3; ++m) {
    EXPECT_EQ(fm[0].force[m], fm[1].force[m]);
    EXPECT_EQ(fm[0].moment[m], fm[1].moment[m]);
  }
  EXPECT_TRUE(rho[0] == rho[1]);
}

}  // namespace
}  // namespace beamride::cfd

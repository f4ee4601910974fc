// Immersed body: signed distance of a body of revolution, zero force in uniform pressure, symmetric
// forces in a uniform flow past a sphere, and the push of a blast beside the body.
#include <gtest/gtest.h>

#include <cmath>

#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/immersed.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::cfd {
namespace {

TEST(BodyOfRevolution, SphereDistanceAndNormal) {
  const BodyOfRevolution s = BodyOfRevolution::sphere({0.1, 0.2, 0.3}, 0.5, 256);
  // polyline chords deviate from the circle by R (1 - cos(pi/256)) = 3.8e-5 R
  EXPECT_NEAR(s.distance({0.1, 0.2, 0.3}), -0.5, 1e-4);
  EXPECT_NEAR(s.distance({1.1, 0.2, 0.3}), 0.5, 1e-4);
  EXPECT_NEAR(s.distance({0.1, 0.2 + 0.3, 0.3 + 0.4}), 0.0, 1e-4);
  const Vec3 n = s.normal({0.1, 0.2, 1.3});
  EXPECT_NEAR(n[2], 1.0, 1e-6);
  const Vec3 m = s.normal({0.1, 0.2, 0.4});  // inside: still outward; the nearest chord of the polyline
  EXPECT_NEAR(m[2], 1.0, 1e-4);              // tilts the normal by up to pi/512 (1 - cos = 1.9e-5)
  const BodyOfRevolution c = BodyOfRevolution::cylinder({0, 0, 0}, {0, 0, 1}, 0.2, 1.0);
  EXPECT_NEAR(c.distance({0.3, 0, 0}), 0.1, 1e-12);
  EXPECT_NEAR(c.distance({0, 0, 0.7}), 0.2, 1e-12);
  EXPECT_NEAR(c.distance({0.1, 0, 0}), -0.1, 1e-12);
}

// The triangulation is closed and oriented outward: sum of area vectors 0, sum x.S/3 = volume.
TEST(BodyOfRevolution, TriangulationClosedAndOutward) {
  const BodyOfRevolution s = BodyOfRevolution::sphere({0, 0, 0}, 1.0, 64);
  const Surface surf = s.triangulate(64);
  Vec3 sum{0, 0, 0};
  double vol = 0.0;
  for (std::size_t t = 0; t < surf.area.size(); ++t)
    sum = sum + surf.area[t], vol += dot(surf.centroid[t], surf.area[t]) / 3;
  EXPECT_LT(norm(sum), 1e-13);
  EXPECT_NEAR(vol, 4.0 / 3.0 * M_PI, 0.01);  // polyhedral approximation: 64 x 64 facets
  EXPECT_NEAR(surf.total_area(), 4 * M_PI, 0.02);
}

Solver box_with_sphere(int n, const Boundaries& b, const Primitive& q, const BodyOfRevolution& body) {
  SolverOptions o;
  o.threads =
      1;  // thread independence is tested in test_solver.cpp; one thread keeps CI fast when oversubscribed
  o.cfl = 0.4;
  Solver s(Grid::uniform({n, n, n}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o, b);
  s.initialize([&](const Vec3&) { return q; });
  s.set_body(body);
  return s;
}

// Uniform pressure p: F = -p sum S = 0 for a closed surface whatever the interpolation, and the flow
// stays at rest around the body (ghost cells mirror a state at rest): zero to round-off (1e-12 p A).
TEST(Immersed, UniformPressureGivesZeroForce) {
  const BodyOfRevolution body = BodyOfRevolution::sphere({0.05, -0.03, 0.02}, 0.4, 96);
  Solver s = box_with_sphere(24, Boundaries::all(BoundaryKind::slip_wall), {1.0, {0, 0, 0}, 2.5}, body);
  EXPECT_GT(s.body()->ghosts().size(), 100u);
  s.advance(10.0, 10);
  const Surface surf = body.triangulate(96);
  const ForceMoment fm = integrate_pressure(s.grid(), s.primitives(), surf, {0, 0, 0});
  EXPECT_LT(norm(fm.force), 1e-12 * 2.5 * surf.total_area());
  EXPECT_LT(norm(fm.moment), 1e-12 * 2.5 * surf.total_area());
}

// Supersonic uniform flow along +x past a sphere on the axis of the box: drag along +x, the lateral
// force and the moment about the centre vanish by symmetry (to 1e-3 of the drag: the symmetry is
// broken only by the staircase of the cells about the sphere, which is symmetric too, and by round-off).
TEST(Immersed, SphereInUniformFlowHasSymmetricDrag) {
  const Primitive inflow{1.0, {2.0 * std::sqrt(1.4), 0, 0}, 1.0};  // Mach 2
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[0][0] = {BoundaryKind::inflow, inflow};
  const BodyOfRevolution body = BodyOfRevolution::sphere({0, 0, 0}, 0.3, 96);
  Solver s = box_with_sphere(20, b, inflow, body);
  s.advance(0.6, 150);  // the bow shock stands in front of the sphere by then
  const ForceMoment fm = integrate_pressure(s.grid(), s.primitives(), body.triangulate(96), {0, 0, 0});
  EXPECT_GT(fm.force[0], 0.0);
  EXPECT_LT(std::fabs(fm.force[1]), 1e-3 * fm.force[0]);
  EXPECT_LT(std::fabs(fm.force[2]), 1e-3 * fm.force[0]);
  EXPECT_LT(norm(fm.moment), 1e-3 * fm.force[0] * 0.3);
}

// A blast beside the body pushes it away from the blast: a point blast at (-0.6, 0, 0) next to a
// sphere at the origin gives F_x > 0 and no lateral force (same symmetry argument).
TEST(Immersed, BlastPushesBodyAway) {
  const BodyOfRevolution body = BodyOfRevolution::sphere({0, 0, 0}, 0.3, 96);
  Solver s = box_with_sphere(20, Boundaries::all(BoundaryKind::outflow), {1.0, {0, 0, 0}, 0.01}, body);
  const DepositionSource src{{-0.6, 0.0, 0.0}, {0, 0, 0}};
  deposit_energy(s, uniform_energy_field(s.grid(), 1.0, 0.2, src), 5.0 / 7.0, src);
  const Surface surf = body.triangulate(96);
  double fx_max = 0.0, fy_max = 0.0;
  s.advance(0.06, 1000, [&] {
    const ForceMoment fm = integrate_pressure(s.grid(), s.primitives(), surf, {0, 0, 0});
    // subtract the ambient pressure's contribution, zero for the closed surface
    fx_max = std::max(fx_max, fm.force[0]);
    fy_max = std::max({fy_max, std::fabs(fm.force[1]), std::fabs(fm.force[2])});
  });
  EXPECT_GT(fx_max, 0.05);
  EXPECT_LT(fy_max, 1e-3 * fx_max);
}

// Deposition conserves the energy exactly and adds the kinetic share as outward momentum.
TEST(EnergyDeposition, ExactTotalAndSplit) {
  SolverOptions o;
  o.threads = 1;
  Solver s(Grid::uniform({16, 16, 16}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o,
           Boundaries::all(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.2, {0.1, 0.0, 0.0}, 1.0}; });
  const Totals before = s.totals();
  const DepositionSource line{{0.0, 0.0, 0.0}, {0, 0, 1}};
  const double q = deposit_energy(s, uniform_energy_field(s.grid(), 3.0, 0.5, line), 5.0 / 7.0, line);
  const Totals after = s.totals();
  EXPECT_NEAR(q, 3.0, 1e-13);
  EXPECT_NEAR(after.energy - before.energy, 3.0, 1e-12);
  EXPECT_NEAR(after.mass, before.mass, 1e-13);
  // kinetic energy gained = 2/7 of the deposit
  double ke0 = 0.0, ke1 = 0.0;
  const Extent& e = s.grid().extent();
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) {
        const double v = s.grid().volume(i, j, k);
        const Primitive p = s.primitive(i, j, k);
        ke1 += 0.5 * p.rho * dot(p.velocity, p.velocity) * v;
        ke0 += 0.5 * 1.2 * 0.01 * v;
        (void)e;
      }
  EXPECT_NEAR(ke1 - ke0, 3.0 * 2.0 / 7.0, 1e-12);
  // line source: no momentum along the line, radial momentum cancels by symmetry
  EXPECT_NEAR(after.momentum[2], 0.0, 1e-12);
  EXPECT_NEAR(after.momentum[1], 0.0, 1e-12);
}

}  // namespace
}  // namespace beamride::cfd

// The rigid body coupled to the flow in the frame of its centre of mass (core/coupling/coupled_body):
// a free slab driven by a reflected shock follows the piston solution, and a free body in a
// periodic box conserves the total (gas + body) momentum in the lab frame to round-off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/cfd/energy_deposition.hpp"
#include "core/coupling/coupled_body.hpp"

namespace beamride::coupling {
namespace {

using cfd::Primitive;
using cfd::Vec3;

cfd::SolidShape slab(double x0, double thickness) {
  return {[=](const Vec3& p) { return std::fabs(p[0] - x0) - 0.5 * thickness; }, {}};
}

// A Mach-2 shock hits a free slab (1.5 cells thick) of mass m per face area A. While the slab is
// slow, the load is the reflected-shock pressure p5 on the front less p1 behind, reduced by the
// acoustic impedances of the gas it recedes from and compresses: m dV/dt = A (p5 - p1 - Z V),
// Z = rho5 a5 + rho1 a1, so V = (Δp/Z)(1 - exp(-Z A (t - t_hit)/m)). The mass is chosen so that the
// exponent reaches 0.3 (a 14 % correction to the linear rise); the slab's velocity after 0.06 time
// units must match within 2 % (the reflected shock forms over a few cells: ~1 % of the time).
TEST(CoupledBody, FreeSlabFollowsTheReflectedShockPiston) {
  const double gamma = 1.4, ms = 2.0, p1 = 1.0, rho1 = 1.0, a1 = std::sqrt(gamma * p1 / rho1);
  const double p2 = p1 * (1 + 2 * gamma / (gamma + 1) * (ms * ms - 1));
  const double rho2 = rho1 * (gamma + 1) * ms * ms / ((gamma - 1) * ms * ms + 2);
  const double u2 = ms * a1 * (1 - rho1 / rho2), a2 = std::sqrt(gamma * p2 / rho2);
  // reflected shock: its velocity jump 2 a2/(g+1) (MR - 1/MR) brings the gas to rest
  const double k = u2 * (gamma + 1) / (2 * a2);
  const double mr = 0.5 * (k + std::sqrt(k * k + 4));
  const double p5 = p2 * (1 + 2 * gamma / (gamma + 1) * (mr * mr - 1));
  const double rho5 = rho2 * (gamma + 1) * mr * mr / ((gamma - 1) * mr * mr + 2);
  const double a5 = std::sqrt(gamma * p5 / rho5);
  const double z = rho5 * a5 + rho1 * a1;

  const int n = 400;
  const double area = 1.0 / (double(n) * n), wall = 0.7 + 0.3 / n;
  const double t_hit = (wall - 0.5) / (ms * a1), t_end = t_hit + 0.06;
  const double mass = z * area * (t_end - t_hit) / 0.3;
  cfd::SolverOptions o;
  o.threads = 1;
  cfd::Solver s(cfd::Grid::uniform({n, 1, 1}, {{{0, 1}, {0, 1.0 / n}, {0, 1.0 / n}}}), o,
                cfd::Boundaries::all(cfd::BoundaryKind::outflow));
  s.initialize([&](const Vec3& x) {
    return x[0] < 0.5 ? Primitive{rho2, {u2, 0, 0}, p2} : Primitive{rho1, {0, 0, 0}, p1};
  });
  s.set_body(slab(wall, 1.5 / n));
  RigidBody body;
  body.mass = mass;
  CoupledBody coupled(s, body, {}, false);
  while (coupled.time() < t_end) coupled.step(t_end);
  const double dp = p5 - p1;
  const double exact = dp / z * (1 - std::exp(-z * area * (t_end - t_hit) / mass));
  EXPECT_NEAR(coupled.body().velocity.x() / exact, 1.0, 0.02)
      << "V " << coupled.body().velocity.x() << " exact " << exact << " linear "
      << dp * area * (t_end - t_hit) / mass;
}

// A free sphere in a periodic box hit by an off-centre blast: in the lab frame the gas momentum
// sum rho (u' + V) vol plus the body's m V is conserved to round-off, step by step; the gas in the
// body's frame is shifted by -ΔV every step. (The walls do not take the body's rotation here: a
// rotating staircase surface lets a little mass through its faces, the swept volume.)
void periodic_box_momentum(cfd::WallModel walls) {
  cfd::SolverOptions o;
  o.threads = 1;
  o.walls = walls;
  const int n = 20;
  cfd::Solver s(cfd::Grid::uniform({n, n, n}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o,
                cfd::Boundaries::all(cfd::BoundaryKind::periodic));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
  s.set_body(cfd::BodyOfRevolution::sphere({0.05, 0.1, -0.05}, 0.35, 64));
  const cfd::DepositionSource src{{-0.45, -0.3, 0.25}, {0, 0, 0}};
  cfd::deposit_energy(s, cfd::uniform_energy_field(s.grid(), 4.0, 0.3, src), 5.0 / 7.0, src);
  RigidBody body;
  body.mass = 0.2;  // light: it moves
  body.inertia = {0.01, 0.01, 0.01};
  cfd::RigidMotion m;
  m.center = {0.05, 0.1, -0.05};
  s.set_wall_motion(m);
  CoupledBody coupled(s, body, {}, false);
  auto lab_momentum = [&]() -> Eigen::Vector3d {  // a value: an Eigen expression would outlive v
    const cfd::Totals t = s.totals();
    const Eigen::Vector3d v = coupled.body().velocity;
    return Eigen::Vector3d(t.momentum[0] + t.mass * v.x(), t.momentum[1] + t.mass * v.y(),
                           t.momentum[2] + t.mass * v.z()) +
           coupled.body().mass * v;
  };
  const Eigen::Vector3d p0 = lab_momentum();
  for (int k = 0; k < 40; ++k) coupled.step(1e9);
  const Eigen::Vector3d p1 = lab_momentum();
  const double scale = coupled.body().mass * coupled.body().velocity.norm();
  ASSERT_GT(scale, 1e-3);
  EXPECT_LT((p1 - p0).norm(), 1e-12 * (scale + p0.norm()) + 1e-14) << (p1 - p0).transpose();
}

TEST(CoupledBody, PeriodicBoxConservesGasPlusBodyMomentum) {
  periodic_box_momentum(cfd::WallModel::staircase);
}

// The same with cut-cell walls: the gas of every cell with kappa > 0 (its momentum a density per fluid
// volume) shifts with the frame, and the walls' load is the momentum they take out of the gas.
TEST(CoupledBody, PeriodicBoxConservesGasPlusBodyMomentumWithCutCells) {
  periodic_box_momentum(cfd::WallModel::cut_cell);
}

// Galilean invariance: a sphere started impulsively through still air (walls moving at V) and the
// same sphere at rest in a uniform stream -V (walls at rest) feel the same force history. Two
// things keep it from being exact, both physical model limits rather than resolution: AUSM-DV's
// dissipation depends on the frame (the flux is not Galilean invariant), and the walls of the first
// case stay where they are (the mask is frozen during a pulse) while the sphere would have moved
// V t, 7 % of its radius by t = 0.25 (the impulsive start's transient, two sound crossings of the
// radius). Measured: the impulse gap is 0.57 % (24 cells) and 0.65 % (48) at M = 0.085, 4.1 % and
// 4.8 % at M = 0.25 — it grows with the displacement, not with the cell size; every sample of the
// force history (same steps in both frames) within 3.0 % of the peak at both resolutions (the
// largest gap is in the first steps of the impulsive start). The test asks, at M = 0.085 and both
// resolutions, 1 % on the impulse and 5 % of the peak on the history.
struct GalileanGap {
  double impulse = 0, history = 0;
};

GalileanGap galilean_gap(int n) {
  const double v = 0.1, radius = 0.35, t_end = 0.25;
  const Vec3 center{0.0, 0.0, 0.0};
  auto make = [&](const Vec3& gas, const Vec3& walls) {
    cfd::SolverOptions o;
    o.threads = 1;
    auto s = std::make_unique<cfd::Solver>(cfd::Grid::uniform({n, n, n}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o,
                                           cfd::Boundaries::all(cfd::BoundaryKind::periodic));
    s->initialize([&](const Vec3&) { return Primitive{1.0, gas, 1.0}; });
    s->set_body(cfd::BodyOfRevolution::sphere(center, radius, 64));
    cfd::RigidMotion m;
    m.center = center;
    m.velocity = walls;
    s->set_wall_motion(m);
    return s;
  };
  auto moving = make({0, 0, 0}, {v, 0, 0});
  auto stream = make({-v, 0, 0}, {0, 0, 0});
  const double dt = 0.5 * stream->stable_dt();  // the same steps in both frames
  GalileanGap gap;
  double impulse_moving = 0, impulse_stream = 0, peak = 0, worst = 0;
  for (double t = 0; t < t_end - 1e-12; t += dt) {
    const double step = std::min(dt, t_end - t);
    moving->step(step);
    stream->step(step);
    const double fm = moving->wall_load().force[0], fs = stream->wall_load().force[0];
    impulse_moving += fm * step;
    impulse_stream += fs * step;
    peak = std::max(peak, std::fabs(fs));
    worst = std::max(worst, std::fabs(fm - fs));
  }
  EXPECT_LT(impulse_moving, 0.0);  // drag against the motion in both frames
  EXPECT_LT(impulse_stream, 0.0);
  gap.impulse = std::fabs(impulse_moving - impulse_stream) / std::fabs(impulse_stream);
  gap.history = worst / peak;
  return gap;
}

TEST(CoupledBody, MovingThroughStillAirEqualsAtRestInAStream) {
  for (int n : {24, 48}) {
    const GalileanGap gap = galilean_gap(n);
    EXPECT_LT(gap.impulse, 0.01) << n << " cells";
    EXPECT_LT(gap.history, 0.05) << n << " cells";
    std::printf("%d cells: impulse gap %.3g, history gap %.3g of the peak\n", n, gap.impulse, gap.history);
  }
}

}  // namespace
}  // namespace beamride::coupling

// Aerodynamic coefficients from the flow solver (core/coupling/aero.hpp): the reduction of a load to
// wind- and body-axis coefficients (exact identities), the mirror symmetry of the flow at zero angle
// of attack, the signs at an angle of attack, and one flow (a flat disc normal to the stream) on the
// axisymmetric and the 3-D block.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/coupling/aero.hpp"

using namespace beamride;
using coupling::AeroCoefficients;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// A short time-accurate case on the type 200 at 4 cells per radius.
coupling::AeroSetup tiny(double alpha_deg) {
  coupling::AeroSetup s;
  s.alpha_rad = alpha_deg * kDeg;
  s.cells_per_radius = 4;
  s.margins = {2.0, 2.0, 4.0};
  s.method = coupling::AeroMethod::time_accurate;
  s.duration_lengths = 3.0;
  s.average_lengths = 1.0;
  s.solver.threads = 1;
  return s;
}
}  // namespace

// C_D, C_L in wind axes and C_A, C_N in body axes are one force in two bases: C_N = C_L cos α + C_D sin α,
// C_A = C_D cos α − C_L sin α; a force along the stream is pure drag; C_m = −M_z/(q S L).
TEST(AeroCoefficients, WindAndBodyAxesAreOneForce) {
  const Eigen::Vector3d f(-3.0, 1.5, 0.0), m(0.0, 0.0, 0.25);
  const double q_s = 2.0, q_s_l = 0.5;
  for (double a : {0.0, 7.0, 30.0, 90.0}) {
    const AeroCoefficients c = coupling::aero_coefficients(f, m, a * kDeg, q_s, q_s_l);
    EXPECT_NEAR(c.normal, c.lift * std::cos(a * kDeg) + c.drag * std::sin(a * kDeg), 1e-14) << a;
    EXPECT_NEAR(c.axial, c.drag * std::cos(a * kDeg) - c.lift * std::sin(a * kDeg), 1e-14) << a;
    EXPECT_DOUBLE_EQ(c.axial, 1.5);
    EXPECT_DOUBLE_EQ(c.normal, -0.75);
    EXPECT_DOUBLE_EQ(c.pitching_moment, -0.5);
    EXPECT_NEAR(std::hypot(c.drag, c.lift), std::hypot(f.x(), f.y()) / q_s, 1e-14) << a;
  }
  // the air comes along -(cos a, sin a, 0): a force along it is drag only
  const double a = 20.0 * kDeg;
  const AeroCoefficients d = coupling::aero_coefficients(Eigen::Vector3d(-std::cos(a), -std::sin(a), 0.0),
                                                         Eigen::Vector3d::Zero(), a, 1.0, 1.0);
  EXPECT_NEAR(d.drag, 1.0, 1e-15);
  EXPECT_NEAR(d.lift, 0.0, 1e-15);
}

TEST(AeroSetup, RejectsWhatItCannotCompute) {
  coupling::AeroSetup s = tiny(0.0);
  s.mach = 0.0;
  EXPECT_THROW(coupling::estimate_aero(s), std::invalid_argument);
  s = tiny(0.0);
  s.alpha_rad = 95.0 * kDeg;
  EXPECT_THROW(coupling::estimate_aero(s), std::invalid_argument);
  s = tiny(5.0);
  s.mode = coupling::PulseMode::axisymmetric;
  EXPECT_THROW(coupling::estimate_aero(s), std::invalid_argument);
  s = tiny(0.0);
  s.average_lengths = s.duration_lengths;
  EXPECT_THROW(coupling::estimate_aero(s), std::invalid_argument);
  s = tiny(0.0);
  s.turbulence = true;
  EXPECT_THROW(coupling::estimate_aero(s), std::invalid_argument);
  s = tiny(0.0);
  s.max_memory_bytes = 1e3;
  EXPECT_THROW(coupling::run_aero(s), std::invalid_argument);
}

// At α = 0 the 3-D half block is mirror symmetric in y (the box is centred on the axis, the scheme
// treats +y and −y alike): no normal force, lift or pitching moment beyond round-off, while the drag
// is that of a real flow (positive, order 1). (Over tens of passage times the wake's instability
// amplifies the round-off: C_N = −1e-3 after 60 at 6 cells per radius, docs/aero.md.)
TEST(Aero, ZeroAngleOfAttackIn3DHasNoNormalForceOrMoment) {
  coupling::AeroSetup s = tiny(0.0);
  s.mode = coupling::PulseMode::three_d;
  const coupling::AeroResult r = coupling::run_aero(s);
  EXPECT_EQ(r.grid.mode, coupling::PulseMode::three_d);
  EXPECT_TRUE(r.grid.symmetric);
  EXPECT_GT(r.mean.drag, 0.1);
  EXPECT_LT(r.mean.drag, 3.0);
  EXPECT_LT(std::fabs(r.mean.normal), 1e-10 * r.mean.drag);
  EXPECT_LT(std::fabs(r.mean.pitching_moment), 1e-10 * r.mean.drag);
  EXPECT_EQ(r.force_N.z(), 0.0);  // the half block's z force is its mirror image's opposite
  EXPECT_GT(r.steps, 10);
  EXPECT_TRUE(r.reached_end);
}

// At an angle of attack the air crosses the vehicle towards −y: the normal force pushes the vehicle
// the same way (C_N > 0, against its lateral velocity), and it grows with the angle.
TEST(Aero, NormalForceOpposesTheLateralVelocityAndGrowsWithTheAngle) {
  const coupling::AeroResult a5 = coupling::run_aero(tiny(5.0));
  const coupling::AeroResult a10 = coupling::run_aero(tiny(10.0));
  EXPECT_EQ(a5.grid.mode, coupling::PulseMode::three_d);
  EXPECT_GT(a5.mean.normal, 0.0);
  EXPECT_GT(a10.mean.normal, 1.5 * a5.mean.normal);
  EXPECT_LT(a5.force_N.y(), 0.0);
}

// The same flow on the axisymmetric block (whole-vehicle load 2π × per radian) and on the 3-D half
// block (2 × the half's): a flat disc, whose flow separates at its edge whatever the lattice, has the
// same drag on both to the lattices' difference (measured at 8 cells per radius: 1.780 and 1.771 over
// 4 of 10 passage times L/V, 1.796 and 1.787 over 2 of 6, the test's); a wrong share factor would
// be off by 2, π or 2π. (The type 200 is not such a case: its 5-mm
// inlet gap between shroud and forebody is under a cell and closes differently on the two
// lattices, docs/aero.md.)
TEST(Aero, AFlatDiscHasTheSameDragOnAxisymmetricAnd3DBlocks) {
  coupling::AeroSetup s;
  s.mach = 0.3;
  s.cells_per_radius = 8;  // at 6 the two differ by 6 % (1.831 and 1.719)
  s.margins = {2.0, 2.0, 4.0};
  s.method = coupling::AeroMethod::time_accurate;
  s.duration_lengths = 6.0;
  s.average_lengths = 2.0;
  s.solver.threads = 2;
  const double radius = s.vehicle.reference_radius_m, half = 0.125 * radius;  // a quarter radius thick
  auto sdf = [radius, half](double x, double r) {
    const double qx = std::fabs(x) - half, qr = r - radius;
    return std::hypot(std::max(qx, 0.0), std::max(qr, 0.0)) + std::min(std::max(qx, qr), 0.0);
  };
  coupling::AeroBody disc;
  disc.shape_meridian = {[sdf](const cfd::Vec3& p) { return sdf(p[0], p[1]); }, {}};
  disc.shape_3d = {[sdf](const cfd::Vec3& p) { return sdf(p[0], std::hypot(p[1], p[2])); }, {}};
  disc.x_min_m = -half, disc.x_max_m = half, disc.radius_m = radius;
  s.body = disc;
  const coupling::AeroResult axi = coupling::run_aero(s);
  s.mode = coupling::PulseMode::three_d;
  const coupling::AeroResult box = coupling::run_aero(s);
  std::printf("disc C_D: axisymmetric %.4f, 3-D %.4f\n", axi.mean.drag, box.mean.drag);
  EXPECT_EQ(axi.grid.mode, coupling::PulseMode::axisymmetric);
  EXPECT_EQ(box.grid.mode, coupling::PulseMode::three_d);
  EXPECT_NEAR(axi.reference_area_m2, std::numbers::pi * radius * radius, 1e-5);
  EXPECT_GT(axi.mean.drag, 1.0);  // a bluff body in a blocked stream (the margins are 2 radii)
  EXPECT_NEAR(box.mean.drag / axi.mean.drag, 1.0, 0.03);
}

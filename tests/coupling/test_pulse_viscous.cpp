// The viscous pulse (core/coupling/pulse, docs/viscous.md): no-slip walls spinning with the vehicle,
// the steady spinning flow as the initial flow, marched once and then taken from the cache for the
// next pulse of the same vehicle (the same steady state, bit for bit, and so the same pulse), and
// marched again when anything it depends on changes (here the spin). The friction of the no-slip
// walls spinning at +omega about x brakes them: a negative axial torque.
#include <gtest/gtest.h>

#include <cmath>

#include "core/coupling/pulse.hpp"
#include "core/coupling/steady_cache.hpp"
#include "core/vehicle/scaling.hpp"
#include "tests/coupling/small_pulse.hpp"

namespace beamride::coupling {
namespace {

PulseSetup small_viscous_case() {
  PulseSetup s = small_case();
  s.mode = PulseMode::axisymmetric;
  s.max_tstar = 2.0;
  s.viscous = true;
  s.steady_initial = true;
  // the cache is under test here, not the steady state: a short march (docs/viscous.md has the
  // convergence of the spinning flow)
  s.steady.max_iterations = 100;
  return s;
}

TEST(ViscousPulse, SteadySpinningFlowIsCachedAndReused) {
  clear_steady_flows();
  PulseSetup s = small_viscous_case();
  const PulseResult first = run_pulse(s);
  ASSERT_TRUE(first.steady_initial);
  EXPECT_EQ(first.steady_iterations, 100);
  EXPECT_FALSE(first.steady_cached);
  // the walls spin at +omega about x: friction brakes them
  EXPECT_LT(first.steady_torque_Nm, 0.0);
  const PulseResult second = run_pulse(s);
  EXPECT_TRUE(second.steady_cached);
  EXPECT_EQ(second.steady_iterations, first.steady_iterations);
  EXPECT_EQ(second.steady_torque_Nm, first.steady_torque_Nm);
  EXPECT_EQ(second.impulse_Ns.x(), first.impulse_Ns.x());
  EXPECT_EQ(second.angular_impulse_Nms.x(), first.angular_impulse_Nms.x());
  EXPECT_EQ(second.steps, first.steps);
  s.vehicle.spin_rpm *= 0.5;
  const PulseResult slower = run_pulse(s);
  EXPECT_FALSE(slower.steady_cached);
  // a different spin, a different steady flow: the torque changes
  EXPECT_NE(slower.steady_torque_Nm, first.steady_torque_Nm);
  std::printf(
      "steady spinning flow: %ld iterations (%.2f s), torque %.4e N m; at half the spin %.4e N m; "
      "axial impulse %.5e N s, angular impulse %.4e N m s\n",
      first.steady_iterations, first.steady_wall_s, first.steady_torque_Nm, slower.steady_torque_Nm,
      first.impulse_Ns.x(), first.angular_impulse_Nms.x());
}

// The mirror image of a spin about x in the plane z = 0 is the opposite spin, so the z -> -z
// symmetry plane cannot hold a spinning vehicle's viscous flow: such a 3-D pulse takes the whole box
// (before the fix it took the half, its swirl was held at zero on the plane and its axial torque,
// dropped as the two halves' "cancelling" part, was exactly 0). Without spin, or inviscid, the half.
TEST(ViscousPulse, ASpinningVehicleIn3DTakesTheWholeBox) {
  PulseSetup s = small_viscous_case();
  s.mode = PulseMode::three_d;
  s.cells_per_radius = 4;
  s.steady.max_iterations = 20;
  const PulseEstimate spinning = estimate(s);
  EXPECT_FALSE(spinning.symmetric);
  EXPECT_EQ(spinning.cells[2], spinning.cells[1]);
  PulseSetup inviscid = s;
  inviscid.viscous = false, inviscid.steady_initial = false;
  EXPECT_TRUE(estimate(inviscid).symmetric);
  PulseSetup still = s;
  still.vehicle.spin_rpm = 0.0;
  EXPECT_TRUE(estimate(still).symmetric);
  clear_steady_flows();
  s.max_tstar = 0.2, s.end_quiet_tstar = 0.1;
  const PulseResult r = run_pulse(s);
  EXPECT_FALSE(r.grid.symmetric);
  EXPECT_LT(r.steady_torque_Nm, 0.0);  // friction brakes the spin, as on the axisymmetric block
}

TEST(ViscousPulse, OptionsNeedViscousFlow) {
  PulseSetup s = small_viscous_case();
  EXPECT_NO_THROW(s.validate());
  // each refusal for its own reason, named by its field
  auto refusal = [](const PulseSetup& bad) -> std::string {
    try {
      bad.validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  s.viscous = false;
  EXPECT_EQ(refusal(s).rfind("steady_initial:", 0), 0u) << refusal(s);
  s.steady_initial = false;
  s.turbulence = true;
  EXPECT_EQ(refusal(s).rfind("turbulence:", 0), 0u) << refusal(s);
}

}  // namespace
}  // namespace beamride::coupling

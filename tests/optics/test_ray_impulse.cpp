// The ray-impulse data-map builder (core/impulse/ray_impulse.hpp).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "core/impulse/ray_impulse.hpp"

using namespace beamride;

namespace {

vehicle::Vehicle gaussian_vehicle() {
  vehicle::Vehicle v;
  v.beam.profile = vehicle::BeamProfile::gaussian;
  return v;
}

// Small, fast options for tests: 24 x 32 rays, coarse panels (the properties tested are exact
// symmetries and signs, which do not depend on the resolution).
impulse::RayImpulseOptions quick() {
  impulse::RayImpulseOptions o;
  o.trace.pattern = {24, 32};
  o.surface_azimuths = 16;
  o.surface_edge_per_radius = 0.1;
  return o;
}

}  // namespace

TEST(RayImpulse, OnAxisAxialImpulseIsCalibratedToKbE) {
  const vehicle::Vehicle v;
  const impulse::RayImpulseModel model(v, vehicle::LightcraftGeometry{});
  const auto inc = model.increment(0, 0, 0);
  const double du = v.pulse.impulse_coupling_Ns_per_J * v.pulse.energy_J / v.mass_kg;  // Eq. 30: 1.42 m/s
  EXPECT_NEAR(inc.dU_mps[0], du, 1e-12 * du);
  // Axisymmetric load: lateral and angular parts cancel up to round-off of the sums.
  EXPECT_LT(std::abs(inc.dU_mps[1]), 1e-12 * du);
  EXPECT_LT(std::abs(inc.dU_mps[2]), 1e-12 * du);
  EXPECT_LT(std::abs(inc.dOmega_radps[1]), 1e-9);
  EXPECT_LT(std::abs(inc.dOmega_radps[2]), 1e-9);
  EXPECT_EQ(inc.dOmega_radps[0], 0.0);
  EXPECT_GT(model.calibration(), 0.0);
}

TEST(RayImpulse, SmallLateralOffsetsAreRestoring) {
  // Gaussian beam: any offset brightens the beam side of the mirror; the blast on that side pushes
  // the shroud outwards, i.e. the vehicle towards the beam centre (ΔU_y with the sign of y).
  const impulse::RayImpulseModel g(gaussian_vehicle(), vehicle::LightcraftGeometry{}, quick());
  for (double y : {0.002, 0.005, 0.01, 0.02}) {
    EXPECT_GT(g.increment(y, 0, 0).dU_mps[1], 0.0) << y;
    EXPECT_LT(g.increment(-y, 0, 0).dU_mps[1], 0.0) << y;
    EXPECT_GT(g.increment(0, y, 0).dU_mps[2], 0.0) << y;
  }
  // Restoring grows with the offset at first (a linear restoring impulse near the axis).
  EXPECT_GT(g.increment(0.01, 0, 0).dU_mps[1], 1.5 * g.increment(0.005, 0, 0).dU_mps[1]);
  // Uniform 7.2-cm beam: the 5.3-cm mirror stays fully lit up to 1.9 cm, no lateral impulse there;
  // beyond, the dark far rim gives the same restoring sign.
  const vehicle::Vehicle v;
  const impulse::RayImpulseModel u(v, vehicle::LightcraftGeometry{}, quick());
  const double axial = u.increment(0, 0, 0).dU_mps[0];
  EXPECT_LT(std::abs(u.increment(0.015, 0, 0).dU_mps[1]), 1e-12 * axial);
  EXPECT_GT(u.increment(0.03, 0, 0).dU_mps[1], 0.0);
  EXPECT_LT(u.increment(-0.03, 0, 0).dU_mps[1], 0.0);
  // Less light captured, less axial impulse.
  EXPECT_LT(u.increment(0.03, 0, 0).dU_mps[0], axial);
}

TEST(RayImpulse, MirrorSymmetryYToMinusY) {
  const impulse::RayImpulseModel m(gaussian_vehicle(), vehicle::LightcraftGeometry{}, quick());
  for (const auto& [y, z] : {std::pair{0.01, 0.0}, std::pair{0.02, 0.013}, std::pair{0.035, -0.01}}) {
    const auto a = m.increment(y, z, 0), b = m.increment(-y, z, 0);
    const double s = std::abs(a.dU_mps[0]);
    // Sums over mirrored panels in a different order: round-off (1e-12 of the axial increment).
    EXPECT_NEAR(a.dU_mps[0], b.dU_mps[0], 1e-12 * s);
    EXPECT_NEAR(a.dU_mps[1], -b.dU_mps[1], 1e-12 * s);
    EXPECT_NEAR(a.dU_mps[2], b.dU_mps[2], 1e-12 * s);
    EXPECT_NEAR(a.dOmega_radps[1], b.dOmega_radps[1], 1e-9);   // L_y from z offsets, unchanged
    EXPECT_NEAR(a.dOmega_radps[2], -b.dOmega_radps[2], 1e-9);  // L_z from y offsets, flips
  }
  // z -> -z with the tilt in the x–y plane.
  const auto c = m.increment(0.01, 0.02, 0.1), d = m.increment(0.01, -0.02, 0.1);
  EXPECT_NEAR(c.dU_mps[1], d.dU_mps[1], 1e-12 * c.dU_mps[0]);
  EXPECT_NEAR(c.dU_mps[2], -d.dU_mps[2], 1e-12 * c.dU_mps[0]);
  EXPECT_NEAR(c.dOmega_radps[1], -d.dOmega_radps[1], 1e-9);
  EXPECT_NEAR(c.dOmega_radps[2], d.dOmega_radps[2], 1e-9);
  // A pure y offset at zero tilt has no z-response at all.
  const auto e = m.increment(0.02, 0.0, 0.0);
  EXPECT_LT(std::abs(e.dU_mps[2]), 1e-12 * e.dU_mps[0]);
  EXPECT_LT(std::abs(e.dOmega_radps[1]), 1e-9);
}

TEST(RayImpulse, SameInputsGiveTheSameMapWhateverTheThreads) {
  const vehicle::Vehicle v;
  impulse::Axes axes{{-0.03, 0.0, 0.03}, {-0.02, 0.02}, {0.0, 0.1}};
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto a = impulse::build_ray_impulse_map(v, vehicle::LightcraftGeometry{}, axes, quick());
  omp_set_num_threads(std::max(2, threads));
  const auto b = impulse::build_ray_impulse_map(v, vehicle::LightcraftGeometry{}, axes, quick());
  omp_set_num_threads(threads);
  ASSERT_EQ(a.values.size(), b.values.size());
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    EXPECT_EQ(a.values[i].dU_mps, b.values[i].dU_mps) << i;
    EXPECT_EQ(a.values[i].dOmega_radps, b.values[i].dOmega_radps) << i;
  }
  EXPECT_EQ(a.builder, "ray-impulse");
  EXPECT_EQ(a.provenance, b.provenance);
  EXPECT_NO_THROW(a.validate());
}

TEST(RayImpulse, ScaledVehicleGivesTheSameResponseAtScaledOffsets) {
  // Geometric scaling by k with E ∝ m (ε = 1): the calibrated axial increment k_b E/m is unchanged,
  // and so is the lateral response at offsets scaled by k (docs/datamap.md: offsets scale with r/r0).
  const vehicle::Vehicle v = gaussian_vehicle();
  const double mass_ratio = 10.0 / v.mass_kg, k = std::cbrt(mass_ratio);
  vehicle::Vehicle big = v;
  big.mass_kg *= mass_ratio;
  big.pulse.energy_J *= mass_ratio;
  big.beam.radius_m *= k;
  for (int i = 0; i < 3; ++i) big.inertia_kgm2[i] *= std::pow(mass_ratio, 5.0 / 3.0);  // I ∝ m r²
  const vehicle::LightcraftGeometry g;
  const impulse::RayImpulseModel a(v, g, quick()), b(big, g.scaled(k), quick());
  const auto ia = a.increment(0.012, 0.004, 0.05), ib = b.increment(0.012 * k, 0.004 * k, 0.05);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ib.dU_mps[i], ia.dU_mps[i], 1e-9 * ia.dU_mps[0]) << i;
  // ΔΩ = L/I with L ∝ k_b E r and I ∝ m r²: ΔΩ scales as 1/k.
  for (int i = 1; i < 3; ++i) EXPECT_NEAR(ib.dOmega_radps[i] * k, ia.dOmega_radps[i], 1e-8) << i;
}

TEST(RayImpulse, RejectsInvalidInput) {
  vehicle::Vehicle v;
  v.mass_kg = 0;
  EXPECT_THROW(impulse::RayImpulseModel(v, vehicle::LightcraftGeometry{}), std::invalid_argument);
  // A tilt beyond 80 deg fails inside the parallel node loop; the error reaches the caller.
  const impulse::Axes axes{{0.0}, {0.0}, {0.0, 1.5}};
  EXPECT_THROW(
      impulse::build_ray_impulse_map(vehicle::Vehicle{}, vehicle::LightcraftGeometry{}, axes, quick()),
      std::invalid_argument);
}

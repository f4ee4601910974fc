// Multi-pulse flight (core/flight): against an independent 1-D integration, mirror symmetry,
// the paper's Π, terminations, and the GA controller against the fixed beam.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/dynamics/atmosphere.hpp"
#include "core/flight/flight.hpp"
#include "core/impulse/table_builder.hpp"
#include "core/vehicle/scaling.hpp"
#include "optimizers/ga.hpp"

namespace bf = beamride::flight;
namespace bi = beamride::impulse;
namespace bd = beamride::dynamics;

namespace {

constexpr double spin_radps = 10000.0 * 2.0 * std::numbers::pi / 60.0;

// A map that gives the same purely axial increment whatever the incidence (single-node axes).
bi::DataMap uniform_axial_map(double du) {
  bi::DataMap m;
  m.axes = {{0.0}, {0.0}, {0.0}};
  m.mass_kg = 0.0325;
  m.energy_J = 420;
  m.reference_radius_m = 0.0612;
  m.inertia_kgm2 = {4.65e-5, 6.03e-5, 6.03e-5};  // the default vehicle's: the map is its own
  m.ambient_density_kgm3 = 1.225;
  m.ambient_pressure_Pa = 101325;
  m.builder = "table";
  m.allocate();
  m.values[0].dU_mps = {du, 0, 0};
  return m;
}

// Purely axial increments du[0..2] at y = −30, 0, +30 mm (z = 0, no tilt), linear in between.
bi::DataMap axial_map_along_y(const std::array<double, 3>& du) {
  bi::DataMap m;
  m.axes = {{-0.03, 0.0, 0.03}, {0.0}, {0.0}};
  m.mass_kg = 0.0325;
  m.energy_J = 420;
  m.reference_radius_m = 0.0612;
  m.inertia_kgm2 = {4.65e-5, 6.03e-5, 6.03e-5};  // the default vehicle's: the map is its own
  m.ambient_density_kgm3 = 1.225;
  m.ambient_pressure_Pa = 101325;
  m.allocate();
  for (std::size_t i = 0; i < 3; ++i) m.at(i, 0, 0).dU_mps = {du[i], 0, 0};
  return m;
}

bi::DataMap linear_map(const beamride::vehicle::Vehicle& v) {
  const bi::LinearImpulseModel c;
  return bi::build_table_map(c, v, bi::linear_model_axes(c));
}

// The per-pulse search through the GA with the paper's settings (population 20, 40 children,
// 100 generations, BLX-0.5, MGG, no mutation), one Rng for the whole flight.
bf::PulseSearch ga_search(beamride::opt::Rng& rng) {
  return [&rng](const bf::PulseProblem& p) {
    beamride::opt::GeneticAlgorithm ga;
    beamride::opt::Problem problem;
    problem.dimension = p.dimension;
    problem.lower = p.lower;
    problem.upper = p.upper;
    problem.evaluate = [&p](const beamride::opt::Vector& x) {
      beamride::opt::Evaluation e;
      e.f = p.evaluate(x);
      return e;
    };
    const beamride::opt::Result r = ga.minimize(problem, {}, rng);
    return bf::SearchOutcome{r.x, r.f, r.evaluations};
  };
}

}  // namespace

TEST(Flight, VerticalFlightMatchesIndependentOneDimensionalIntegration) {
  // u' = −g0 (R/(R+h))² − ½ ρ(h) S C_D u|u| / m between pulses; u += Δu (ρ/ρ0)^{1/2} w0/w(h) at
  // t_k = k/f. Integrated here with its own RK4 at 1e-4 s (1-D, 385 steps per interval).
  const beamride::vehicle::Vehicle v;
  bf::FlightSetup setup = bf::make_setup(v, uniform_axial_map(1.4215));
  setup.stop.max_pulses = 400;
  setup.stop.duration_s = 1e9;
  std::vector<bf::PulseRecord> records;
  bf::TrackingController tracking;
  const bd::State start = bf::launch_state(setup, Eigen::Vector3d::Zero(), spin_radps);
  const bf::FlightSummary sum =
      bf::fly(setup, start, tracking, {[&](const bf::PulseRecord& r) { records.push_back(r); }, {}});
  ASSERT_EQ(sum.termination, bf::Termination::pulses);
  ASSERT_EQ(records.size(), 400u);

  const double g0 = 9.80665, re = 6.371e6, s = v.reference_area_m2, cd = v.drag_coefficient, m = v.mass_kg;
  const double w0 = v.beam.radius_m, zr = std::numbers::pi * w0 * w0 / v.beam.wavelength_m;
  auto accel = [&](double h, double u) {
    const double g = g0 * (re / (re + h)) * (re / (re + h));
    return -g - 0.5 * bd::ussa1976_density_kgm3(h) * s * cd * u * std::abs(u) / m;
  };
  double h = 0, u = 0;
  const double period = 1.0 / 26.0;
  const int sub = 385;
  for (std::size_t k = 0; k < records.size(); ++k) {
    // Before pulse k: compare. 1e-7 m and 1e-8 m/s: both integrators are far more accurate than
    // that (RK4 errors ~1e-12 here); a wrong sign, a missing decay factor or a drag on the wrong
    // area shows at the 1e-2 level within a few pulses.
    EXPECT_NEAR(records[k].state.position_m.x(), h, 1e-7 + 1e-9 * h) << "pulse " << k;
    EXPECT_NEAR(records[k].state.velocity_E_mps().x(), u, 1e-8) << "pulse " << k;
    // Eqs. 10–11 at the flight's own altitude (exact), then used at the 1-D altitude.
    const double hf = records[k].state.position_m.x();
    EXPECT_NEAR(records[k].decay_factor,
                std::sqrt(bd::ussa1976_density_kgm3(hf) / 1.225) / std::sqrt(1 + (hf / zr) * (hf / zr)),
                1e-14);
    const double decay = std::sqrt(bd::ussa1976_density_kgm3(h) / 1.225) / std::sqrt(1 + (h / zr) * (h / zr));
    u += 1.4215 * decay;
    const double dt = period / sub;
    for (int i = 0; i < sub; ++i) {
      const double k1h = u, k1u = accel(h, u);
      const double k2h = u + 0.5 * dt * k1u, k2u = accel(h + 0.5 * dt * k1h, u + 0.5 * dt * k1u);
      const double k3h = u + 0.5 * dt * k2u, k3u = accel(h + 0.5 * dt * k2h, u + 0.5 * dt * k2u);
      const double k4h = u + dt * k3u, k4u = accel(h + dt * k3h, u + dt * k3u);
      h += dt / 6 * (k1h + 2 * k2h + 2 * k3h + k4h);
      u += dt / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
    }
  }
  EXPECT_GT(h, 100.0);  // it does climb: ~14 s of flight
  // No lateral motion, no tilt, the spin untouched.
  EXPECT_LT(sum.max_lateral_offset_m, 1e-12);
  EXPECT_LT(sum.max_angular_offset_rad, 1e-12);
  EXPECT_NEAR(sum.final_state.rates_b_radps.x(), spin_radps, 1e-9);
}

TEST(Flight, PulsesNeverChangeTheAxialSpin) {
  const beamride::vehicle::Vehicle v;
  bi::DataMap map = uniform_axial_map(1.4);
  map.values[0].dOmega_radps = {50.0, 1.0, -2.0};
  bf::FlightSetup setup = bf::make_setup(v, map);
  bd::State s = bf::launch_state(setup, Eigen::Vector3d::Zero(), spin_radps);
  const bf::PulseEffect e = bf::apply_pulse(setup, s, {});
  ASSERT_TRUE(e.captured);
  // At the ground the decay factor is ρ(0)/ρ0 = 1 to the USSA constants' rounding (~1e-6).
  EXPECT_NEAR(e.decay_factor, 1.0, 1e-5);
  EXPECT_EQ(s.rates_b_radps.x(), spin_radps);
  EXPECT_NEAR(s.rates_b_radps.y(), 1.0 * e.decay_factor, 1e-15);
  EXPECT_NEAR(s.rates_b_radps.z(), -2.0 * e.decay_factor, 1e-15);
  setup.keep_axial_spin = false;
  bf::apply_pulse(setup, s, {});
  EXPECT_NEAR(s.rates_b_radps.x(), spin_radps + 50.0 * e.decay_factor, 1e-12);
}

TEST(Flight, MirrorSymmetryOfTheLinearMapIsRespected) {
  // Reflection y → −y maps the flight from +5 mm with spin +P onto the flight from −5 mm with spin
  // −P (angular velocity is a pseudovector; the vehicle is mirror-symmetric). Fixed beam: the
  // offsets, tilts and lateral impulses all matter until the beam is lost.
  const beamride::vehicle::Vehicle v;
  const bf::FlightSetup setup = bf::make_setup(v, linear_map(v));
  std::vector<bf::PulseRecord> a, b;
  bf::FixedController fixed;
  const bf::FlightSummary sa = bf::fly(setup, bf::launch_state(setup, {0, 0.005, 0}, spin_radps), fixed,
                                       {[&](const bf::PulseRecord& r) { a.push_back(r); }, {}});
  const bf::FlightSummary sb = bf::fly(setup, bf::launch_state(setup, {0, -0.005, 0}, -spin_radps), fixed,
                                       {[&](const bf::PulseRecord& r) { b.push_back(r); }, {}});
  ASSERT_EQ(sa.termination, sb.termination);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 10u);
  EXPECT_GT(sa.max_angular_offset_rad, 1e-3);  // the test exercises tilt, not just translation
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Eigen::Vector3d pa = a[k].state.position_m, pb = b[k].state.position_m;
    // Rounding differs between the two mirror images only: 1e-12 m on ~10 m.
    EXPECT_NEAR(pa.x(), pb.x(), 1e-11);
    EXPECT_NEAR(pa.y(), -pb.y(), 1e-12);
    EXPECT_NEAR(pa.z(), pb.z(), 1e-12);
    const Eigen::Vector3d xa = a[k].state.axis_E(), xb = b[k].state.axis_E();
    EXPECT_NEAR(xa.y(), -xb.y(), 1e-12);
    EXPECT_NEAR(xa.z(), xb.z(), 1e-12);
  }
}

TEST(Flight, PaperObjectiveSwitchesToTheLateralDistanceAtThresholdCrossings) {
  bf::ObjectiveOptions o;
  const double deg = std::numbers::pi / 180;
  EXPECT_DOUBLE_EQ(bf::objective_value(o, 0.01, 0.02, 0.5 * deg), 0.5);       // α in degrees
  EXPECT_DOUBLE_EQ(bf::objective_value(o, 0.099, 0.1, 0.5 * deg), 0.1);       // crosses R_Eth,1 = 0.1
  EXPECT_DOUBLE_EQ(bf::objective_value(o, 0.11, 0.1126, 0.5 * deg), 0.1126);  // R_Eth,2 = 0.1125
  EXPECT_DOUBLE_EQ(bf::objective_value(o, 0.1126, 0.11, 0.5 * deg), 0.5);     // inwards: no
  EXPECT_DOUBLE_EQ(bf::objective_value(o, 0.951, 0.96, 0.5 * deg), 0.5);      // beyond R_Eth,69 = 0.95
  EXPECT_DOUBLE_EQ(bf::objective_value(o, 0.949, 0.951, 0.5 * deg), 0.951);
  o.kind = bf::ObjectiveKind::smooth;
  EXPECT_DOUBLE_EQ(bf::objective_value(o, 0.099, 0.1, 0.5 * deg), 0.5 + 1.0);
}

TEST(Flight, Terminations) {
  const beamride::vehicle::Vehicle v;
  bf::TrackingController tracking;
  // No thrust: the vehicle sits on the ground and falls through it at once.
  bf::FlightSetup setup = bf::make_setup(v, uniform_axial_map(0.0));
  bf::FlightSummary s = bf::fly(setup, bf::launch_state(setup, {0, 0, 0}, spin_radps), tracking);
  EXPECT_EQ(s.termination, bf::Termination::ground);
  EXPECT_EQ(s.pulses, 1);
  // Altitude stop.
  setup = bf::make_setup(v, uniform_axial_map(1.42));
  setup.stop.altitude_m = 20.0;
  s = bf::fly(setup, bf::launch_state(setup, {0, 0, 0}, spin_radps), tracking);
  EXPECT_EQ(s.termination, bf::Termination::altitude);
  EXPECT_GE(s.final_state.position_m.x(), 20.0);
  EXPECT_LT(s.final_state.position_m.x(), 21.0);
  // Duration between two pulses ends exactly there.
  setup.stop.altitude_m = 1e9;
  setup.stop.duration_s = 1.0;
  s = bf::fly(setup, bf::launch_state(setup, {0, 0, 0}, spin_radps), tracking);
  EXPECT_EQ(s.termination, bf::Termination::duration);
  EXPECT_DOUBLE_EQ(s.flight_time_s, 1.0);
  EXPECT_EQ(s.pulses, 26);  // t = 0, 1/26, …, 25/26
  // The beam outside the map's offsets: lost at the first pulse.
  setup = bf::make_setup(v, linear_map(v));
  bf::FixedController fixed;
  s = bf::fly(setup, bf::launch_state(setup, {0, 0.05, 0}, spin_radps), fixed);
  EXPECT_EQ(s.termination, bf::Termination::beam_lost);
  EXPECT_EQ(s.pulses, 0);
}

TEST(Flight, GeneticAlgorithmRidesTheBeamLongerThanTheFixedBeam) {
  // The paper's case: 32.5 g, 5-mm initial offset. The fixed beam loses the vehicle within about a
  // second (the offset tips it and the tilted thrust drives it out of the map's ±30 mm); the GA
  // choosing the laser position each pulse keeps it riding for the whole 2-s test flight.
  const beamride::vehicle::Vehicle v;
  bf::FlightSetup setup = bf::make_setup(v, linear_map(v));
  setup.stop.duration_s = 2.0;
  const bd::State start = bf::launch_state(setup, {0, 0.005, 0}, spin_radps);
  bf::FixedController fixed;
  const bf::FlightSummary sf = bf::fly(setup, start, fixed);
  for (std::uint64_t seed : {1u, 2u}) {
    beamride::opt::Rng rng(seed);
    bf::OptimizedController ga(ga_search(rng), 0.03);
    const bf::FlightSummary sg = bf::fly(setup, start, ga);
    EXPECT_EQ(sf.termination, bf::Termination::beam_lost);
    EXPECT_EQ(sg.termination, bf::Termination::duration) << "seed " << seed;
    EXPECT_GT(sg.flight_time_s, sf.flight_time_s) << "seed " << seed;
    EXPECT_GT(sg.pulses, sf.pulses);
    EXPECT_LT(sg.max_angular_offset_rad, sf.max_angular_offset_rad);
    EXPECT_GT(sg.evaluations, 0u);
  }
}

TEST(Flight, ScaledVehicleUsesTheScaledMap) {
  // The map for 32.5 g flown by a 10-kg vehicle: offsets scale with r/r0, so a 5 mm × r/r0 offset
  // reads the same increments and the lateral motion in units of r matches the 32.5-g one at the
  // first pulse.
  const beamride::vehicle::Vehicle ref;
  const bi::DataMap map = linear_map(ref);
  const beamride::vehicle::Vehicle big = beamride::vehicle::scaled_vehicle(ref, 10.0, ref.scaling);
  const bf::FlightSetup small_setup = bf::make_setup(ref, map);
  const bf::FlightSetup big_setup = bf::make_setup(big, map);
  const double k = big.reference_radius_m / ref.reference_radius_m;
  EXPECT_NEAR(big_setup.map.axes.y_m.back(), 0.03 * k, 1e-12);
  EXPECT_NEAR(big_setup.decay.waist_m, 0.072 * k, 1e-12);
  bd::State a = bf::launch_state(small_setup, {0, 0.005, 0}, spin_radps);
  bd::State b = bf::launch_state(big_setup, {0, 0.005 * k, 0}, spin_radps);
  bf::apply_pulse(small_setup, a, {});
  bf::apply_pulse(big_setup, b, {});
  EXPECT_NEAR((a.velocity_b_mps - b.velocity_b_mps).norm(), 0.0, 1e-12);
  EXPECT_NEAR((a.rates_b_radps - b.rates_b_radps).norm(), 0.0, 1e-9);
}

// A vehicle dynamically similar to the map's flies the map stretched by r/r0 and nothing else: the
// flight is, bit for bit, the one on the map whose offsets are multiplied by r/r0 by hand.
TEST(Flight, ExactSimilarityIsTheStretchOfTheOffsets) {
  const beamride::vehicle::Vehicle ref;
  const bi::DataMap map = linear_map(ref);
  const beamride::vehicle::Vehicle big = beamride::vehicle::scaled_vehicle(ref, 1.0, ref.scaling);
  const bf::FlightSetup setup = bf::make_setup(big, map);
  EXPECT_STREQ(bi::to_string(bi::map_similarity(
                   map, {big.mass_kg, big.pulse.energy_J, big.reference_radius_m, big.inertia_kgm2})),
               "exact");
  bf::FlightSetup by_hand = setup;
  by_hand.map = map;
  const double k = big.reference_radius_m / ref.reference_radius_m;
  for (double& y : by_hand.map.axes.y_m) y *= k;
  for (double& z : by_hand.map.axes.z_m) z *= k;
  bf::FixedController c1, c2;
  bd::State s0 = bf::launch_state(setup, {0, 0.004 * k, 0}, spin_radps, 0.01);
  setup.validate();
  const bf::FlightSummary a = bf::fly(setup, s0, c1);
  const bf::FlightSummary b = bf::fly(by_hand, s0, c2);
  EXPECT_GT(a.pulses, 10);
  EXPECT_EQ(a.pulses, b.pulses);
  EXPECT_EQ(a.final_state.position_m, b.final_state.position_m);
  EXPECT_EQ(a.final_state.rates_b_radps, b.final_state.rates_b_radps);
}

// Energy exponent 0 keeps the 32.5-g vehicle's 420 J on 1 kg: the impulse of Eq. 30 is 31 times
// smaller than with exponent 1 (12,923 J), and so is ΔU = k_b E / m: 0.046 m/s a pulse, less than
// the 0.377 m/s gravity takes in a 1/26-s interval, so the vehicle never leaves the ground, while with
// exponent 1 it climbs at the 32.5-g vehicle's rate. Before the map knew its vehicle's energy both
// flights were the same.
TEST(Flight, EnergyExponentChangesTheClimb) {
  const beamride::vehicle::Vehicle ref;
  const bi::DataMap map = linear_map(ref);
  auto climb = [&](double energy_exponent) {
    beamride::vehicle::ScalingExponents e = ref.scaling;
    e.energy = energy_exponent;
    const beamride::vehicle::Vehicle v = beamride::vehicle::scaled_vehicle(ref, 1.0, e);
    bf::FlightSetup setup = bf::make_setup(v, map);
    setup.stop.duration_s = 2.0;
    bf::TrackingController c;
    return bf::fly(setup, bf::launch_state(setup, Eigen::Vector3d::Zero(), spin_radps), c).max_altitude_m;
  };
  const double h0 = climb(0.0), h1 = climb(1.0);
  EXPECT_GT(h1, 1.0);  // about (1.42 − 0.38) m/s × 26 pulses × 2 s / 2 … metres, at least 1
  EXPECT_LT(h0, 0.05 * h1);
}

// The decay of Eqs. 10-11 refers the density to the air the map was computed in: a map of pulses
// fired at 2 km (ρ0 = 1.0066 kg/m³) gives at sea level its increments × (1.2250/1.0066)^(1/2) = 1.103.
TEST(Flight, DecayRefersToTheMapsAir) {
  const beamride::vehicle::Vehicle v;
  bi::DataMap map = uniform_axial_map(1.0);
  const bd::AtmosphereState high = bd::ussa1976(2000.0);
  map.ambient_density_kgm3 = high.density_kgm3;
  map.ambient_pressure_Pa = high.pressure_Pa;
  bf::FlightSetup setup = bf::make_setup(v, map);
  setup.decay.model = bi::DecayModel::paper;
  EXPECT_EQ(setup.decay.density0_kgm3, high.density_kgm3);
  bd::State s = bf::launch_state(setup, Eigen::Vector3d::Zero(), spin_radps);
  const bf::PulseEffect e = bf::apply_pulse(setup, s, {});
  ASSERT_TRUE(e.captured);
  // At h = 0 the beam factor w0/w is 1 exactly; the density factor is the whole decay.
  EXPECT_NEAR(e.decay_factor, std::sqrt(bd::ussa1976(0.0).density_kgm3 / high.density_kgm3), 1e-12);
  EXPECT_GT(e.decay_factor, 1.1);
}

TEST(Flight, CandidatesThatLeaveTheVehicleOnTheGroundArePenalised) {
  // Axial impulse only near the centre of the beam: an aim 30 mm off gives no lift, the vehicle at
  // rest on the ground falls through it before the next pulse, and the candidate costs lost_penalty
  // although its attitude (α = 0) would make Π = 0.
  const beamride::vehicle::Vehicle v;
  const bf::FlightSetup setup = bf::make_setup(v, axial_map_along_y({0.0, 1.42, 0.0}));
  const bd::State start = bf::launch_state(setup, Eigen::Vector3d::Zero(), spin_radps);
  const bf::CandidateOutcome centred = bf::evaluate_candidate(setup, start, 0.0, {0.0, 0.0});
  const bf::CandidateOutcome off = bf::evaluate_candidate(setup, start, 0.0, {0.03, 0.0});
  EXPECT_FALSE(centred.ground);
  EXPECT_NEAR(centred.objective, 0.0, 1e-12);
  EXPECT_TRUE(off.ground);
  EXPECT_EQ(off.objective, setup.objective.lost_penalty);
}

TEST(Flight, ThrustWeightChargesTheLostShareOfTheOnAxisAxialIncrement) {
  // Axial increment 1.42 m/s on the axis, half of it 30 mm off: an aim 15 mm off gives 3/4 of it
  // (linear between nodes) with no lateral or angular increment, so the paper's Π is α = 0 for both
  // aims and only the thrust term separates them: 4 × (1 − 3/4) = 1.
  const beamride::vehicle::Vehicle v;
  bf::FlightSetup setup = bf::make_setup(v, axial_map_along_y({0.71, 1.42, 0.71}));
  const bd::State start = bf::launch_state(setup, Eigen::Vector3d::Zero(), spin_radps);
  EXPECT_NEAR(bf::evaluate_candidate(setup, start, 0.0, {0.015, 0.0}).objective, 0.0, 1e-12);  // paper's Π
  setup.objective.thrust_weight = 4.0;
  EXPECT_NEAR(bf::evaluate_candidate(setup, start, 0.0, {0.0, 0.0}).objective, 0.0, 1e-12);
  EXPECT_NEAR(bf::evaluate_candidate(setup, start, 0.0, {0.015, 0.0}).objective, 1.0, 1e-12);
  EXPECT_NEAR(bf::evaluate_candidate(setup, start, 0.0, {-0.015, 0.0}).objective, 1.0, 1e-12);
  // More than the on-axis increment is not rewarded.
  EXPECT_DOUBLE_EQ(bf::thrust_penalty(setup.objective, 1.6, 1.42), 0.0);
  setup.objective.thrust_weight = -1.0;
  EXPECT_THROW(setup.validate(), std::invalid_argument);
}

// ---- the altitude factor and the wavelength (docs/flight.md#thrust-decay-with-altitude) ----

namespace {

bi::AltitudeTable example_table() {
  bi::AltitudeTable t;
  t.altitude_m = {0.0, 5000.0, 10000.0};
  t.factor = {1.0, 1.02, 0.96};
  return t;
}

}  // namespace

TEST(Decay, ComputedAltitudeFactorReplacesTheDensityRootAndPaperKeepsIt) {
  const beamride::vehicle::Vehicle v;
  bf::FlightSetup paper = bf::make_setup(v, uniform_axial_map(1.4215));
  bf::FlightSetup computed = paper;
  computed.decay.altitude = bi::AltitudeFactor::computed;
  computed.decay.table = example_table();
  const double w0 = v.beam.radius_m, zr = std::numbers::pi * w0 * w0 / v.beam.wavelength_m;
  for (const double h : {0.0, 2500.0, 5000.0, 7500.0, 10000.0}) {
    const double beam = 1.0 / std::sqrt(1.0 + (h / zr) * (h / zr));
    // Linear between the nodes: 1.01 at 2.5 km, 0.99 at 7.5 km.
    const double table = h <= 5000 ? 1.0 + 0.02 * h / 5000 : 1.02 - 0.06 * (h - 5000) / 5000;
    for (const bool is_computed : {false, true}) {
      const bf::FlightSetup& setup = is_computed ? computed : paper;
      bd::State s = bf::launch_state(setup, Eigen::Vector3d(h, 0, 0), spin_radps);
      const bf::PulseEffect e = bf::apply_pulse(setup, s, {});
      ASSERT_TRUE(e.captured);
      const double altitude = is_computed ? table : std::sqrt(bd::ussa1976_density_kgm3(h) / 1.225);
      // Products of a few doubles: round-off.
      EXPECT_NEAR(e.decay_factor, altitude * beam, 1e-14) << h << (is_computed ? " computed" : " paper");
      EXPECT_NEAR(e.applied_body.dU_mps[0], 1.4215 * altitude * beam, 1e-13);
    }
  }
  EXPECT_THROW(bi::decay_factor(computed.decay, 10000.5, 0.4), std::out_of_range);
  // A table that does not start at 0 m or is not increasing is refused by the setup.
  computed.decay.table.altitude_m = {100.0, 5000.0, 10000.0};
  EXPECT_THROW(computed.validate(), std::invalid_argument);
  computed.decay.table.altitude_m = {0.0, 5000.0, 5000.0};
  EXPECT_THROW(computed.validate(), std::invalid_argument);
}

TEST(Decay, FlightEndsAboveTheComputedTable) {
  const beamride::vehicle::Vehicle v;
  bf::FlightSetup setup = bf::make_setup(v, uniform_axial_map(1.4215));
  setup.decay.altitude = bi::AltitudeFactor::computed;
  setup.decay.table = example_table();
  bf::TrackingController tracking;
  const bf::FlightSummary above =
      bf::fly(setup, bf::launch_state(setup, Eigen::Vector3d(10001.0, 0, 0), spin_radps), tracking);
  EXPECT_EQ(above.termination, bf::Termination::altitude_table);
  EXPECT_EQ(above.pulses, 0);
  EXPECT_STREQ(bf::to_string(above.termination), "altitude_table");
}

TEST(Decay, WavelengthSetsTheGaussianSpreadOfTheBeamFactor) {
  // w(z) = w0 sqrt(1 + (z/z_R)²), z_R = π w0²/λ (Siegman 1986): at 1 km w0/w is 0.998 for 1 µm and
  // 0.838 for CO2's 10.6 µm with the paper's w0 = 7.2 cm.
  beamride::vehicle::Vehicle v;
  for (const double lambda : {1.0e-6, 10.6e-6}) {
    v.beam.wavelength_m = lambda;
    const bf::FlightSetup setup = bf::make_setup(v, uniform_axial_map(1.0));
    EXPECT_EQ(setup.decay.wavelength_m, lambda);
    const double zr = std::numbers::pi * 0.072 * 0.072 / lambda;
    for (const double z : {0.0, 500.0, 1000.0, 5000.0}) {
      EXPECT_NEAR(bi::beam_radius_m(0.072, lambda, z), 0.072 * std::sqrt(1.0 + (z / zr) * (z / zr)), 1e-15);
      bi::DecayParameters beam_only = setup.decay;
      beam_only.density0_kgm3 = 1.0;
      EXPECT_NEAR(bi::decay_factor(beam_only, z, 1.0), 1.0 / std::sqrt(1.0 + (z / zr) * (z / zr)), 1e-14);
    }
  }
  EXPECT_NEAR(bi::beam_radius_m(0.072, 10.6e-6, 1000.0) / 0.072, 1.0 / 0.838, 1e-3);
  bf::FlightSetup bad = bf::make_setup(v, uniform_axial_map(1.0));
  for (const double lambda : {0.0, -1e-6, std::numeric_limits<double>::infinity()}) {
    bad.decay.wavelength_m = lambda;
    EXPECT_THROW(bad.validate(), std::invalid_argument) << lambda;
  }
}

TEST(Flight, SpinDecaysBetweenPulsesOnlyWhenAsked) {
  // On the tracking beam for 2 s: off keeps P bit for bit at every pulse; laminar loses spin
  // monotonically, and the pulses (keep_axial_spin) add none back.
  const beamride::vehicle::Vehicle v;
  for (const bool on : {false, true}) {
    bf::FlightSetup setup = bf::make_setup(v, uniform_axial_map(1.4215));
    if (on) setup.model.spin_friction = bd::calibrated_spin_friction(bd::SpinFrictionModel::laminar, 0.0612);
    setup.stop.duration_s = 2.0;
    std::vector<double> p;
    bf::TrackingController tracking;
    const bf::FlightSummary sum =
        bf::fly(setup, bf::launch_state(setup, Eigen::Vector3d::Zero(), spin_radps), tracking,
                {[&](const bf::PulseRecord& r) { p.push_back(r.state.rates_b_radps.x()); }, {}});
    ASSERT_GT(p.size(), 50u);
    for (std::size_t k = 1; k < p.size(); ++k) {
      if (on) {
        EXPECT_LT(p[k], p[k - 1]);
      } else {
        EXPECT_EQ(p[k], spin_radps);
      }
    }
    // 1.72e-3 N m / 4.65e-5 kg m² = 37 rad/s² at the start: about 70 rad/s lost over 2 s.
    if (on) {
      EXPECT_NEAR(sum.final_state.rates_b_radps.x(), spin_radps - 70.0, 10.0);
    }
  }
}

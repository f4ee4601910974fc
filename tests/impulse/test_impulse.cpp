// Impulse data-map: interpolation, outside policy, tilt-aligned frame, mass scaling, thrust decay,
// the `table` builder (core/impulse).
#include <gtest/gtest.h>

#include <array>

#include <cmath>
#include <numbers>
#include <random>

#include "core/dynamics/atmosphere.hpp"
#include "core/impulse/datamap.hpp"
#include "core/impulse/decay.hpp"
#include "core/impulse/incidence.hpp"
#include "core/impulse/map_compare.hpp"
#include "core/impulse/table_builder.hpp"

namespace bi = beamride::impulse;

namespace {

// A map with arbitrary (non-linear) node values on uneven axes.
bi::DataMap random_map(unsigned seed) {
  bi::DataMap m;
  m.axes.y_m = {-0.02, -0.005, 0.0, 0.01, 0.03};
  m.axes.z_m = {-0.01, 0.0, 0.02};
  m.axes.tilt_rad = {0.0, 0.01, 0.05, 0.1};
  m.mass_kg = 0.0325;
  m.energy_J = 420;
  m.reference_radius_m = 0.0612;
  m.inertia_kgm2 = {4.65e-5, 6.03e-5, 6.03e-5};
  m.ambient_density_kgm3 = 1.225;
  m.ambient_pressure_Pa = 101325;
  m.allocate();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (auto& v : m.values)
    for (int k = 0; k < 3; ++k) {
      v.dU_mps[k] = u(rng);
      v.dOmega_radps[k] = u(rng);
    }
  return m;
}

}  // namespace

TEST(DataMap, InterpolationIsExactOnNodes) {
  const bi::DataMap m = random_map(1);
  m.validate();
  for (std::size_t iy = 0; iy < m.ny(); ++iy)
    for (std::size_t iz = 0; iz < m.nz(); ++iz)
      for (std::size_t it = 0; it < m.nt(); ++it) {
        const auto v = bi::interpolate(m, m.axes.y_m[iy], m.axes.z_m[iz], m.axes.tilt_rad[it]);
        ASSERT_TRUE(v);
        for (int k = 0; k < 3; ++k) {
          // Weights are exactly 0 and 1 on nodes: the value must be bit-identical.
          EXPECT_EQ(v->dU_mps[k], m.at(iy, iz, it).dU_mps[k]);
          EXPECT_EQ(v->dOmega_radps[k], m.at(iy, iz, it).dOmega_radps[k]);
        }
      }
}

TEST(DataMap, InterpolationIsLinearAlongEachAxisAndTrilinearInside) {
  const bi::DataMap m = random_map(2);
  // Along y between nodes 1 and 2 at fixed z, tilt nodes: exactly linear.
  const double y0 = m.axes.y_m[1], y1 = m.axes.y_m[2];
  for (double s : {0.1, 0.25, 0.5, 0.9}) {
    const auto v = bi::interpolate(m, y0 + s * (y1 - y0), m.axes.z_m[2], m.axes.tilt_rad[3]);
    ASSERT_TRUE(v);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(v->dU_mps[k], (1 - s) * m.at(1, 2, 3).dU_mps[k] + s * m.at(2, 2, 3).dU_mps[k], 1e-14);
  }
  // Cell centre: the mean of the 8 corners.
  const double yc = 0.5 * (m.axes.y_m[3] + m.axes.y_m[4]), zc = 0.5 * (m.axes.z_m[0] + m.axes.z_m[1]),
               tc = 0.5 * (m.axes.tilt_rad[1] + m.axes.tilt_rad[2]);
  const auto v = bi::interpolate(m, yc, zc, tc);
  ASSERT_TRUE(v);
  for (int k = 0; k < 3; ++k) {
    double mean = 0;
    for (std::size_t a : {3u, 4u})
      for (std::size_t b : {0u, 1u})
        for (std::size_t c : {1u, 2u}) mean += m.at(a, b, c).dOmega_radps[k] / 8.0;
    EXPECT_NEAR(v->dOmega_radps[k], mean, 1e-14);
  }
}

TEST(DataMap, OutsidePolicy) {
  bi::DataMap m = random_map(3);
  EXPECT_FALSE(bi::interpolate(m, 0.031, 0.0, 0.0));  // beam_lost by default
  EXPECT_FALSE(bi::interpolate(m, 0.0, 0.0, 0.2));
  m.outside = bi::Outside::zero;
  auto v = bi::interpolate(m, 0.031, 0.0, 0.0);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->dU_mps[0], 0.0);
  m.outside = bi::Outside::clamp;
  v = bi::interpolate(m, 1.0, 0.0, 0.0);
  const auto edge = bi::interpolate(m, 0.03, 0.0, 0.0);
  ASSERT_TRUE(v && edge);
  EXPECT_EQ(v->dU_mps[1], edge->dU_mps[1]);
  // A single-node axis is "independent of this coordinate".
  bi::DataMap one = random_map(4);
  one.axes.z_m = {0.0};
  one.allocate();
  one.at(2, 0, 1).dU_mps[0] = 7.0;
  v = bi::interpolate(one, 0.0, 0.5, 0.01);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->dU_mps[0], 7.0);
  // Validation catches unsorted axes and wrong value counts.
  bi::DataMap bad = random_map(5);
  bad.axes.y_m[1] = bad.axes.y_m[0];
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = random_map(5);
  bad.values.pop_back();
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(DataMap, MassScalingScalesOffsetsKeepsIncrements) {
  const bi::DataMap m = random_map(6);
  const double r = 0.0612 * std::cbrt(10.0 / 0.0325);
  const double k = r / 0.0612;
  const bi::MapVehicle big{10.0,
                           420 * 10.0 / 0.0325,
                           r,
                           {4.65e-5 * k * k * k * k, 6.03e-5 * std::pow(k, 4), 6.03e-5 * std::pow(k, 4)}};
  EXPECT_EQ(bi::map_similarity(m, big), bi::MapSimilarity::exact);
  const bi::DataMap s = bi::scale_map(m, big);
  EXPECT_DOUBLE_EQ(s.mass_kg, 10.0);
  EXPECT_DOUBLE_EQ(s.reference_radius_m, r);
  // The same point in units of r gives the same increment (dynamical equivalence).
  for (double y : {-0.013, 0.0, 0.021})
    for (double t : {0.0, 0.03, 0.07}) {
      const auto a = bi::interpolate(m, y, 0.004, t);
      const auto b = bi::interpolate(s, y * k, 0.004 * k, t);
      ASSERT_TRUE(a && b);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(a->dU_mps[c], b->dU_mps[c], 1e-13);
        EXPECT_NEAR(a->dOmega_radps[c], b->dOmega_radps[c], 1e-13);
      }
    }
  EXPECT_FALSE(bi::interpolate(s, 0.031 * k, 0.0, 0.0));
  // Exact similarity is the stretch of the offsets and nothing else: the node values are the map's
  // bit for bit, the axes its own times r/r0 (what scale_map did before it knew energy and inertia).
  ASSERT_EQ(s.values.size(), m.values.size());
  for (std::size_t i = 0; i < m.values.size(); ++i) {
    EXPECT_EQ(s.values[i].dU_mps, m.values[i].dU_mps);
    EXPECT_EQ(s.values[i].dOmega_radps, m.values[i].dOmega_radps);
  }
  for (std::size_t i = 0; i < m.ny(); ++i) EXPECT_EQ(s.axes.y_m[i], m.axes.y_m[i] * k);
  EXPECT_EQ(s.axes.tilt_rad, m.axes.tilt_rad);
  // The map's own vehicle flies the map as it is.
  const bi::MapVehicle own{m.mass_kg, m.energy_J, m.reference_radius_m, m.inertia_kgm2};
  EXPECT_EQ(bi::map_similarity(m, own), bi::MapSimilarity::same);
  EXPECT_EQ(bi::scale_map(m, own).axes.y_m, m.axes.y_m);
}

// Outside the similarity the paper's laws carry the increments: impulse ∝ E (Eq. 30), angular
// impulse ∝ E r, ΔU = impulse / m, ΔΩ = angular impulse / I axis by axis. The factors are exact
// products of the ratios, so the comparisons are to round-off (1e-14 of the value).
TEST(DataMap, ExtrapolationFollowsImpulseLaws) {
  const bi::DataMap m = random_map(7);
  auto expect_scaled = [&](const bi::DataMap& s, double du, const std::array<double, 3>& dw, double k) {
    for (double y : {-0.011, 0.0, 0.017})
      for (double t : {0.0, 0.04}) {
        const auto a = bi::interpolate(m, y, 0.003, t);
        const auto b = bi::interpolate(s, y * k, 0.003 * k, t);
        ASSERT_TRUE(a && b);
        for (int c = 0; c < 3; ++c) {
          EXPECT_NEAR(b->dU_mps[c], du * a->dU_mps[c], 1e-14 * (1 + std::abs(a->dU_mps[c])));
          EXPECT_NEAR(b->dOmega_radps[c], dw[c] * a->dOmega_radps[c],
                      1e-14 * (1 + std::abs(a->dOmega_radps[c])));
        }
      }
  };
  // A 50-g vehicle file with the 32.5-g vehicle's radius, energy and moments: the same impulse on
  // more mass, ΔU × 32.5/50; the same angular impulse on the same moments, ΔΩ unchanged.
  const bi::MapVehicle heavy{0.05, 420, 0.0612, m.inertia_kgm2};
  EXPECT_EQ(bi::map_similarity(m, heavy), bi::MapSimilarity::extrapolated);
  expect_scaled(bi::scale_map(m, heavy), 0.0325 / 0.05, {1, 1, 1}, 1.0);
  // 1 kg with energy exponent 0 (420 J) against 1 (12,923 J): ΔU falls by m0/m.
  const double k = 1.0 / 0.0325, a = std::cbrt(k);
  const std::array<double, 3> i1{4.65e-5 * std::pow(k, 4.0 / 3), 6.03e-5 * std::pow(k, 4.0 / 3),
                                 6.03e-5 * std::pow(k, 4.0 / 3)};
  const bi::MapVehicle eps0{1.0, 420, 0.0612 * a, i1};
  expect_scaled(bi::scale_map(m, eps0), 1 / k,
                {a / std::pow(k, 4.0 / 3), a / std::pow(k, 4.0 / 3), a / std::pow(k, 4.0 / 3)}, a);
  EXPECT_EQ(bi::map_similarity(m, {1.0, 420 * k, 0.0612 * a, i1}), bi::MapSimilarity::exact);
  // Moments by another law (xi = 5/3, a solid body of constant density): ΔΩ × k^(4/3 - 5/3).
  const std::array<double, 3> i53{4.65e-5 * std::pow(k, 5.0 / 3), 6.03e-5 * std::pow(k, 5.0 / 3),
                                  6.03e-5 * std::pow(k, 5.0 / 3)};
  const double w = std::pow(k, -1.0 / 3);
  expect_scaled(bi::scale_map(m, {1.0, 420 * k, 0.0612 * a, i53}), 1.0, {w, w, w}, a);
  // Axis by axis: only the roll moment changed, only ΔP scales.
  std::array<double, 3> roll = m.inertia_kgm2;
  roll[0] *= 2;
  expect_scaled(bi::scale_map(m, {m.mass_kg, m.energy_J, m.reference_radius_m, roll}), 1.0, {0.5, 1, 1}, 1.0);
  EXPECT_THROW(bi::scale_map(m, {1.0, 420, 0.0612, {0, 1, 1}}), std::invalid_argument);
}

// A map of the coupled pulse (builder "cfd") turned the body during each pulse: the scaled vehicle's
// pulse is the map's only under I ∝ m r² (ξ = 5/3), where ΔΩ falls as r0/r; the paper's ξ = 4/3 keeps
// the map's ΔΩ by the impulse laws but is not similar (the walls move faster), so it is extrapolated.
// Before, the paper's law was called exact for every map and ξ = 5/3 extrapolated.
TEST(DataMap, ACoupledPulseMapIsSimilarOnlyUnderGeometricInertia) {
  bi::DataMap m = random_map(9);
  m.builder = "cfd";
  const double k = 10.0 / 0.0325, a = std::cbrt(k);
  auto vehicle = [&](double xi) {
    return bi::MapVehicle{10.0,
                          420 * k,
                          0.0612 * a,
                          {4.65e-5 * std::pow(k, xi), 6.03e-5 * std::pow(k, xi), 6.03e-5 * std::pow(k, xi)}};
  };
  EXPECT_EQ(bi::map_similarity(m, vehicle(4.0 / 3)), bi::MapSimilarity::extrapolated);
  EXPECT_EQ(bi::map_similarity(m, vehicle(5.0 / 3)), bi::MapSimilarity::exact);
  const bi::DataMap paper = bi::scale_map(m, vehicle(4.0 / 3)),
                    geometric = bi::scale_map(m, vehicle(5.0 / 3));
  for (std::size_t i = 0; i < m.values.size(); ++i) {
    EXPECT_EQ(paper.values[i].dU_mps, m.values[i].dU_mps);  // impulse laws: factors of 1, bit for bit
    EXPECT_EQ(paper.values[i].dOmega_radps, m.values[i].dOmega_radps);
    EXPECT_EQ(geometric.values[i].dU_mps, m.values[i].dU_mps);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(geometric.values[i].dOmega_radps[c], m.values[i].dOmega_radps[c] / a,
                  1e-14 * (1 + std::abs(m.values[i].dOmega_radps[c])));
  }
  m.builder = "table";  // a body held still during its pulses: the impulse laws hold for any moments
  EXPECT_EQ(bi::map_similarity(m, vehicle(4.0 / 3)), bi::MapSimilarity::exact);
  EXPECT_EQ(bi::map_similarity(m, vehicle(5.0 / 3)), bi::MapSimilarity::exact);
}

TEST(DataMap, CrossedEdgeNamesTheBound) {
  const bi::DataMap m = random_map(8);  // y -0.02 … 0.03, z -0.01 … 0.02, tilt 0 … 0.1
  EXPECT_FALSE(bi::crossed_edge(m, 0.0, 0.0, 0.05));
  const auto y = bi::crossed_edge(m, 0.031, 0.0, 0.05);
  ASSERT_TRUE(y);
  EXPECT_EQ(y->axis, "y_m");
  EXPECT_TRUE(y->upper);
  EXPECT_EQ(y->bound, 0.03);
  EXPECT_EQ(y->value, 0.031);
  EXPECT_EQ(y->describe(), "y_m > 0.03");
  const auto z = bi::crossed_edge(m, 0.0, -0.02, 0.05);
  ASSERT_TRUE(z);
  EXPECT_EQ(z->describe(), "z_m < -0.01");
  const auto t = bi::crossed_edge(m, 0.0, 0.0, 0.2);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->axis, "tilt_rad");
  EXPECT_EQ(t->bound, 0.1);
}

TEST(Incidence, TiltAlignedFrameRoundTripAndSymmetry) {
  // Beam tilted 3° in a direction at roll 40° from body y, offset (4, -2) mm in body axes.
  const double tilt = 3.0 * std::numbers::pi / 180, roll = 40.0 * std::numbers::pi / 180;
  const bi::Vec3 d{std::cos(tilt), std::sin(tilt) * std::cos(roll), std::sin(tilt) * std::sin(roll)};
  const bi::Incidence inc = bi::incidence_from_body(d, 0.004, -0.002);
  EXPECT_NEAR(inc.tilt_rad, tilt, 1e-15);
  EXPECT_NEAR(inc.roll_rad, roll, 1e-15);
  // The offset keeps its length, and rotating it back gives the body offset.
  EXPECT_NEAR(std::hypot(inc.y_m, inc.z_m), std::hypot(0.004, -0.002), 1e-17);
  const bi::Increment back = bi::to_body({{0, inc.y_m, inc.z_m}, {0, 0, 0}}, inc.roll_rad);
  EXPECT_NEAR(back.dU_mps[1], 0.004, 1e-17);
  EXPECT_NEAR(back.dU_mps[2], -0.002, 1e-17);
  const bi::Increment x{{1, 2, 3}, {4, 5, 6}};
  const bi::Increment y = bi::to_tilt_aligned(bi::to_body(x, 0.7), 0.7);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(y.dOmega_radps[k], x.dOmega_radps[k], 1e-15);
  // Zero tilt: identity frame.
  const bi::Incidence straight = bi::incidence_from_body({1, 0, 0}, 0.003, 0.001);
  EXPECT_EQ(straight.roll_rad, 0.0);
  EXPECT_EQ(straight.y_m, 0.003);
  EXPECT_EQ(straight.z_m, 0.001);
}

TEST(TableBuilder, ReproducesTheLinearModelAndItsMirrorSymmetry) {
  const beamride::vehicle::Vehicle v;
  const bi::LinearImpulseModel c;
  const bi::DataMap m = bi::build_table_map(c, v, bi::linear_model_axes(c));
  EXPECT_EQ(m.builder, "table");
  EXPECT_EQ(m.ny(), 13u);
  // Axial increment k_b E / m = 1.1e-4 · 420 / 0.0325 = 1.4215 m/s
  // (docs/models.md#the-reference-vehicle: 1.42).
  const auto centre = bi::interpolate(m, 0, 0, 0);
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->dU_mps[0], 1.1e-4 * 420 / 0.0325, 1e-12);
  // Linear model, trilinear map: exact (to rounding) between nodes too.
  for (double y : {-0.0271, -0.0043, 0.0117})
    for (double z : {-0.011, 0.0029})
      for (double t : {0.0, 0.0123, 0.08}) {
        const auto a = bi::interpolate(m, y, z, t);
        const bi::Increment b = bi::linear_increment(c, v, y, z, t);
        ASSERT_TRUE(a);
        for (int k = 0; k < 3; ++k) {
          EXPECT_NEAR(a->dU_mps[k], b.dU_mps[k], 1e-12);
          EXPECT_NEAR(a->dOmega_radps[k], b.dOmega_radps[k], 1e-12);
        }
        // y → −y mirror: ΔV and ΔR change sign, ΔU and ΔW unchanged (at zero tilt ΔQ too).
        const auto mirrored = bi::interpolate(m, -y, z, t);
        ASSERT_TRUE(mirrored);
        EXPECT_NEAR(mirrored->dU_mps[0], a->dU_mps[0], 1e-12);
        EXPECT_NEAR(mirrored->dU_mps[2], a->dU_mps[2], 1e-12);
        if (t == 0.0) {
          EXPECT_NEAR(mirrored->dU_mps[1], -a->dU_mps[1], 1e-12);
          EXPECT_NEAR(mirrored->dOmega_radps[2], -a->dOmega_radps[2], 1e-12);
        }
      }
}

TEST(Decay, MatchesEquations10And11) {
  bi::DecayParameters p;  // paper: w0 = 7.2 cm, λ = 1 µm, ρ0 = 1.225
  // Independent evaluation of (ρ/ρ0)^{1/2} w0/w with z_R = π w0²/λ = 16.286 km.
  const double zr = std::numbers::pi * 0.072 * 0.072 / 1e-6;
  EXPECT_NEAR(bi::rayleigh_range_m(0.072, 1e-6), 16286.0, 1.0);
  for (double h : {0.0, 71.0, 1000.0, 5000.0, 10000.0, 30000.0}) {
    const double rho = beamride::dynamics::ussa1976_density_kgm3(h);
    const double expected = std::sqrt(rho / 1.225) / std::sqrt(1.0 + (h / zr) * (h / zr));
    EXPECT_NEAR(bi::decay_factor(p, h, rho), expected, 1e-15) << h;
  }
  // docs/models.md#beam-optics-and-thrust-decay values of w/w0 (1 µm): 1.0019 at 1 km, 1.17 at 10 km; of
  // sqrt(ρ/ρ0): 0.953 at 1 km.
  EXPECT_NEAR(bi::beam_radius_m(0.072, 1e-6, 1000) / 0.072, 1.0019, 1e-4);
  EXPECT_NEAR(bi::beam_radius_m(0.072, 1e-6, 10000) / 0.072, 1.17, 5e-3);
  EXPECT_NEAR(bi::decay_factor(p, 1000, beamride::dynamics::ussa1976_density_kgm3(1000)), 0.953 / 1.0019,
              1e-3);
  EXPECT_DOUBLE_EQ(bi::decay_factor(p, 0.0, 1.225), 1.0);
  // Exact capture: f = 1 − exp(−2a²/w²); 0.762 at w0 for a = 6.1 cm
  // (docs/models.md#beam-optics-and-thrust-decay), and f(2w0)/f(w0) = 0.396.
  EXPECT_NEAR(bi::capture_fraction(0.072, 0.061), 0.762, 1e-3);
  EXPECT_NEAR(bi::capture_fraction(0.144, 0.061) / bi::capture_fraction(0.072, 0.061), 0.396, 1e-3);
  p.model = bi::DecayModel::exact_capture;
  p.catch_radius_m = 0.061;
  // w = 2 w0 at h = sqrt(3) z_R.
  EXPECT_NEAR(bi::decay_factor(p, std::sqrt(3.0) * zr, 1.225), std::sqrt(0.396), 2e-3);
  p.model = bi::DecayModel::none;
  EXPECT_EQ(bi::decay_factor(p, 5000, 0.5), 1.0);
}

// ny * nz * nt wrapped around std::size_t (2^21 x 2^21 x 2^22 = 2^64 -> 0): DataMap::allocate made a
// small array and the builders wrote past it. The count is checked, overflow included.
TEST(DataMap, NodeCountIsCheckedAgainstTheCap) {
  const auto axes = [](std::size_t ny, std::size_t nz, std::size_t nt) {
    bi::Axes a;
    a.y_m.resize(ny);
    a.z_m.resize(nz);
    a.tilt_rad.resize(nt);
    return a;
  };
  EXPECT_EQ(bi::node_count(axes(25, 25, 6)), 3750u);
  EXPECT_EQ(bi::node_count(axes(1, 1, bi::kMaxNodes)), bi::kMaxNodes);
  EXPECT_THROW(bi::node_count(axes(1, 2, bi::kMaxNodes)), std::invalid_argument);
  EXPECT_THROW(bi::node_count(axes(std::size_t{1} << 21, std::size_t{1} << 21, std::size_t{1} << 22)),
               std::invalid_argument);
  bi::DataMap m;
  m.axes = axes(1001, 1000, 1);
  EXPECT_THROW(m.allocate(), std::invalid_argument);
  EXPECT_TRUE(m.values.empty());
  // The table builder refuses such axes from a vehicle file's node counts before allocating them.
  bi::LinearImpulseModel model;
  model.offset_nodes = std::size_t{1} << 40;
  EXPECT_THROW(bi::linear_model_axes(model), std::invalid_argument);
}

// Two maps whose end nodes differ by the last bit (a builder's arithmetic writes -0.02 as
// -0.020000000000000004): the node is one point of the comparison, where both maps have values,
// not a point where the map with the rounder end node has lost the beam.
TEST(MapCompare, NodesThatDifferByRoundingAreOnePointWithBothValues) {
  const bi::DataMap a = random_map(7);
  bi::DataMap b = random_map(8);
  b.axes.y_m.front() = -0.020000000000000004;
  ASSERT_NE(b.axes.y_m.front(), a.axes.y_m.front());
  const bi::SliceComparison s = bi::compare_slice(a, b, 0.0, 0.0);
  ASSERT_EQ(s.y_m.size(), a.axes.y_m.size());  // the same five y nodes
  EXPECT_EQ(s.common, a.axes.y_m.size());      // every one with both maps' values
  ASSERT_TRUE(s.a.front() && s.b.front());
  EXPECT_EQ(s.a.front()->dU_mps[0], bi::interpolate(a, -0.02, 0.0, 0.0)->dU_mps[0]);
  EXPECT_EQ(s.b.front()->dU_mps[0], bi::interpolate(b, b.axes.y_m.front(), 0.0, 0.0)->dU_mps[0]);
}

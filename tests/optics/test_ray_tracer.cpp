// Ray tracing and energy deposition (core/optics).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/optics/intersect.hpp"
#include "core/optics/ray_tracer.hpp"

using namespace beamride;
using optics::BeamPlacement;
using optics::BeamSpec;
using vehicle::LightcraftGeometry;

namespace {

BeamSpec uniform_beam() {
  return BeamSpec{vehicle::BeamProfile::uniform, 0.072, 1e-6, 420.0};
}
BeamSpec gaussian_beam() {
  return BeamSpec{vehicle::BeamProfile::gaussian, 0.072, 1e-6, 420.0};
}

double max_cell(const optics::DepositionGrid& g) {
  return *std::max_element(g.energy_J.begin(), g.energy_J.end());
}

}  // namespace

TEST(Polynomial, RootsOfAQuarticInAnInterval) {
  // (t - 1)(t - 2)(t + 3)(t - 0.5) = t⁴ - 0.5 t³ - 7 t² + 9.5 t - 3
  const double c[5] = {-3.0, 9.5, -7.0, -0.5, 1.0};
  double r[4];
  ASSERT_EQ(optics::polynomial_roots_in(c, 4, -10, 10, r), 4);
  EXPECT_NEAR(r[0], -3.0, 1e-13);
  EXPECT_NEAR(r[1], 0.5, 1e-13);
  EXPECT_NEAR(r[2], 1.0, 1e-13);
  EXPECT_NEAR(r[3], 2.0, 1e-13);
  ASSERT_EQ(optics::polynomial_roots_in(c, 4, 0.7, 1.5, r), 1);
  EXPECT_NEAR(r[0], 1.0, 1e-14);
  const double none[3] = {1.0, 0.0, 1.0};  // t² + 1
  EXPECT_EQ(optics::polynomial_roots_in(none, 2, -5, 5, r), 0);
}

TEST(Intersect, AxialRayHitsTheMirrorAndReflectsThroughTheRing) {
  const LightcraftGeometry g;
  for (double r : {0.004, 0.02, 0.035, 0.05}) {
    for (double phi : {0.3, 2.5}) {
      const Eigen::Vector3d o(-0.2, r * std::cos(phi), r * std::sin(phi)), d(1, 0, 0);
      const auto h = optics::first_hit(g, o, d, 0.0, 1.0);
      ASSERT_TRUE(h.has_value());
      EXPECT_EQ(h->part, vehicle::SurfacePart::mirror);
      EXPECT_NEAR(g.station(h->point.x()), g.mirror_station(r), 1e-15);
      const Eigen::Vector3d d2 = optics::reflect(d, h->normal);
      const Eigen::Vector3d ring(g.body_x(0.0), g.focal_ring_radius_m * std::cos(phi),
                                 g.focal_ring_radius_m * std::sin(phi));
      // Distance from the ring point to the reflected line: round-off only (focal property).
      EXPECT_LT((ring - h->point).cross(d2).norm(), 1e-15);
    }
  }
}

TEST(Intersect, ObliqueRaysFindTheNearestSurface) {
  const LightcraftGeometry g;
  // Horizontal ray through the shroud at the ring plane: hits the outer wall first.
  auto h =
      optics::first_hit(g, Eigen::Vector3d(g.body_x(0.0), 0.2, 0.0), Eigen::Vector3d(0, -1, 0), 0.0, 1.0);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->part, vehicle::SurfacePart::shroud_outer);
  EXPECT_NEAR(h->point.y(), g.shroud_outer_radius_m, 1e-15);
  // From the focal ring inwards: the shroud is behind, the spike ahead at r = r_f - 2f.
  h = optics::first_hit(g, Eigen::Vector3d(g.body_x(0.0), g.focal_ring_radius_m, 0),
                        Eigen::Vector3d(0, -1, 0), 0.0, 1.0);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->part, vehicle::SurfacePart::mirror);
  EXPECT_NEAR(h->point.y(), g.focal_ring_radius_m - 2 * g.focal_length_m, 1e-14);
  // Down onto the nose.
  h = optics::first_hit(g, Eigen::Vector3d(0.5, 0.0, 0.0), Eigen::Vector3d(-1, 0, 0), 0.0, 1.0);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->part, vehicle::SurfacePart::forebody);
  // The apex is a double root of the cone's quadratic: sqrt(machine epsilon) relative accuracy.
  EXPECT_NEAR(h->point.x(), g.body_x(g.nose_station_m), 1e-8);
  // Up the shroud's aft face.
  h = optics::first_hit(g, Eigen::Vector3d(-0.3, 0.0, 0.06), Eigen::Vector3d(1, 0, 0), 0.0, 1.0);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->part, vehicle::SurfacePart::shroud_aft);
  // Every hit lies on the analytic surface.
  for (int i = 0; i < 200; ++i) {
    const double a = 0.1 * i, b = 0.37 * i;
    const Eigen::Vector3d o(-0.15, 0.05 * std::cos(a), 0.05 * std::sin(a));
    const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.6 * std::cos(b), 0.6 * std::sin(b)).normalized();
    const auto hit = optics::first_hit(g, o, d, 0.0, 1.0);
    if (hit) {
      EXPECT_LT(std::abs(vehicle::signed_distance(g, hit->point)), 1e-13) << i;
    }
  }
}

TEST(RayTracer, OnAxisEveryCapturedRayPassesThroughTheFocalRing) {
  const LightcraftGeometry g;
  optics::TraceOptions opt;
  opt.record_paths = true;
  const auto res = optics::trace(g, uniform_beam(), {}, opt);
  ASSERT_EQ(res.rays, opt.pattern.ray_count());
  int captured = 0;
  for (const auto& p : res.paths) {
    if (p.fate != optics::RayFate::absorbed) continue;
    ++captured;
    ASSERT_EQ(p.points.size(), 3u);  // start, mirror, grid exit
    const Eigen::Vector3d a = p.points[1], d = (p.points[2] - p.points[1]).normalized();
    const double phi = std::atan2(a.z(), a.y());
    const Eigen::Vector3d ring(g.body_x(0.0), g.focal_ring_radius_m * std::cos(phi),
                               g.focal_ring_radius_m * std::sin(phi));
    // The intersections are analytic, so the miss distance is round-off (metres, 1e-14 ~ 100 ulp).
    EXPECT_LT((ring - a).cross(d).norm(), 1e-14);
  }
  EXPECT_EQ(captured, res.rays_captured);
  // The densest cell is the one holding the ring: within half a cell (the grid, not the ray count,
  // limits where the source can be placed).
  const auto& grid = res.deposition;
  const double r = std::hypot(res.source.position.y(), res.source.position.z());
  EXPECT_LE(std::abs(r - g.focal_ring_radius_m), 0.5 * grid.dr() + 1e-12);
  EXPECT_LE(std::abs(res.source.position.x() - g.body_x(0.0)), 0.5 * grid.dx() + 1e-12);
  ASSERT_EQ(res.ring_sources.size(), static_cast<std::size_t>(grid.nphi));
  for (const auto& s : res.ring_sources) {
    EXPECT_LE(std::abs(std::hypot(s.position.y(), s.position.z()) - g.focal_ring_radius_m),
              0.5 * grid.dr() + 1e-12);
    EXPECT_LE(std::abs(s.position.x() - g.body_x(0.0)), 0.5 * grid.dx() + 1e-12);
  }
}

TEST(RayTracer, OnAxisDepositionIsAxisymmetricToRoundOff) {
  const LightcraftGeometry g;
  for (const auto& beam : {uniform_beam(), gaussian_beam()}) {
    const auto res = optics::trace(g, beam, {});
    const auto& grid = res.deposition;
    const double scale = max_cell(grid);
    ASSERT_GT(scale, 0);
    double worst = 0;
    for (int ix = 0; ix < grid.nx; ++ix)
      for (int ir = 0; ir < grid.nr; ++ir) {
        const double e0 = grid.energy_J[grid.index(ir, 0, ix)];
        for (int j = 1; j < grid.nphi; ++j)
          worst = std::max(worst, std::abs(grid.energy_J[grid.index(ir, j, ix)] - e0));
      }
    // Each azimuth bin sees the same rays rotated by a multiple of 2π/64: the cells agree up to the
    // rounding of the rotated coordinates (~1e-16 relative per operation, a few hundred operations).
    EXPECT_LT(worst, 1e-12 * scale);
    for (double e : res.ring_energy_J) EXPECT_NEAR(e, res.deposited_J / grid.nphi, 1e-12 * res.deposited_J);
  }
}

TEST(RayTracer, CapturedFractionIsTheGeometricAreaRatio) {
  const LightcraftGeometry g;
  optics::TraceOptions opt;
  // On axis the rays under the 7.2-cm beam carry equal energy and sit at their ring's mid-area
  // radius, so the ring straddling the mirror rim is counted in or out whole: the error is at most
  // half a ring's share of the aperture's energy, < 0.5/rings of the beam.
  const double tol = 0.5 / opt.pattern.rings + 1e-12;
  const double rf = g.focal_ring_radius_m;
  EXPECT_NEAR(optics::trace(g, uniform_beam(), {}, opt).captured_fraction(), std::pow(rf / 0.072, 2), tol);
  // Gaussian: ray energies follow the profile (midpoint rule per ring); the rim ring's share is
  // again the bound.
  EXPECT_NEAR(optics::trace(g, gaussian_beam(), {}, opt).captured_fraction(),
              1 - std::exp(-2 * rf * rf / (0.072 * 0.072)), tol);
  // A beam narrower than the mirror is captured whole.
  BeamSpec narrow = uniform_beam();
  narrow.radius_m = 0.04;
  EXPECT_NEAR(optics::trace(g, narrow, {}, opt).captured_fraction(), 1.0, 1e-12);
  // A beam offset beyond the vehicle is missed whole.
  const auto off = optics::trace(g, uniform_beam(), {0.2, 0.0, 0.0}, opt);
  EXPECT_EQ(off.captured_fraction(), 0.0);
  EXPECT_NEAR(off.missed_J, 420.0, 1e-12);
  // More rings, closer.
  opt.pattern.rings = 400;
  EXPECT_NEAR(optics::trace(g, uniform_beam(), {}, opt).captured_fraction(), std::pow(rf / 0.072, 2),
              0.5 / 400 + 1e-12);
}

TEST(RayTracer, EnergyIsConserved) {
  const LightcraftGeometry g;
  for (const BeamPlacement& p : {BeamPlacement{}, BeamPlacement{0.02, -0.01, 0.0},
                                 BeamPlacement{0.01, 0.005, 0.1}, BeamPlacement{-0.03, 0.0, 0.3}}) {
    for (const auto& beam : {uniform_beam(), gaussian_beam()}) {
      const auto res = optics::trace(g, beam, p);
      EXPECT_NEAR(res.beam_energy_J, 420.0, 1e-10);
      // Grid sum (accumulated cell by cell) + every loss channel = beam energy.
      EXPECT_NEAR(res.deposition.total_energy() + res.lost_J(), 420.0, 1e-10);
      EXPECT_NEAR(res.deposition.total_energy(), 0.6 * res.captured_J(), 1e-10);
    }
  }
}

TEST(RayTracer, LateralOffsetMovesTheEnergyToTheBeamSide) {
  const LightcraftGeometry g;
  // Gaussian beam 1 cm towards +y: the +y half of the mirror is brighter, and each ray is focused
  // into its own meridian, so the densest point moves to azimuth 0 (+y).
  auto res = optics::trace(g, gaussian_beam(), {0.01, 0.0, 0.0});
  EXPECT_GT(res.source.position.y(), 0.9 * g.focal_ring_radius_m);
  const double dphi = res.deposition.dphi();
  EXPECT_TRUE(res.source.azimuth_rad < dphi || res.source.azimuth_rad > 2 * std::numbers::pi - dphi);
  // Uniform beam: the 7.2-cm disc covers the 5.3-cm mirror until the offset exceeds 1.9 cm; at 3 cm
  // the -y rim is dark and the ring's energy centroid lies on +y.
  res = optics::trace(g, uniform_beam(), {0.03, 0.0, 0.0});
  double cy = 0, cz = 0;
  for (int j = 0; j < res.deposition.nphi; ++j) {
    const double phi = (j + 0.5) * dphi;
    cy += res.ring_energy_J[j] * std::cos(phi);
    cz += res.ring_energy_J[j] * std::sin(phi);
  }
  EXPECT_GT(cy, 0.05 * res.deposited_J);
  EXPECT_NEAR(cz, 0.0, 1e-12 * res.deposited_J);
  // Below 1.9 cm nothing changes for the uniform beam.
  // (The rays sample the vehicle, not the beam, so this holds to round-off.)
  EXPECT_NEAR(optics::trace(g, uniform_beam(), {0.015, 0.0, 0.0}).deposited_J,
              optics::trace(g, uniform_beam(), {}).deposited_J, 1e-11);
}

TEST(RayTracer, MirrorSymmetry) {
  const LightcraftGeometry g;
  // y -> -y (zero tilt): azimuth bin j maps to nphi/2 - 1 - j.
  const auto a = optics::trace(g, gaussian_beam(), {0.012, 0.007, 0.0});
  const auto b = optics::trace(g, gaussian_beam(), {-0.012, 0.007, 0.0});
  // z -> -z (any tilt in the x–y plane): bin j maps to nphi - 1 - j.
  const auto c = optics::trace(g, uniform_beam(), {0.01, 0.02, 0.15});
  const auto d = optics::trace(g, uniform_beam(), {0.01, -0.02, 0.15});
  const auto& ga = a.deposition;
  const double sa = max_cell(ga), sc = max_cell(c.deposition);
  for (int ix = 0; ix < ga.nx; ++ix)
    for (int j = 0; j < ga.nphi; ++j)
      for (int ir = 0; ir < ga.nr; ++ir) {
        EXPECT_NEAR(ga.energy_J[ga.index(ir, j, ix)],
                    b.deposition.energy_J[ga.index(ir, (ga.nphi + ga.nphi / 2 - 1 - j) % ga.nphi, ix)],
                    1e-11 * sa);
        EXPECT_NEAR(c.deposition.energy_J[ga.index(ir, j, ix)],
                    d.deposition.energy_J[ga.index(ir, ga.nphi - 1 - j, ix)], 1e-11 * sc);
      }
  EXPECT_NEAR(a.captured_fraction(), b.captured_fraction(), 1e-14);
  EXPECT_NEAR(c.captured_fraction(), d.captured_fraction(), 1e-14);
}

TEST(RayTracer, SameInputsSameResult) {
  const LightcraftGeometry g;
  const auto a = optics::trace(g, uniform_beam(), {0.01, 0.02, 0.1});
  const auto b = optics::trace(g, uniform_beam(), {0.01, 0.02, 0.1});
  EXPECT_EQ(a.deposition.energy_J, b.deposition.energy_J);
  EXPECT_EQ(a.source.position, b.source.position);
}

TEST(RayTracer, ScalingTheVehicleScalesTheDeposition) {
  const LightcraftGeometry g;
  const double k = std::cbrt(1.0 / 0.0325);  // 1-kg vehicle
  BeamSpec big = gaussian_beam();
  big.radius_m *= k;
  const BeamPlacement p0{0.01, 0.004, 0.05}, p1{0.01 * k, 0.004 * k, 0.05};
  const auto a = optics::trace(g, gaussian_beam(), p0);
  const auto b = optics::trace(g.scaled(k), big, p1);
  EXPECT_NEAR(b.deposition.r_min_m, k * a.deposition.r_min_m, 1e-15);
  EXPECT_NEAR(b.deposition.r_max_m, k * a.deposition.r_max_m, 1e-15);
  EXPECT_NEAR(b.deposition.x_min_m, k * a.deposition.x_min_m, 1e-15);
  EXPECT_NEAR(b.deposition.x_max_m, k * a.deposition.x_max_m, 1e-15);
  EXPECT_NEAR(b.captured_fraction(), a.captured_fraction(), 1e-12);
  EXPECT_LT((b.source.position - k * a.source.position).norm(), 1e-12 * k);
  ASSERT_EQ(a.ring_energy_J.size(), b.ring_energy_J.size());
  for (std::size_t j = 0; j < a.ring_energy_J.size(); ++j)
    EXPECT_NEAR(b.ring_energy_J[j], a.ring_energy_J[j], 1e-9);
}

TEST(RayTracer, RejectsBadInput) {
  const LightcraftGeometry g;
  EXPECT_THROW(optics::trace(g, uniform_beam(), {0, 0, -0.1}), std::invalid_argument);
  optics::TraceOptions opt;
  opt.pattern.azimuths = 63;
  EXPECT_THROW(optics::trace(g, uniform_beam(), {}, opt), std::invalid_argument);
  BeamSpec b = uniform_beam();
  b.energy_J = 0;
  EXPECT_THROW(optics::trace(g, b, {}), std::invalid_argument);
}

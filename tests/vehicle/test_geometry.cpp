// Lightcraft geometry: signed distance, triangulation, scaling (core/vehicle/geometry.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/vehicle/geometry.hpp"

using beamride::vehicle::LightcraftGeometry;
using beamride::vehicle::SurfacePart;

namespace {

double mesh_volume(const beamride::vehicle::SurfaceMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  return v;
}

}  // namespace

TEST(Geometry, DefaultsMatchPhysicsNotes) {
  const LightcraftGeometry g;
  EXPECT_NO_THROW(g.validate());
  // Aft spike length l = r_f²/(4f) - f = 6.02 cm below the focal-ring plane
  // (docs/models.md#the-reference-vehicle).
  EXPECT_NEAR(-g.spike_tip_station_m(), 0.060225, 1e-15);
  EXPECT_DOUBLE_EQ(g.mirror_station(g.focal_ring_radius_m), g.focal_length_m);
  EXPECT_NEAR(g.mirror_radius(g.mirror_station(0.02)), 0.02, 1e-15);
  EXPECT_DOUBLE_EQ(g.body_x(g.cg_station_m), 0.0);
}

TEST(Geometry, RejectsInconsistentParameters) {
  LightcraftGeometry g;
  g.shroud_inner_radius_m = 0.05;  // inside the focal ring
  EXPECT_THROW(g.validate(), std::invalid_argument);
  g = {};
  g.focal_length_m = -1;
  EXPECT_THROW(g.validate(), std::invalid_argument);
  EXPECT_THROW(LightcraftGeometry{}.scaled(0.0), std::invalid_argument);
}

TEST(Geometry, SignedDistanceOnKnownPoints) {
  const LightcraftGeometry g;
  // Focal ring: in the gas, nearest surface the shroud inner wall 5 mm away (the mirror vertex is
  // 1 cm above, the spike 2 cm inwards).
  EXPECT_NEAR(g.focal_ring_radius_m, 0.053, 0);
  EXPECT_NEAR(beamride::vehicle::profile_signed_distance(g, 0.053, 0.0), 0.005, 1e-12);
  // Middle of the shroud cross-section: inside, 1.5 mm from the inner and outer walls.
  EXPECT_NEAR(beamride::vehicle::profile_signed_distance(g, 0.0595, 0.0005), -0.0015, 1e-12);
  // On the axis between spike tip and nose: inside the centre body.
  EXPECT_LT(beamride::vehicle::profile_signed_distance(g, 0.0, 0.0), 0.0);
  // Below the spike tip on the axis: distance to the tip.
  EXPECT_NEAR(beamride::vehicle::profile_signed_distance(g, 0.0, g.spike_tip_station_m() - 0.01), 0.01,
              1e-12);
  // Points on the mirror: zero distance; along the normal: the offset.
  for (double r : {0.005, 0.02, 0.04, 0.052}) {
    const double s = g.mirror_station(r);
    EXPECT_NEAR(beamride::vehicle::profile_signed_distance(g, r, s), 0.0, 1e-14) << r;
    const double nr = (g.focal_ring_radius_m - r) / (2 * g.focal_length_m), ns = -1.0,
                 len = std::hypot(nr, ns);
    const double h = 1e-4;  // small against the mirror's radius of curvature (>= 2f)
    EXPECT_NEAR(beamride::vehicle::profile_signed_distance(g, r + h * nr / len, s + h * ns / len), h, 1e-10)
        << r;
    EXPECT_NEAR(beamride::vehicle::profile_signed_distance(g, r - h * nr / len, s - h * ns / len), -h, 1e-10)
        << r;
  }
}

TEST(Geometry, SignedDistanceIsAxisymmetricAndLipschitz) {
  const LightcraftGeometry g;
  for (double phi : {0.0, 0.7, 2.0, 4.0}) {
    const Eigen::Vector3d p(-0.02, 0.03 * std::cos(phi), 0.03 * std::sin(phi));
    EXPECT_NEAR(beamride::vehicle::signed_distance(g, p),
                beamride::vehicle::profile_signed_distance(g, 0.03, g.station(-0.02)), 1e-15);
  }
  // |d(p) - d(q)| <= |p - q| everywhere, a property of any exact distance function.
  for (int i = 0; i < 400; ++i) {
    const double r = 0.07 * ((i * 37) % 400) / 400.0, s = -0.08 + 0.13 * ((i * 91) % 400) / 400.0;
    const double d0 = beamride::vehicle::profile_signed_distance(g, r, s);
    const double d1 = beamride::vehicle::profile_signed_distance(g, r + 1e-4, s);
    const double d2 = beamride::vehicle::profile_signed_distance(g, r, s + 1e-4);
    EXPECT_LE(std::abs(d1 - d0), 1e-4 * (1 + 1e-9));
    EXPECT_LE(std::abs(d2 - d0), 1e-4 * (1 + 1e-9));
  }
}

// The distance's gradient (the cut cells' wall normals) against central differences of the distance
// over a 20,000-point lattice of the (r, s) plane: a unit vector wherever the differences are one (away
// from the medial axes, where the distance has a kink and the differences shrink), equal to them to
// 1e-6 (their error, h^2 times the curvature), and the normal of a face or the mirror on hand-placed
// points, inside and outside.
TEST(Geometry, DistanceGradientIsTheDistancesSlope) {
  const LightcraftGeometry g;
  const double h = 1e-7;
  int compared = 0;
  for (int i = 0; i < 20000; ++i) {
    const double r = -0.07 + 0.14 * ((i * 37) % 20000 + 0.5) / 20000.0,
                 s = -0.08 + 0.13 * ((i * 91) % 20000 + 0.5) / 20000.0;
    const Eigen::Vector2d grad = beamride::vehicle::profile_distance_gradient(g, r, s);
    ASSERT_TRUE(std::isfinite(grad.x()) && std::isfinite(grad.y())) << r << " " << s;
    EXPECT_NEAR(grad.norm(), 1.0, 1e-12) << r << " " << s;
    const Eigen::Vector2d fd((beamride::vehicle::profile_signed_distance(g, r + h, s) -
                              beamride::vehicle::profile_signed_distance(g, r - h, s)) /
                                 (2 * h),
                             (beamride::vehicle::profile_signed_distance(g, r, s + h) -
                              beamride::vehicle::profile_signed_distance(g, r, s - h)) /
                                 (2 * h));
    if (std::abs(fd.norm() - 1.0) > 1e-6) continue;  // a kink within h
    ++compared;
    EXPECT_NEAR(grad.x(), fd.x(), 1e-6) << r << " " << s;
    EXPECT_NEAR(grad.y(), fd.y(), 1e-6) << r << " " << s;
  }
  EXPECT_GT(compared, 19000);
  const auto grad = [&](double r, double s) { return beamride::vehicle::profile_distance_gradient(g, r, s); };
  const double mid_s = 0.5 * (g.shroud_aft_station_m + g.shroud_fore_station_m);
  EXPECT_EQ(grad(g.shroud_outer_radius_m + 0.002, mid_s), Eigen::Vector2d(1, 0));      // outside the shroud
  EXPECT_EQ(grad(g.shroud_inner_radius_m + 0.0005, mid_s), Eigen::Vector2d(-1, 0));    // in it, near its bore
  EXPECT_EQ(grad(-(g.shroud_outer_radius_m + 0.002), mid_s), Eigen::Vector2d(-1, 0));  // r < 0: mirrored
  EXPECT_EQ(grad(0.06, g.shroud_fore_station_m + 0.001), Eigen::Vector2d(0, 1));       // above its fore face
  // the mirror at r = 30 mm: its gas-side normal (r_f - r, -2f) / |.|, from just off the surface
  const double r = 0.03, sm = g.mirror_station(r);
  const Eigen::Vector2d n = Eigen::Vector2d(g.focal_ring_radius_m - r, -2 * g.focal_length_m).normalized();
  const Eigen::Vector2d off = grad(r + 1e-4 * n.x(), sm + 1e-4 * n.y()),
                        in = grad(r - 1e-4 * n.x(), sm - 1e-4 * n.y());
  EXPECT_NEAR(off.x(), n.x(), 1e-9);
  EXPECT_NEAR(off.y(), n.y(), 1e-9);
  EXPECT_NEAR(in.x(), n.x(), 1e-9);
  EXPECT_NEAR(in.y(), n.y(), 1e-9);
}

// The gradient is as well-conditioned as the distance: moving a point by a few ulps (what another
// lattice origin does to a cell's centre) turns it by no more than the geometry does, the move over the
// distance to the nearest point (a corner's gradient turns at 1/distance), times 10. Before the nearest
// point on the mirror was polished by Newton's steps, Cardano's root turned it by up to 3e-8 (over 1e5
// times the geometry's turn), and the cut cells' fractions differed by 8e-12 between the forest's windows
// and the source kernel's block on the 3-D 64-cell pulse, which refused it.
TEST(Geometry, DistanceGradientIsStableToRoundOff) {
  const LightcraftGeometry g;
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const double r = 0.07 * ((i * 37) % 20000 + 0.5) / 20000.0,
                 s = -0.08 + 0.13 * ((i * 91) % 20000 + 0.5) / 20000.0;
    const double phi = std::abs(beamride::vehicle::profile_signed_distance(g, r, s));
    if (phi > 0.005) continue;  // the cut cells' band at the coarsest resolutions
    const Eigen::Vector2d moved(r * (1 + 4e-16), s * (1 - 4e-16));
    const Eigen::Vector2d a = beamride::vehicle::profile_distance_gradient(g, r, s);
    const Eigen::Vector2d b = beamride::vehicle::profile_distance_gradient(g, moved.x(), moved.y());
    if ((a - b).norm() > 0.5) continue;  // a point on a medial axis: the gradient jumps there
    worst = std::max(worst, (a - b).norm() * phi / (moved - Eigen::Vector2d(r, s)).norm());
  }
  EXPECT_LT(worst, 10.0);
}

TEST(Geometry, TriangulationIsClosedOutwardAndConverges) {
  const LightcraftGeometry g;
  const double exact = beamride::vehicle::solid_volume_m3(g);
  double previous_error = 1.0;
  for (int n : {32, 64, 128}) {
    const auto mesh = beamride::vehicle::triangulate(g, {n, 0.002 * 32.0 / n});
    ASSERT_EQ(mesh.triangles.size(), mesh.parts.size());
    // Closed: the area vectors sum to zero.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) sum += mesh.area_normal(t);
    EXPECT_LT(sum.norm(), 1e-15);
    // Outward: positive enclosed volume, second order in the mesh size.
    const double err = std::abs(mesh_volume(mesh) - exact) / exact;
    EXPECT_LT(err, previous_error / 3.0) << n;  // second order would give /4
    previous_error = err;
    // Every vertex lies on the analytic surface.
    double worst = 0;
    for (const auto& v : mesh.vertices)
      worst = std::max(worst, std::abs(beamride::vehicle::signed_distance(g, v)));
    EXPECT_LT(worst, 1e-12);
  }
  EXPECT_LT(previous_error, 1e-3);
}

TEST(Geometry, TriangleNormalsPointIntoTheGas) {
  const LightcraftGeometry g;
  const auto mesh = beamride::vehicle::triangulate(g);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3d n = mesh.area_normal(t).normalized();
    const Eigen::Vector3d c = mesh.centroid(t);
    EXPECT_GT(beamride::vehicle::signed_distance(g, c + 2e-4 * n), 0.0) << to_string(mesh.parts[t]);
  }
}

TEST(Geometry, ScalingScalesEveryLength) {
  const LightcraftGeometry g;
  const double k = std::cbrt(10.0 / 0.0325);  // 10-kg vehicle, r ∝ k^{1/3}
  const LightcraftGeometry h = g.scaled(k);
  EXPECT_NEAR(beamride::vehicle::solid_volume_m3(h), k * k * k * beamride::vehicle::solid_volume_m3(g),
              1e-12 * k * k * k);
  for (double r : {0.0, 0.03, 0.055, 0.06}) {
    for (double s : {-0.05, 0.0, 0.02}) {
      EXPECT_NEAR(beamride::vehicle::profile_signed_distance(h, k * r, k * s),
                  k * beamride::vehicle::profile_signed_distance(g, r, s), 1e-13 * k);
    }
  }
}

TEST(Geometry, MeridionalProfilesLieOnTheSurface) {
  const LightcraftGeometry g;
  const auto p = beamride::vehicle::meridional_profiles(g, 5e-4);
  ASSERT_GT(p.centre_body.size(), 100u);
  EXPECT_EQ(p.centre_body.front().y(), 0.0);  // spike tip on the axis
  EXPECT_EQ(p.centre_body.back().y(), 0.0);   // nose on the axis
  EXPECT_NEAR(p.centre_body.front().x(), g.body_x(g.spike_tip_station_m()), 1e-15);
  EXPECT_NEAR(p.centre_body.back().x(), g.body_x(g.nose_station_m), 1e-15);
  // On the surface up to the round trip station -> body x -> station (a few ulp of 0.1 m).
  auto on_surface = [&](const Eigen::Vector2d& q) {
    return std::abs(beamride::vehicle::profile_signed_distance(g, q.y(), g.station(q.x())));
  };
  for (const auto& q : p.centre_body) EXPECT_LT(on_surface(q), 2e-13);
  for (const auto& q : p.shroud) EXPECT_LT(on_surface(q), 2e-13);
  for (std::size_t i = 0; i + 1 < p.centre_body.size(); ++i)
    EXPECT_LE((p.centre_body[i + 1] - p.centre_body[i]).norm(), 5e-4 * (1 + 1e-9));
  for (std::size_t i = 0; i < p.shroud.size(); ++i)
    EXPECT_LE((p.shroud[(i + 1) % p.shroud.size()] - p.shroud[i]).norm(), 5e-4 * (1 + 1e-9));
}

// The part nearest a meridional point, against points placed by hand near each part of the default
// type 200 (r_f 53 mm, f 10 mm, shroud 58-61 mm from s = -10 to 11 mm, cone to s = 40 mm) and of one
// with a base annulus (forebody base 56 mm).
TEST(Geometry, NearestPartOnHandPlacedPoints) {
  using beamride::vehicle::nearest_part;
  const LightcraftGeometry g;
  // below the mirror at r = 20 mm (mirror at s = 10 - 33²/40 = -17.225 mm), below the spike tip
  EXPECT_EQ(nearest_part(g, 0.02, -0.03), SurfacePart::mirror);
  EXPECT_EQ(nearest_part(g, 0.0, g.spike_tip_station_m() - 0.01), SurfacePart::mirror);
  EXPECT_EQ(nearest_part(g, 0.02, g.mirror_station(0.02)), SurfacePart::mirror);  // on it
  // beside the cone (r = 17.7 mm at s = 30 mm)
  EXPECT_EQ(nearest_part(g, 0.03, 0.03), SurfacePart::forebody);
  // the focal ring: 5 mm from the shroud's inner wall, 10 mm from the mirror rim plane
  EXPECT_EQ(nearest_part(g, 0.053, 0.0), SurfacePart::shroud_inner);
  EXPECT_EQ(nearest_part(g, 0.0575, 0.0), SurfacePart::shroud_inner);
  EXPECT_EQ(nearest_part(g, 0.062, 0.0), SurfacePart::shroud_outer);
  EXPECT_EQ(nearest_part(g, 0.0595, -0.011), SurfacePart::shroud_aft);
  EXPECT_EQ(nearest_part(g, 0.0595, 0.012), SurfacePart::shroud_fore);
  // inside the shroud: the nearer wall (0.5 mm to the inner, 2.5 mm to the outer)
  EXPECT_EQ(nearest_part(g, 0.0585, 0.0), SurfacePart::shroud_inner);
  EXPECT_EQ(nearest_part(g, 0.0605, 0.0), SurfacePart::shroud_outer);
  // the negative radius is the same meridian
  EXPECT_EQ(nearest_part(g, -0.062, 0.0), SurfacePart::shroud_outer);
  // off the aft-inner corner, each side of its diagonal
  EXPECT_EQ(nearest_part(g, 0.0575, -0.0095), SurfacePart::shroud_inner);
  EXPECT_EQ(nearest_part(g, 0.0581, -0.0115), SurfacePart::shroud_aft);
  // no base on the default vehicle; with one, a point 1 mm aft of it
  EXPECT_FALSE(beamride::vehicle::has_part(g, SurfacePart::base));
  EXPECT_NE(nearest_part(g, 0.0545, 0.009), SurfacePart::base);
  LightcraftGeometry b;
  b.forebody_base_radius_m = 0.056;
  ASSERT_NO_THROW(b.validate());
  EXPECT_TRUE(beamride::vehicle::has_part(b, SurfacePart::base));
  EXPECT_EQ(nearest_part(b, 0.0545, 0.009), SurfacePart::base);   // 1 mm; the rim is 1.8 mm away
  EXPECT_EQ(nearest_part(b, 0.0545, 0.0095), SurfacePart::base);  // 0.5 mm
  EXPECT_EQ(nearest_part(b, 0.03, 0.03), SurfacePart::forebody);
  // among candidates only: the focal ring's nearest end face of the shroud is the aft one (10 mm
  // against 11), its nearest cylinder the inner one; no candidate is an error
  using beamride::vehicle::part_bit;
  const unsigned ends = part_bit(SurfacePart::shroud_aft) | part_bit(SurfacePart::shroud_fore);
  EXPECT_EQ(nearest_part(g, 0.053, 0.0, ends), SurfacePart::shroud_aft);
  EXPECT_EQ(nearest_part(g, 0.053, 0.001, ends), SurfacePart::shroud_fore);
  EXPECT_EQ(
      nearest_part(g, 0.053, 0.0, part_bit(SurfacePart::shroud_inner) | part_bit(SurfacePart::shroud_outer)),
      SurfacePart::shroud_inner);
  EXPECT_EQ(nearest_part(b, 0.0535, 0.009, part_bit(SurfacePart::mirror) | part_bit(SurfacePart::forebody)),
            SurfacePart::mirror);
  EXPECT_THROW(nearest_part(g, 0.05, 0.0, part_bit(SurfacePart::base)), std::invalid_argument);
  EXPECT_THROW(nearest_part(g, 0.05, 0.0, 0u), std::invalid_argument);
  // scaling the vehicle and the point together keeps the part
  const LightcraftGeometry big = g.scaled(2.0);
  EXPECT_EQ(nearest_part(big, 0.124, 0.0), SurfacePart::shroud_outer);
  EXPECT_EQ(nearest_part(big, 0.04, -0.06), SurfacePart::mirror);
}

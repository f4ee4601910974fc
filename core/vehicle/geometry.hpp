// Parametric geometry of the type-200 lightcraft (docs/models.md#the-reference-vehicle, every value an
// assumption unless the vehicle file says otherwise; docs/optics.md): a surface of revolution about body x
// made of two solids,
//   centre body: the primary mirror (an off-axis parabola revolved about x, focusing rays parallel
//                to +x onto the focal ring), a flat base annulus, and a conical forebody;
//   shroud:      an annulus of rectangular cross-section around the focal ring (struts ignored).
// Meridional coordinates (r, s): r = sqrt(y² + z²), s = axial station measured from the focal-ring
// plane (+ towards the nose). Body coordinates (docs/models.md#frames-state-and-units): x = s - cg_station_m,
// origin at the centre of mass on the axis.
//
// Products for the flow solver and the force integration, both plain values:
//   signed_distance(): exact Euclidean signed distance to the revolved profile (< 0 inside solid);
//   triangulate():     vertices + triangles, outward (into the gas) by the right-hand rule.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cstdint>
#include <vector>

namespace beamride::vehicle {

struct LightcraftGeometry {
  double focal_ring_radius_m = 0.053;  // r_f
  double focal_length_m = 0.010;       // f of the off-axis parabola
  double shroud_inner_radius_m = 0.058;
  double shroud_outer_radius_m = 0.061;
  double shroud_aft_station_m = -0.010;   // s of the shroud's aft face
  double shroud_fore_station_m = 0.011;   // s of the shroud's fore face
  double forebody_base_radius_m = 0.053;  // radius where the cone meets the mirror rim plane (s = f)
  double nose_station_m = 0.040;          // s of the cone's apex
  double cg_station_m = 0.010;            // s of the centre of mass (the mirror-vertex plane)

  // Derived stations (s).
  double mirror_rim_station_m() const { return focal_length_m; }
  double spike_tip_station_m() const {
    return focal_length_m - focal_ring_radius_m * focal_ring_radius_m / (4.0 * focal_length_m);
  }
  // Body x of a station, and back.
  double body_x(double station_m) const { return station_m - cg_station_m; }
  double station(double body_x_m) const { return body_x_m + cg_station_m; }
  // Mirror profile s_m(r) = f - (r - r_f)²/(4 f), 0 <= r <= r_f, and its inverse
  // r_m(s) = r_f - 2 sqrt(f (f - s)) for spike_tip <= s <= f.
  double mirror_station(double r_m) const;
  double mirror_radius(double station_m) const;

  // Every length multiplied by factor (scaling by r/r0); throws for factor <= 0.
  LightcraftGeometry scaled(double factor) const;
  // Throws std::invalid_argument naming the first inconsistent parameter.
  void validate() const;
};

// Which part of the surface a point or triangle belongs to.
enum class SurfacePart : std::uint8_t {
  mirror,        // primary parabolic mirror (gas side faces aft and outwards)
  base,          // flat annulus at s = f between r_f and the forebody base (absent when equal)
  forebody,      // cone
  shroud_inner,  // r = shroud inner radius
  shroud_outer,  // r = shroud outer radius
  shroud_aft,    // s = shroud aft station
  shroud_fore,   // s = shroud fore station
};
const char* to_string(SurfacePart part);
inline constexpr int kSurfaceParts = 7;  // SurfacePart's values are 0 .. kSurfaceParts - 1
// Whether the part exists on g (the base only where the forebody's base radius exceeds the focal ring's).
bool has_part(const LightcraftGeometry& g, SurfacePart part);

// The part of the surface nearest the meridional point (r, station s), from the exact distances to
// each part's curve (the mirror's parabola, the base and cone segments, the shroud's four faces), like
// profile_signed_distance; on a tie the first in SurfacePart order (off a corner the two distances
// are computed from different segments and may differ in the last bit).
// `among`: the candidate parts, bit p for SurfacePart p (a part g lacks is never one).
SurfacePart nearest_part(const LightcraftGeometry& g, double r_m, double station_m,
                         unsigned among = (1u << kSurfaceParts) - 1);
constexpr unsigned part_bit(SurfacePart p) {
  return 1u << unsigned(p);
}

// Signed distance in the meridional half-plane (r >= 0, station s): negative inside a solid.
double profile_signed_distance(const LightcraftGeometry& g, double r_m, double station_m);
// Its gradient (d/dr, d/ds) at (r, s): the unit vector from the profile's nearest point (inside the
// shroud: the nearest side's outward normal), of the solid profile_signed_distance takes; NaN on the
// centre body's surface, where the distance has none.
Eigen::Vector2d profile_distance_gradient(const LightcraftGeometry& g, double r_m, double station_m);
// Signed distance at a body-frame point (m).
double signed_distance(const LightcraftGeometry& g, const Eigen::Vector3d& body_point);

struct MeshResolution {
  int azimuthal_segments = 64;
  double max_meridional_edge_m = 2.0e-3;  // longest edge along the profile
};

// Triangulated surface in the body frame. For triangle t with vertices (a, b, c) = triangles[t],
// (b - a) × (c - a) points out of the solid into the gas; parts[t] says which part it lies on.
// Each of the two solids is closed and welded (shared vertices), so the divergence theorem holds.
// Vertices sit at azimuths 2πj/azimuthal_segments (from +y towards +z). When azimuthal_segments is a
// multiple of 4 the quads' diagonals alternate by quadrant, so that the mesh is symmetric under
// y → −y and z → −z (forces on a symmetric load are then symmetric to round-off).
struct SurfaceMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<SurfacePart> parts;

  Eigen::Vector3d centroid(std::size_t t) const;
  Eigen::Vector3d area_normal(std::size_t t) const;  // outward normal × area
  double area(std::size_t t) const { return area_normal(t).norm(); }
};
SurfaceMesh triangulate(const LightcraftGeometry& g, const MeshResolution& resolution = {});

// The meridional profiles in body coordinates (x, r), sampled with edges <= max_edge_m:
// the centre body from the spike tip (r = 0) along the mirror, base and cone to the nose (r = 0),
// and the shroud's closed rectangle (first point not repeated), both counter-clockwise in (r, x)
// (the solid on the left). For profile-based tools; signed_distance() is the exact surface.
struct MeridionalProfiles {
  std::vector<Eigen::Vector2d> centre_body;  // (x, r)
  std::vector<Eigen::Vector2d> shroud;       // (x, r)
};
MeridionalProfiles meridional_profiles(const LightcraftGeometry& g, double max_edge_m = 1.0e-3);

// Analytic volume of the two solids (m³), for checks.
double solid_volume_m3(const LightcraftGeometry& g);

}  // namespace beamride::vehicle

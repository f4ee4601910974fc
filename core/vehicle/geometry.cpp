#include "core/vehicle/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace beamride::vehicle {

namespace {

using Vec2 = Eigen::Vector2d;  // (r, s)

// The point of segment ab nearest p.
Vec2 segment_closest(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  return (p - segment_closest(p, a, b)).norm();
}

// Real roots of u³ + P u + Q = 0 (Cardano / trigonometric form).
int depressed_cubic_roots(double P, double Q, double roots[3]) {
  if (P == 0.0) {
    roots[0] = std::cbrt(-Q);
    return 1;
  }
  const double disc = 0.25 * Q * Q + P * P * P / 27.0;
  if (disc > 0) {
    const double sq = std::sqrt(disc);
    roots[0] = std::cbrt(-0.5 * Q + sq) + std::cbrt(-0.5 * Q - sq);
    return 1;
  }
  const double m = 2.0 * std::sqrt(-P / 3.0);
  const double arg = std::clamp(3.0 * Q / (P * m), -1.0, 1.0);
  const double theta = std::acos(arg) / 3.0;
  for (int k = 0; k < 3; ++k) roots[k] = m * std::cos(theta - 2.0 * std::numbers::pi * k / 3.0);
  return 3;
}

// Distance from (r, s) to the mirror curve (r_f + u, f - u²/(4f)), u in [-r_f, 0]: the stationary
// points of the squared distance solve u³ + (8f² - 4fb) u + 8f² a = 0 with a = r_f - r, b = f - s.
// closest: the curve's nearest point (r, s).
double mirror_distance(const LightcraftGeometry& g, const Vec2& p, Vec2* closest = nullptr) {
  const double f = g.focal_length_m, rf = g.focal_ring_radius_m;
  const double a = rf - p.x(), b = f - p.y();
  auto dist2 = [&](double u) {
    const double dr = u + a, ds = b - u * u / (4.0 * f);
    return dr * dr + ds * ds;
  };
  const double end0 = dist2(-rf), end1 = dist2(0.0);
  double best = std::min(end0, end1), u_best = end1 < end0 ? 0.0 : -rf;
  bool interior = false;
  const double P = 8.0 * f * f - 4.0 * f * b, Q = 8.0 * f * f * a;
  double roots[3];
  const int n = depressed_cubic_roots(P, Q, roots);
  for (int i = 0; i < n; ++i) {
    const double u = roots[i];
    if (u > -rf && u < 0.0) {
      const double d2 = dist2(u);
      if (d2 < best) best = d2, u_best = u, interior = true;
    }
  }
  if (closest) {
    // Cardano's root carries the cancellation of its two cube roots (1e-10 of the cell in the cut
    // cells' normals, measured); the distance is stationary in it, the nearest point is not: Newton's
    // steps on the cubic take it to round-off, so that two lattices of other origins give the same
    // normals, as the distance, to round-off.
    double u = u_best;
    for (int it = 0; interior && it < 3; ++it) {
      const double g = (u * u + P) * u + Q, dg = 3.0 * u * u + P;
      if (!(dg != 0.0)) break;
      const double next = u - g / dg;
      if (!(next > -rf && next < 0.0) || std::fabs((next * next + P) * next + Q) >= std::fabs(g)) break;
      u = next;
    }
    *closest = Vec2(rf + u, f - u * u / (4.0 * f));
  }
  return std::sqrt(best);
}

// closest: the profile's nearest point (r, s).
double centre_body_signed_distance(const LightcraftGeometry& g, const Vec2& p, Vec2* closest = nullptr) {
  const double f = g.focal_length_m, rf = g.focal_ring_radius_m, rb = g.forebody_base_radius_m;
  const Vec2 rim(rf, f), base_edge(rb, f), nose(0.0, g.nose_station_m);
  double d = mirror_distance(g, p, closest);
  for (const auto& [a, b] : {std::pair{rim, base_edge}, std::pair{base_edge, nose}}) {
    const Vec2 c = segment_closest(p, a, b);
    const double dc = (p - c).norm();
    if (dc < d) {
      d = dc;
      if (closest) *closest = c;
    }
  }
  bool inside = false;
  const double s = p.y();
  if (s > g.spike_tip_station_m() && s <= f) {
    inside = p.x() < g.mirror_radius(s);
  } else if (s > f && s < g.nose_station_m) {
    inside = p.x() < rb * (g.nose_station_m - s) / (g.nose_station_m - f);
  }
  return inside ? -d : d;
}

// Exact signed distance to an axis-aligned rectangle in the (r, s) plane; gradient: its gradient
// (outside: from the nearest point; inside: the nearest side's outward normal).
double shroud_signed_distance(const LightcraftGeometry& g, const Vec2& p, Vec2* gradient = nullptr) {
  const Vec2 centre(0.5 * (g.shroud_inner_radius_m + g.shroud_outer_radius_m),
                    0.5 * (g.shroud_aft_station_m + g.shroud_fore_station_m));
  const Vec2 half(0.5 * (g.shroud_outer_radius_m - g.shroud_inner_radius_m),
                  0.5 * (g.shroud_fore_station_m - g.shroud_aft_station_m));
  const Vec2 q = (p - centre).cwiseAbs() - half;
  const double d = q.cwiseMax(0.0).norm() + std::min(std::max(q.x(), q.y()), 0.0);
  if (gradient) {
    const Vec2 side((p - centre).x() < 0.0 ? -1.0 : 1.0, (p - centre).y() < 0.0 ? -1.0 : 1.0);
    const Vec2 out = q.cwiseMax(0.0);
    if (out.squaredNorm() > 0.0)
      *gradient = side.cwiseProduct(out / out.norm());
    else
      *gradient = q.x() >= q.y() ? Vec2(side.x(), 0.0) : Vec2(0.0, side.y());
  }
  return d;
}

struct ProfilePoint {
  Vec2 rs;
  SurfacePart part_to_next;  // part of the segment from this point to the next one
};

void append_segment(std::vector<ProfilePoint>& out, const Vec2& a, const Vec2& b, SurfacePart part,
                    double max_edge) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / max_edge)));
  for (int i = 0; i < n; ++i) out.push_back({a + (b - a) * (static_cast<double>(i) / n), part});
}

// Revolves a profile polyline (points 0..n, the last one closes it when `closed`) about body x.
void revolve(const LightcraftGeometry& g, const std::vector<ProfilePoint>& profile, bool closed, int nphi,
             SurfaceMesh& mesh) {
  const double axis_tol = 1e-12 * g.shroud_outer_radius_m;
  std::vector<std::uint32_t> first;  // first vertex index of each profile point's ring
  std::vector<bool> on_axis;
  for (const auto& p : profile) {
    first.push_back(static_cast<std::uint32_t>(mesh.vertices.size()));
    const bool axis = p.rs.x() <= axis_tol;
    on_axis.push_back(axis);
    const double x = g.body_x(p.rs.y());
    if (axis) {
      mesh.vertices.emplace_back(x, 0.0, 0.0);
      continue;
    }
    for (int j = 0; j < nphi; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / nphi;
      mesh.vertices.emplace_back(x, p.rs.x() * std::cos(phi), p.rs.x() * std::sin(phi));
    }
  }
  const std::size_t nseg = closed ? profile.size() : profile.size() - 1;
  const bool mirrored = nphi % 4 == 0;
  for (std::size_t k = 0; k < nseg; ++k) {
    const std::size_t k1 = (k + 1) % profile.size();
    if (on_axis[k] && on_axis[k1]) continue;
    const Vec2 t = profile[k1].rs - profile[k].rs;
    const SurfacePart part = profile[k].part_to_next;
    auto vid = [&](std::size_t point, int j) {
      return on_axis[point] ? first[point] : first[point] + static_cast<std::uint32_t>(j % nphi);
    };
    auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, double phi) {
      // Outward normal of the profile: (n_r, n_s) = (t_s, -t_r), the solid lies to the left.
      const Eigen::Vector3d want(-t.x(), t.y() * std::cos(phi), t.y() * std::sin(phi));
      const Eigen::Vector3d n =
          (mesh.vertices[b] - mesh.vertices[a]).cross(mesh.vertices[c] - mesh.vertices[a]);
      if (n.dot(want) < 0) std::swap(b, c);
      mesh.triangles.push_back({a, b, c});
      mesh.parts.push_back(part);
    };
    for (int j = 0; j < nphi; ++j) {
      const double phi = 2.0 * std::numbers::pi * (j + 0.5) / nphi;
      const std::uint32_t a0 = vid(k, j), a1 = vid(k, j + 1), b0 = vid(k1, j), b1 = vid(k1, j + 1);
      if (on_axis[k]) {
        add(a0, b0, b1, phi);
      } else if (on_axis[k1]) {
        add(a0, a1, b0, phi);
      } else if (!mirrored || ((4 * j) / nphi) % 2 == 0) {
        add(a0, b0, b1, phi);
        add(a0, b1, a1, phi);
      } else {  // the other diagonal in the 2nd and 4th quadrants: the mesh is mirror-symmetric
        add(a0, b0, a1, phi);
        add(a1, b0, b1, phi);
      }
    }
  }
}

}  // namespace

double LightcraftGeometry::mirror_station(double r_m) const {
  const double d = r_m - focal_ring_radius_m;
  return focal_length_m - d * d / (4.0 * focal_length_m);
}

double LightcraftGeometry::mirror_radius(double station_m) const {
  return focal_ring_radius_m - 2.0 * std::sqrt(std::max(0.0, focal_length_m * (focal_length_m - station_m)));
}

LightcraftGeometry LightcraftGeometry::scaled(double factor) const {
  if (!(factor > 0) || !std::isfinite(factor))
    throw std::invalid_argument("geometry scale factor must be a finite number > 0, got " +
                                std::to_string(factor));
  LightcraftGeometry g = *this;
  for (double* v : {&g.focal_ring_radius_m, &g.focal_length_m, &g.shroud_inner_radius_m,
                    &g.shroud_outer_radius_m, &g.shroud_aft_station_m, &g.shroud_fore_station_m,
                    &g.forebody_base_radius_m, &g.nose_station_m, &g.cg_station_m})
    *v *= factor;
  return g;
}

void LightcraftGeometry::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("lightcraft geometry: " + what); };
  for (double v :
       {focal_ring_radius_m, focal_length_m, shroud_inner_radius_m, shroud_outer_radius_m,
        shroud_aft_station_m, shroud_fore_station_m, forebody_base_radius_m, nose_station_m, cg_station_m})
    if (!std::isfinite(v)) fail("every parameter must be finite");
  if (!(focal_ring_radius_m > 0)) fail("focal_ring_radius_m must be > 0");
  if (!(focal_length_m > 0)) fail("focal_length_m must be > 0");
  if (!(forebody_base_radius_m > 0)) fail("forebody_base_radius_m must be > 0");
  if (!(nose_station_m > focal_length_m)) fail("nose_station_m must lie ahead of the mirror rim (s = f)");
  if (!(shroud_inner_radius_m > std::max(focal_ring_radius_m, forebody_base_radius_m)))
    fail("shroud_inner_radius_m must exceed the focal-ring and forebody base radii");
  if (!(shroud_outer_radius_m > shroud_inner_radius_m))
    fail("shroud_outer_radius_m must exceed the inner radius");
  if (!(shroud_fore_station_m > shroud_aft_station_m))
    fail("shroud_fore_station_m must lie ahead of shroud_aft_station_m");
}

const char* to_string(SurfacePart part) {
  switch (part) {
    case SurfacePart::mirror:
      return "mirror";
    case SurfacePart::base:
      return "base";
    case SurfacePart::forebody:
      return "forebody";
    case SurfacePart::shroud_inner:
      return "shroud_inner";
    case SurfacePart::shroud_outer:
      return "shroud_outer";
    case SurfacePart::shroud_aft:
      return "shroud_aft";
    case SurfacePart::shroud_fore:
      return "shroud_fore";
  }
  return "?";
}

// The distance from p to the centre body's bounding box (r <= the larger of the focal ring's and the
// forebody base's radii, the spike tip's station to the nose's), 0 inside it: a lower bound of the
// centre body's signed distance, so that where the shroud is nearer than the box, the profile's distance
// is the shroud's without the centre body's (the mirror's cubic is most of a distance's cost).
double centre_body_box_distance(const LightcraftGeometry& g, const Vec2& p) {
  const double r_hi = std::max(g.focal_ring_radius_m, g.forebody_base_radius_m);
  const double dr = std::max(p.x() - r_hi, 0.0),
               ds = std::max({g.spike_tip_station_m() - p.y(), p.y() - g.nose_station_m, 0.0});
  return std::sqrt(dr * dr + ds * ds);
}

double profile_signed_distance(const LightcraftGeometry& g, double r_m, double station_m) {
  const Vec2 p(std::abs(r_m), station_m);
  const double shroud = shroud_signed_distance(g, p);
  if (shroud < centre_body_box_distance(g, p)) return shroud;  // std::min's choice below
  return std::min(centre_body_signed_distance(g, p), shroud);
}

Eigen::Vector2d profile_distance_gradient(const LightcraftGeometry& g, double r_m, double station_m) {
  const Vec2 p(std::abs(r_m), station_m);
  Vec2 closest, shroud;
  const double shroud_d = shroud_signed_distance(g, p, &shroud);
  bool shroud_nearer = shroud_d < centre_body_box_distance(g, p);  // as profile_signed_distance chooses
  double centre_d = 0.0;
  if (!shroud_nearer) {
    centre_d = centre_body_signed_distance(g, p, &closest);
    shroud_nearer = shroud_d < centre_d;
  }
  Vec2 grad;
  if (shroud_nearer) {
    grad = shroud;
  } else {
    const Vec2 away = p - closest;
    const double len = away.norm();
    if (!(len > 0.0)) return {std::nan(""), std::nan("")};  // on the centre body's surface
    grad = (centre_d < 0.0 ? -1.0 : 1.0) / len * away;
  }
  if (r_m < 0.0) grad.x() = -grad.x();
  return grad;
}

bool has_part(const LightcraftGeometry& g, SurfacePart part) {
  return part != SurfacePart::base || g.forebody_base_radius_m != g.focal_ring_radius_m;
}

SurfacePart nearest_part(const LightcraftGeometry& g, double r_m, double station_m, unsigned among) {
  const Vec2 p(std::abs(r_m), station_m);
  const double f = g.focal_length_m, rf = g.focal_ring_radius_m, rb = g.forebody_base_radius_m;
  const Vec2 rim(rf, f), base_edge(rb, f), nose(0.0, g.nose_station_m);
  const Vec2 ia(g.shroud_inner_radius_m, g.shroud_aft_station_m),
      oa(g.shroud_outer_radius_m, g.shroud_aft_station_m);
  const Vec2 of(g.shroud_outer_radius_m, g.shroud_fore_station_m),
      inf(g.shroud_inner_radius_m, g.shroud_fore_station_m);
  const double inf_d = std::numeric_limits<double>::infinity();
  const double d[kSurfaceParts] = {
      mirror_distance(g, p),
      has_part(g, SurfacePart::base) ? segment_distance(p, rim, base_edge) : inf_d,
      segment_distance(p, base_edge, nose),
      segment_distance(p, inf, ia),
      segment_distance(p, oa, of),
      segment_distance(p, ia, oa),
      segment_distance(p, of, inf),
  };
  int best = -1;
  for (int q = 0; q < kSurfaceParts; ++q)
    if ((among >> q) & 1u && d[q] < inf_d && (best < 0 || d[q] < d[best])) best = q;
  if (best < 0) throw std::invalid_argument("nearest_part: no candidate part");
  return SurfacePart(best);
}

double signed_distance(const LightcraftGeometry& g, const Eigen::Vector3d& q) {
  return profile_signed_distance(g, std::sqrt(q.y() * q.y() + q.z() * q.z()), g.station(q.x()));
}

Eigen::Vector3d SurfaceMesh::centroid(std::size_t t) const {
  const auto& tri = triangles.at(t);
  return (vertices[tri[0]] + vertices[tri[1]] + vertices[tri[2]]) / 3.0;
}

Eigen::Vector3d SurfaceMesh::area_normal(std::size_t t) const {
  const auto& tri = triangles.at(t);
  return 0.5 * (vertices[tri[1]] - vertices[tri[0]]).cross(vertices[tri[2]] - vertices[tri[0]]);
}

namespace {

struct Profiles {
  std::vector<ProfilePoint> centre, shroud;
};

Profiles build_profiles(const LightcraftGeometry& g, double max_edge) {
  const double f = g.focal_length_m, rf = g.focal_ring_radius_m, rb = g.forebody_base_radius_m;
  Profiles p;
  // Centre body, counter-clockwise in (r, s): spike tip -> mirror -> base -> cone -> nose.
  const double slope_max = rf / (2.0 * f);  // |ds/dr| at the spike tip
  const int nm =
      std::max(2, static_cast<int>(std::ceil(rf * std::sqrt(1.0 + slope_max * slope_max) / max_edge)));
  for (int i = 0; i < nm; ++i) {
    const double r = rf * i / nm;
    p.centre.push_back({Vec2(r, g.mirror_station(r)), SurfacePart::mirror});
  }
  const Vec2 rim(rf, f), base_edge(rb, f), nose(0.0, g.nose_station_m);
  if (rb != rf) append_segment(p.centre, rim, base_edge, SurfacePart::base, max_edge);
  append_segment(p.centre, base_edge, nose, SurfacePart::forebody, max_edge);
  p.centre.push_back({nose, SurfacePart::forebody});
  // Shroud, counter-clockwise: aft face outwards, outer wall forwards, fore face inwards, inner wall aft.
  const Vec2 ia(g.shroud_inner_radius_m, g.shroud_aft_station_m),
      oa(g.shroud_outer_radius_m, g.shroud_aft_station_m);
  const Vec2 of(g.shroud_outer_radius_m, g.shroud_fore_station_m),
      inf(g.shroud_inner_radius_m, g.shroud_fore_station_m);
  append_segment(p.shroud, ia, oa, SurfacePart::shroud_aft, max_edge);
  append_segment(p.shroud, oa, of, SurfacePart::shroud_outer, max_edge);
  append_segment(p.shroud, of, inf, SurfacePart::shroud_fore, max_edge);
  append_segment(p.shroud, inf, ia, SurfacePart::shroud_inner, max_edge);
  return p;
}

}  // namespace

SurfaceMesh triangulate(const LightcraftGeometry& g, const MeshResolution& res) {
  g.validate();
  if (res.azimuthal_segments < 3) throw std::invalid_argument("triangulate: azimuthal_segments must be >= 3");
  if (!(res.max_meridional_edge_m > 0))
    throw std::invalid_argument("triangulate: max_meridional_edge_m must be > 0");
  const Profiles p = build_profiles(g, res.max_meridional_edge_m);
  SurfaceMesh mesh;
  revolve(g, p.centre, false, res.azimuthal_segments, mesh);
  revolve(g, p.shroud, true, res.azimuthal_segments, mesh);
  return mesh;
}

MeridionalProfiles meridional_profiles(const LightcraftGeometry& g, double max_edge_m) {
  g.validate();
  if (!(max_edge_m > 0)) throw std::invalid_argument("meridional_profiles: max_edge_m must be > 0");
  const Profiles p = build_profiles(g, max_edge_m);
  MeridionalProfiles out;
  for (const auto& q : p.centre) out.centre_body.emplace_back(g.body_x(q.rs.y()), q.rs.x());
  for (const auto& q : p.shroud) out.shroud.emplace_back(g.body_x(q.rs.y()), q.rs.x());
  return out;
}

double solid_volume_m3(const LightcraftGeometry& g) {
  const double pi = std::numbers::pi, f = g.focal_length_m, rf = g.focal_ring_radius_m;
  // Spike: ∫ π (r_f - 2 sqrt(f σ))² dσ over σ = f - s in [0, S], S = r_f²/(4f).
  const double S = rf * rf / (4.0 * f);
  const double spike =
      pi * (rf * rf * S - 8.0 / 3.0 * rf * std::sqrt(f) * std::pow(S, 1.5) + 2.0 * f * S * S);
  const double cone = pi * g.forebody_base_radius_m * g.forebody_base_radius_m * (g.nose_station_m - f) / 3.0;
  const double shroud = pi *
                        (g.shroud_outer_radius_m * g.shroud_outer_radius_m -
                         g.shroud_inner_radius_m * g.shroud_inner_radius_m) *
                        (g.shroud_fore_station_m - g.shroud_aft_station_m);
  return spike + cone + shroud;
}

}  // namespace beamride::vehicle

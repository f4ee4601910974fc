#include "core/cfd/body_of_revolution.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace beamride::cfd {

double Surface::total_area() const {
  double a = 0.0;
  for (const auto& s : area) a += norm(s);
  return a;
}

BodyOfRevolution::BodyOfRevolution(std::vector<ProfilePoint> profile, Vec3 origin, Vec3 axis)
    : profile_(std::move(profile)), origin_(origin) {
  if (profile_.size() < 3)
    throw std::invalid_argument("BodyOfRevolution: the profile needs at least 3 points");
  if (profile_.front().r != 0.0 || profile_.back().r != 0.0)
    throw std::invalid_argument("BodyOfRevolution: the profile must start and end on the axis (r = 0)");
  for (const auto& p : profile_)
    if (!(p.r >= 0.0) || !std::isfinite(p.x))
      throw std::invalid_argument("BodyOfRevolution: profile radius < 0");
  const double l = norm(axis);
  if (!(l > 0.0)) throw std::invalid_argument("BodyOfRevolution: zero axis");
  axis_ = (1.0 / l) * axis;
}

BodyOfRevolution BodyOfRevolution::sphere(Vec3 center, double radius, int segments) {
  std::vector<ProfilePoint> pts;
  for (int i = 0; i <= segments; ++i) {
    const double th = std::numbers::pi * (1.0 - double(i) / segments);  // from x = -R to x = +R
    pts.push_back({radius * std::cos(th), i == 0 || i == segments ? 0.0 : radius * std::sin(th)});
  }
  return BodyOfRevolution(std::move(pts), center, {1, 0, 0});
}

BodyOfRevolution BodyOfRevolution::cylinder(Vec3 center, Vec3 axis, double radius, double length) {
  const double h = 0.5 * length;
  return BodyOfRevolution({{-h, 0.0}, {-h, radius}, {h, radius}, {h, 0.0}}, center, axis);
}

void BodyOfRevolution::meridional(const Vec3& p, double& s, double& rho, Vec3& er) const {
  const Vec3 d = p - origin_;
  s = dot(d, axis_);
  const Vec3 radial = d - s * axis_;
  rho = norm(radial);
  if (rho > 0.0) {
    er = (1.0 / rho) * radial;
  } else {  // on the axis: any perpendicular direction
    const FaceBasis b = make_basis(axis_);
    er = b.t1;
  }
}

BodyOfRevolution::Closest BodyOfRevolution::closest(double s, double rho) const {
  double best = std::numeric_limits<double>::infinity();
  double bds = 0.0, bdr = 0.0;
  bool inside = false;
  const std::size_t n = profile_.size();
  for (std::size_t m = 0; m + 1 < n; ++m) {
    const double x0 = profile_[m].x, r0 = profile_[m].r, x1 = profile_[m + 1].x, r1 = profile_[m + 1].r;
    const double ex = x1 - x0, er = r1 - r0;
    const double l2 = ex * ex + er * er;
    double t = l2 > 0.0 ? ((s - x0) * ex + (rho - r0) * er) / l2 : 0.0;
    t = std::fmin(1.0, std::fmax(0.0, t));
    const double ds = s - (x0 + t * ex), dr = rho - (r0 + t * er);
    const double d2 = ds * ds + dr * dr;
    if (d2 < best) best = d2, bds = ds, bdr = dr;
    // crossing number of the closed polygon (profile + axis segment) for a ray towards +rho
    if ((x0 <= s) != (x1 <= s)) {
      const double rc = r0 + (s - x0) / (x1 - x0) * (r1 - r0);
      if (rc > rho) inside = !inside;
    }
  }
  const double d = std::sqrt(best);
  return {inside ? -d : d, bds, bdr};
}

double BodyOfRevolution::distance(const Vec3& p) const {
  double s, rho;
  Vec3 er;
  meridional(p, s, rho, er);
  return closest(s, rho).distance;
}

Vec3 BodyOfRevolution::normal(const Vec3& p) const {
  double s, rho;
  Vec3 er;
  meridional(p, s, rho, er);
  const Closest c = closest(s, rho);
  const double l = std::hypot(c.ds, c.dr);
  if (l > 1e-12 * (1.0 + std::fabs(s) + rho)) {
    const double sg = c.distance < 0.0 ? -1.0 : 1.0;
    return (sg * c.ds / l) * axis_ + (sg * c.dr / l) * er;
  }
  // on the surface: central differences of the distance
  const double h = 1e-7 * (1.0 + norm(p - origin_));
  Vec3 g;
  for (int m = 0; m < 3; ++m) {
    Vec3 a = p, b = p;
    a[m] += h;
    b[m] -= h;
    g[m] = distance(a) - distance(b);
  }
  return (1.0 / norm(g)) * g;
}

Surface BodyOfRevolution::triangulate(int n_theta) const {
  if (n_theta < 3) throw std::invalid_argument("BodyOfRevolution::triangulate: n_theta >= 3");
  const FaceBasis b = make_basis(axis_);
  auto point = [&](const ProfilePoint& q, int m) {
    const double th = 2.0 * std::numbers::pi * m / n_theta;
    return origin_ + q.x * axis_ + (q.r * std::cos(th)) * b.t1 + (q.r * std::sin(th)) * b.t2;
  };
  Surface s;
  auto add = [&](const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    const Vec3 a = 0.5 * cross(p1 - p0, p2 - p0);
    if (norm(a) == 0.0) return;
    s.centroid.push_back((1.0 / 3.0) * (p0 + p1 + p2));
    s.area.push_back(a);
  };
  // Orientation: (t1, t2, axis) is right-handed, so for a profile running towards +x the triangle
  // (p(m, q0), p(m+1, q0), p(m, q1)) has an outward normal; a signed-volume check below flips all
  // triangles if the profile runs the other way.
  const std::size_t n = profile_.size();
  for (std::size_t q = 0; q + 1 < n; ++q)
    for (int m = 0; m < n_theta; ++m) {
      const Vec3 a = point(profile_[q], m), bq = point(profile_[q], m + 1);
      const Vec3 c = point(profile_[q + 1], m), d = point(profile_[q + 1], m + 1);
      if (profile_[q].r > 0.0 && profile_[q + 1].r > 0.0) {
        // four triangles about the quad's centre: mirror-symmetric about the meridional planes, so a
        // symmetric pressure field gives no spurious roll moment (a single diagonal would be chiral)
        const Vec3 m = 0.25 * (a + bq + c + d);
        add(a, c, m);
        add(c, d, m);
        add(d, bq, m);
        add(bq, a, m);
      } else if (profile_[q].r > 0.0) {
        add(a, c, bq);
      } else if (profile_[q + 1].r > 0.0) {
        add(bq, c, d);
      }
    }
  double vol = 0.0;
  for (std::size_t t = 0; t < s.area.size(); ++t) vol += dot(s.centroid[t] - origin_, s.area[t]);
  if (vol < 0.0)
    for (auto& a : s.area) a = -1.0 * a;
  return s;
}

}  // namespace beamride::cfd

// A body of revolution given by its meridional profile: (x, r) points along the axis from one pole
// (r = 0) to the other (r = 0), revolved about an axis through `origin` along `axis`. It serves the
// lightcraft's profile (from the vehicle file) and simple shapes (sphere, cylinder) for tests.
#pragma once

#include <vector>

#include "core/cfd/state.hpp"

namespace beamride::cfd {

struct ProfilePoint {
  double x, r;  // axial station and radius, m
};

// A closed triangulated surface: triangle centroids, area vectors (outward, |S| = area).
struct Surface {
  std::vector<Vec3> centroid;
  std::vector<Vec3> area;
  double total_area() const;
};

class BodyOfRevolution {
 public:
  // The profile must start and end on the axis (r = 0) with r >= 0 elsewhere; axis need not be unit.
  BodyOfRevolution(std::vector<ProfilePoint> profile, Vec3 origin, Vec3 axis);
  static BodyOfRevolution sphere(Vec3 center, double radius, int segments = 128);
  // A closed cylinder (flat end caps) of the given radius and length, centred at `center`.
  static BodyOfRevolution cylinder(Vec3 center, Vec3 axis, double radius, double length);

  // Signed distance: negative inside, positive outside.
  double distance(const Vec3& p) const;
  // Outward unit normal of the surface at its point closest to p.
  Vec3 normal(const Vec3& p) const;
  // Triangulation with n_theta segments around the axis; outward area vectors.
  Surface triangulate(int n_theta) const;
  const std::vector<ProfilePoint>& profile() const { return profile_; }

 private:
  struct Closest {
    double distance;  // signed
    double ds, dr;    // (s, rho) of the point minus the closest profile point
  };
  Closest closest(double s, double rho) const;
  void meridional(const Vec3& p, double& s, double& rho, Vec3& er) const;
  std::vector<ProfilePoint> profile_;
  Vec3 origin_, axis_;
};

}  // namespace beamride::cfd

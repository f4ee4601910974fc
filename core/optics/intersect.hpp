// Ray intersections with the analytic surfaces of the lightcraft (core/vehicle/geometry.hpp):
//   mirror   (r_f - r)² = 4 f (f - s), r <= r_f: squared once more to remove r = sqrt(y² + z²), a
//            quartic in the ray parameter, whose real roots are isolated between the roots of its
//            derivatives and polished by safeguarded Newton (no closed-form quartic: it loses digits);
//   cone     a quadric: quadratic;  shroud cylinders: quadratic;  annular faces: linear.
// Spurious roots of the squared equations (the other half of the parabola, its mirror image through
// the axis, the other nappe of the cone) are rejected by the branch conditions.
#pragma once

#include <Eigen/Dense>

#include <optional>

#include "core/vehicle/geometry.hpp"

namespace beamride::optics {

struct Hit {
  double t = 0;            // ray parameter (m along the unit direction)
  Eigen::Vector3d point;   // body frame
  Eigen::Vector3d normal;  // unit, pointing out of the solid into the gas
  vehicle::SurfacePart part = vehicle::SurfacePart::mirror;
};

// First intersection of origin + t·direction (direction unit) with t in (t_min, t_max), or none.
std::optional<Hit> first_hit(const vehicle::LightcraftGeometry& g, const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& direction, double t_min, double t_max);

// Specular reflection d' = d - 2 (d·n) n (docs/models.md#the-reference-vehicle).
inline Eigen::Vector3d reflect(const Eigen::Vector3d& d, const Eigen::Vector3d& n) {
  return d - 2.0 * d.dot(n) * n;
}

// Real roots of c[0] + c[1] t + … + c[degree] t^degree inside [t0, t1], ascending (exposed for tests).
int polynomial_roots_in(const double* c, int degree, double t0, double t1, double* roots);

}  // namespace beamride::optics

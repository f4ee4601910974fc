// Variables of the compressible Euler equations, stored as structure of arrays (docs/cfd.md).
// Conserved: (rho, rho u, rho v, rho w, E); primitive: (rho, u, v, w, p); ideal gas, p = (gamma-1)(E -
// rho|V|^2/2).
#pragma once

#include <array>
#include <cmath>

namespace beamride::cfd {

inline constexpr int kNumVars = 5;
enum ConservedIndex : int { IDN = 0, IM1 = 1, IM2 = 2, IM3 = 3, IEN = 4 };
enum PrimitiveIndex : int { IVX = 1, IVY = 2, IVZ = 3, IPR = 4 };

using Vec3 = std::array<double, 3>;

inline double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline Vec3 operator+(const Vec3& a, const Vec3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
inline Vec3 operator-(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline Vec3 operator*(double s, const Vec3& a) {
  return {s * a[0], s * a[1], s * a[2]};
}
inline double norm(const Vec3& a) {
  return std::sqrt(dot(a, a));
}

// One primitive state (rho, u, v, w, p).
struct Primitive {
  double rho = 1.0;
  Vec3 velocity{0.0, 0.0, 0.0};
  double p = 1.0;
};

// An orthonormal basis (n, t1, t2) from a unit normal n, branch-free except for the sign
// (Duff et al., "Building an orthonormal basis, revisited", JCGT 6(1), 2017).
struct FaceBasis {
  Vec3 n, t1, t2;
};
inline FaceBasis make_basis(const Vec3& n) {
  const double sign = std::copysign(1.0, n[2]);
  const double a = -1.0 / (sign + n[2]);
  const double b = n[0] * n[1] * a;
  return {n, {1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]}, {b, sign + n[1] * n[1] * a, -n[1]}};
}

}  // namespace beamride::cfd

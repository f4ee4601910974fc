// The source kernel of the coupled pulse (core/coupling/source_kernel.hpp) against exact references:
// the total it deposits (the input, to round-off, whatever the spacing and the lattice's offset, none
// on solid cells), and the moments of the deposited field against those of the continuous kernel,
// computed here by Simpson's rule on the profile (error below 1e-13 with 20,000 intervals).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/cfd/body_of_revolution.hpp"
#include "core/cfd/grid.hpp"
#include "core/cfd/immersed.hpp"
#include "core/coupling/source_kernel.hpp"

using namespace beamride;
using cfd::Vec3;
using cfd::operator-;
using coupling::KernelBlock;
using coupling::KernelPoint;

namespace {

constexpr double kWidth = 0.1;

// ∫ w(t) k(t) dt over the kernel's support, by Simpson's rule
template <class F>
double simpson(double a, double b, F f) {
  const int n = 20000;
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return s * h / 3.0;
}

double sigma() {
  return coupling::kernel_sigma(kWidth);
}

// The continuous kernel's variance along one axis.
double axis_variance() {
  const double c = 4.0 * sigma();
  return simpson(-c, c, [](double t) { return t * t * coupling::kernel_profile(t, sigma()); }) /
         simpson(-c, c, [](double t) { return coupling::kernel_profile(t, sigma()); });
}

cfd::Grid cube_around(const Vec3& p, double h, double offset) {
  const double half = 4.0 * sigma() + 2.0 * h;
  const int n = int(std::ceil(2.0 * half / h));
  std::array<std::array<double, 2>, 3> box;
  for (int d = 0; d < 3; ++d) {
    const double lo = p[d] - half - offset * h;
    box[std::size_t(d)] = {lo, lo + n * h};
  }
  return cfd::Grid::uniform({n, n, n}, box);
}

struct Moments {
  double total = 0;
  Vec3 centroid{0, 0, 0};
  double second = 0;  // Σ E |x - p|² / Σ E
};

Moments moments(const cfd::Grid& g, const std::vector<double>& e, const Vec3& p) {
  Moments m;
  const cfd::Extent& x = g.extent();
  for (int k = 0; k < x.nk; ++k)
    for (int j = 0; j < x.nj; ++j)
      for (int i = 0; i < x.ni; ++i) {
        const double q = e[x.index(i, j, k)];
        const Vec3 c = g.center(i, j, k);
        m.total += q;
        for (int d = 0; d < 3; ++d) m.centroid[d] += q * c[d];
        m.second += q * cfd::dot(c - p, c - p);
      }
  for (int d = 0; d < 3; ++d) m.centroid[d] /= m.total;
  m.second /= m.total;
  return m;
}

}  // namespace

TEST(SourceKernel, BesselI0ScaledMatchesTheLibraryAndItsAsymptote) {
  for (double z : {0.0, 0.3, 2.0, 10.0, 40.0, 49.9})
    EXPECT_NEAR(coupling::bessel_i0_scaled(z), std::cyl_bessel_i(0.0, z) * std::exp(-z),
                1e-13 * std::cyl_bessel_i(0.0, z) * std::exp(-z))
        << z;
  // both branches meet at z = 50 (the series and the asymptotic expansion)
  EXPECT_NEAR(coupling::bessel_i0_scaled(50.0 - 1e-9), coupling::bessel_i0_scaled(50.0), 1e-12);
  EXPECT_NEAR(coupling::bessel_i0_scaled(700.0), std::cyl_bessel_i(0.0, 700.0) * std::exp(-700.0), 1e-14);
}

// Energy conservation is by construction (each node's kernel is normalised by its own integral over
// the gas): the total equals the input to round-off, 1e-13 relative for a sum of ~1e5 terms.
TEST(SourceKernel, TotalIsTheInputToRoundOffAndNoneIsOnSolidCells) {
  const Vec3 p{0.33, 0.01, 0.0};  // 3 cm from a sphere of 0.3 m: the kernel (cutoff 17 cm) overlaps it
  const cfd::BodyOfRevolution sphere = cfd::BodyOfRevolution::sphere({0, 0, 0}, 0.3);
  for (double h : {kWidth / 2, kWidth / 4, kWidth / 6})
    for (double offset : {0.0, 0.37, 0.81}) {
      const cfd::Grid g = cube_around(p, h, offset);
      const cfd::ImmersedBoundary body(g, sphere);
      KernelBlock b;
      b.grid = &g;
      b.fluid = body.fluid_mask();
      b.distance = [&](const Vec3& x) { return sphere.distance(x); };
      const auto d = coupling::deposit_with_kernel(b, {{p, 2.5}}, kWidth);
      EXPECT_NEAR(d.deposited_J, 2.5, 1e-13 * 2.5) << h << " " << offset;
      EXPECT_NEAR(moments(g, d.energy_J, p).total, 2.5, 1e-13 * 2.5);
      EXPECT_GT(d.in_solid_J, 0.05);  // the sphere covers a good part of the kernel
      std::size_t on_solid = 0;
      for (std::size_t c = 0; c < d.energy_J.size(); ++c)
        if (d.energy_J[c] != 0.0 && !body.is_fluid(c)) ++on_solid;
      EXPECT_EQ(on_solid, 0u);
    }
}

// Without solids the deposited field's second moment about the point is the kernel's, 3 v, plus the
// lattice's errors: the cells' binning (h²/12 per axis, Sheppard's correction) and the linear
// assignment to the quadrature nodes (at most s²/4 per axis, s = h/2): second order in h at a fixed
// fractional offset of the point in its cell. The centroid is kept by the linear assignment and the
// symmetric kernel, so its error is far below the cell.
TEST(SourceKernel, MomentsConvergeToTheKernelsAtSecondOrder) {
  const double v = axis_variance();
  std::vector<double> errors;
  for (double h : {kWidth / 4, kWidth / 8, kWidth / 16}) {
    const Vec3 p{0.0, 0.0, 0.0};
    const cfd::Grid g = cube_around(p, h, 0.3);  // the point 0.3 h into a cell, at every spacing
    KernelBlock b;
    b.grid = &g;
    const auto d = coupling::deposit_with_kernel(b, {{p, 1.0}}, kWidth);
    ASSERT_EQ(d.nodes_per_cell, 2);
    const Moments m = moments(g, d.energy_J, p);
    EXPECT_NEAR(m.total, 1.0, 1e-13);
    EXPECT_LT(cfd::norm(m.centroid - p), 1e-3 * h) << h;
    errors.push_back(std::fabs(m.second - 3.0 * v));
    EXPECT_LT(errors.back(), 3.0 * (h * h / 12.0 + h * h / 16.0)) << h;
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double order = std::log2(errors[i - 1] / errors[i]);
    // 2.04 and 1.86 measured: the kernel's taper at its cutoff adds an O(h³) part
    EXPECT_NEAR(order, 2.0, 0.2) << "spacings " << i - 1 << ", " << i;
  }
}

// Moving the lattice under the point changes the moments only by the lattice's O(h²) errors above.
TEST(SourceKernel, MomentsDoNotDependOnTheLatticeOffsetBeyondTheLatticeError) {
  const double h = kWidth / 8, v = axis_variance();
  const Vec3 p{0.01, -0.02, 0.005};
  double lo = 1e300, hi = -1e300;
  for (double offset : {0.0, 0.25, 0.5, 0.77}) {
    const cfd::Grid g = cube_around(p, h, offset);
    KernelBlock b;
    b.grid = &g;
    const Moments m = moments(g, coupling::deposit_with_kernel(b, {{p, 1.0}}, kWidth).energy_J, p);
    EXPECT_LT(cfd::norm(m.centroid - p), 1e-3 * h) << offset;
    EXPECT_NEAR(m.second, 3.0 * v, 3.0 * (h * h / 12.0 + h * h / 16.0)) << offset;
    lo = std::min(lo, m.second), hi = std::max(hi, m.second);
  }
  // what moves with the offset is the linear assignment's variance f (1 - f) s² per axis, between 0
  // and s²/4 (s = h/2); the binning's h²/12 does not (0.84e-5 measured against 2.9e-5)
  EXPECT_LT(hi - lo, 3.0 * (h / 2) * (h / 2) / 4.0);
}

// Axisymmetric block (per radian, volume r dr dx): a point on the axis is a 3-D kernel about it
// (<x²> = v, <r²> = ∫ k(r) r³ dr / ∫ k(r) r dr), a point off the axis a ring (mean radius
// ∫ k r² / ∫ k r about r0); the total is the input to round-off, with a sphere cutting the kernel too.
TEST(SourceKernel, AxisymmetricKernelOnAndOffTheAxis) {
  const double s = sigma(), c = 4.0 * s, v = axis_variance();
  const double r2_axis =
      simpson(0.0, c, [&](double r) { return r * r * r * coupling::kernel_profile(r, s); }) /
      simpson(0.0, c, [&](double r) { return r * coupling::kernel_profile(r, s); });
  const double r0 = 10.0 * s;
  // the ring's kernel about r0 is k(r - r0) I0(r r0/σ²) e^(-r r0/σ²) over r dr
  auto ring = [&](double r) {
    return coupling::kernel_profile(r - r0, s) * coupling::bessel_i0_scaled(r * r0 / (s * s));
  };
  const double r_mean = simpson(r0 - c, r0 + c, [&](double r) { return r * r * ring(r); }) /
                        simpson(r0 - c, r0 + c, [&](double r) { return r * ring(r); });
  const double h = kWidth / 8;
  const int nx = int(std::ceil(2.0 * (c + 2 * h) / h)), nr = int(std::ceil((r0 + c + 2 * h) / h));
  const cfd::Grid g = cfd::Grid::axisymmetric(
      nx, nr, {-0.3 * h - (c + 2 * h), -0.3 * h - (c + 2 * h) + nx * h}, {0.0, nr * h});
  KernelBlock b;
  b.grid = &g;
  for (double rp : {0.0, r0}) {
    const auto d = coupling::deposit_with_kernel(b, {{{0.0, rp, 0.0}, 1.0}}, kWidth);
    double total = 0, x2 = 0, r1 = 0, r2 = 0;
    const cfd::Extent& e = g.extent();
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const double q = d.energy_J[e.index(i, j, 0)];
        const Vec3 x = g.center(i, j, 0);
        total += q, x2 += q * x[0] * x[0], r1 += q * x[1], r2 += q * x[1] * x[1];
      }
    EXPECT_NEAR(total, 1.0, 1e-13);
    EXPECT_NEAR(x2 / total, v, h * h / 12.0 + h * h / 16.0) << rp;
    if (rp == 0.0) {
      EXPECT_NEAR(r2 / total, r2_axis, 2.0 * (h * h / 12.0 + h * h / 16.0));
    } else {  // the annular cells' binning moves the mean radius by O(h²/r0)
      EXPECT_NEAR(r1 / total, r_mean, (h * h / 12.0 + h * h / 16.0) / r0 + 1e-3 * h);
    }
  }
  // a sphere on the axis cuts the ring's kernel: still the total, none on its cells
  const cfd::BodyOfRevolution sphere = cfd::BodyOfRevolution::sphere({0.0, 0.0, 0.0}, r0 - 0.5 * c);
  const cfd::ImmersedBoundary body(g, sphere);
  b.fluid = body.fluid_mask();
  b.distance = [&](const Vec3& x) { return sphere.distance(x); };
  const auto d = coupling::deposit_with_kernel(b, {{{0.0, r0, 0.0}, 1.0}}, kWidth);
  EXPECT_NEAR(d.deposited_J, 1.0, 1e-13);
  EXPECT_GT(d.in_solid_J, 0.01);
  std::size_t on_solid = 0;
  for (std::size_t q = 0; q < d.energy_J.size(); ++q)
    if (!body.is_fluid(q) && d.energy_J[q] != 0.0) ++on_solid;
  EXPECT_EQ(on_solid, 0u);
}

// The symmetry plane: the half block z >= 0 gets exactly half of a symmetric pair's energy, and the
// same field as the whole box on its cells (the kernels reach across the plane).
TEST(SourceKernel, HalfBlockBehindTheSymmetryPlaneGetsTheWholeBoxsHalf) {
  const double h = kWidth / 4, half = 4.0 * sigma() + 2 * h;
  const int n = int(std::ceil(2 * half / h)), nz = n / 2;
  const std::vector<KernelPoint> pts = {{{0.0, 0.0, 0.01}, 1.0}, {{0.0, 0.0, -0.01}, 1.0}};
  const cfd::Grid whole = cfd::Grid::uniform(
      {n, n, 2 * nz}, {{{-half, -half + n * h}, {-half, -half + n * h}, {-nz * h, nz * h}}});
  const cfd::Grid upper =
      cfd::Grid::uniform({n, n, nz}, {{{-half, -half + n * h}, {-half, -half + n * h}, {0.0, nz * h}}});
  KernelBlock bw, bu;
  bw.grid = &whole, bu.grid = &upper, bu.mirror_z = true;
  const auto dw = coupling::deposit_with_kernel(bw, pts, kWidth);
  const auto du = coupling::deposit_with_kernel(bu, pts, kWidth);
  EXPECT_NEAR(dw.deposited_J, 2.0, 2e-13);
  EXPECT_NEAR(du.deposited_J, 1.0, 1e-13);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        EXPECT_NEAR(du.energy_J[upper.extent().index(i, j, k)],
                    dw.energy_J[whole.extent().index(i, j, k + nz)], 1e-14);
}

TEST(SourceKernel, RefusesBadWidthsAndPoints) {
  const cfd::Grid g = cube_around({0, 0, 0}, kWidth / 4, 0.0);
  KernelBlock b;
  b.grid = &g;
  for (double w : {0.0, -0.1, std::nan(""), double(INFINITY)})
    EXPECT_THROW(coupling::deposit_with_kernel(b, {{{0, 0, 0}, 1.0}}, w), std::invalid_argument) << w;
  EXPECT_THROW(coupling::deposit_with_kernel(b, {{{0, 0, 0}, -1.0}}, kWidth), std::invalid_argument);
  EXPECT_THROW(coupling::deposit_with_kernel(b, {{{std::nan(""), 0, 0}, 1.0}}, kWidth),
               std::invalid_argument);
  // a point inside a solid with no gas within the kernel's reach
  const cfd::BodyOfRevolution big = cfd::BodyOfRevolution::sphere({0, 0, 0}, 10.0);
  const cfd::ImmersedBoundary body(g, big);
  b.fluid = body.fluid_mask();
  b.distance = [&](const Vec3& x) { return big.distance(x); };
  EXPECT_THROW(coupling::deposit_with_kernel(b, {{{0, 0, 0}, 1.0}}, kWidth), std::invalid_argument);
}

// Riemann problems against the exact solution: Sod and Toro's tests 1-5, every flux and
// reconstruction, L1 density errors and observed convergence order.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "core/cfd/solver.hpp"
#include "tests/cfd/exact_riemann.hpp"

namespace beamride::cfd {
namespace {

using test::ExactRiemann;
using test::State1D;

struct RiemannCase {
  const char* name;
  State1D left, right;
  double x0, t_end;
  double cfl;
  double ceiling[3];  // L1(400) ceilings: first order, MUSCL primitive, MUSCL characteristic
};

// Toro (2009) Table 4.1 / §6.4 tests 1-5 and Sod (1978). CFL 0.5 except for test 2 (the "123"
// near-vacuum double rarefaction): there AUSM-DV with either MUSCL at CFL 0.5 drives the central cell's
// energy negative within five steps (the solver stops with the cell and values), so that test runs at
// CFL 0.3; see docs/cfd.md.
const RiemannCase kCases[] = {
    {"sod", {1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, 0.5, 0.2, 0.5, {1.10e-2, 3.0e-3, 3.05e-3}},
    {"toro1", {1.0, 0.75, 1.0}, {0.125, 0.0, 0.1}, 0.3, 0.2, 0.5, {9.9e-3, 3.6e-3, 3.65e-3}},
    {"toro2", {1.0, -2.0, 0.4}, {1.0, 2.0, 0.4}, 0.5, 0.15, 0.3, {2.6e-2, 6.6e-3, 5.0e-3}},
    {"toro3", {1.0, 0.0, 1000.0}, {1.0, 0.0, 0.01}, 0.5, 0.012, 0.5, {1.72e-1, 7.6e-2, 7.45e-2}},
    {"toro4",
     {5.99924, 19.5975, 460.894},
     {5.99242, -6.19633, 46.0950},
     0.4,
     0.035,
     0.5,
     {5.85e-1, 2.47e-1, 2.43e-1}},
    {"toro5", {1.0, -19.59745, 1000.0}, {1.0, -19.59745, 0.01}, 0.8, 0.012, 0.5, {2.47e-2, 1.29e-2, 1.14e-2}},
};

Solver make_tube(const RiemannCase& c, int n, int axis, Flux flux, Reconstruction rec, TimeScheme ts,
                 double cfl) {
  std::array<int, 3> cells{1, 1, 1};
  cells[axis] = n;
  std::array<std::array<double, 2>, 3> box{{{0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}}};
  SolverOptions opt;
  opt.flux = flux;
  opt.reconstruction = rec;
  opt.time = ts;
  opt.cfl = cfl;
  opt.threads = 1;
  Solver s(Grid::uniform(cells, box), opt, Boundaries::all(BoundaryKind::outflow));
  s.initialize([&](const Vec3& x) {
    const State1D& q = x[axis] < c.x0 ? c.left : c.right;
    Primitive p;
    p.rho = q.rho;
    p.velocity[axis] = q.u;
    p.p = q.p;
    return p;
  });
  return s;
}

double l1_density_error(Solver& s, const RiemannCase& c, int axis) {
  const ExactRiemann exact(c.left, c.right, s.options().gamma);
  const int n = s.grid().extent().n(axis);
  double err = 0.0;
  for (int m = 0; m < n; ++m) {
    int idx[3] = {0, 0, 0};
    idx[axis] = m;
    const double x = s.grid().center(idx[0], idx[1], idx[2])[axis];
    err += std::fabs(s.primitive(idx[0], idx[1], idx[2]).rho - exact.sample((x - c.x0) / c.t_end).rho) / n;
  }
  return err;
}

double run_l1(const RiemannCase& c, int n, Flux flux, Reconstruction rec) {
  Solver s = make_tube(c, n, 0, flux, rec, TimeScheme::ssp_rk2, c.cfl);
  s.advance(c.t_end, 100000);
  EXPECT_DOUBLE_EQ(s.time(), c.t_end);
  return l1_density_error(s, c, 0);
}

TEST(ExactRiemann, SodStarState) {
  // Toro Table 4.2: test 1 (Sod-like) p* = 0.30313, u* = 0.92745.
  const ExactRiemann e({1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, 1.4);
  EXPECT_NEAR(e.p_star(), 0.30313, 1e-5);
  EXPECT_NEAR(e.u_star(), 0.92745, 1e-5);
  // Toro Table 4.2, test 3: p* = 460.894, u* = 19.5975.
  const ExactRiemann e3({1.0, 0.0, 1000.0}, {1.0, 0.0, 0.01}, 1.4);
  EXPECT_NEAR(e3.p_star(), 460.894, 1e-3);
  EXPECT_NEAR(e3.u_star(), 19.5975, 1e-4);
}

// L1 density errors at 100, 200, 400 cells for each case, flux and reconstruction; the observed order
// p = log2(E_100/E_400)/2 (over two doublings: with a discontinuity the error is not yet monotone per
// doubling, e.g. Toro 5 between 100 and 200 cells). Bounds: L1(400) must stay below the largest value
// measured over both fluxes when these tests were written (docs/cfd.md) plus 25 % head room, so a
// regression in any scheme fails; second-order reconstructions must beat first order; and the order
// must be at least 0.4 for first order (a contact smears as N^-1/2: measured 0.46-0.86) and 0.6 for
// MUSCL (contacts as N^-2/3, shocks as N^-1: measured 0.72-0.98); a broken scheme shows an order near 0.
class ShockTube : public ::testing::TestWithParam<int> {};

TEST_P(ShockTube, L1ErrorsAndOrderAllSchemes) {
  const Flux fluxes[] = {Flux::ausmdv, Flux::hllc};
  const Reconstruction recs[] = {Reconstruction::first_order, Reconstruction::muscl_primitive,
                                 Reconstruction::muscl_characteristic};
  const RiemannCase& c = kCases[GetParam()];
  for (Flux f : fluxes) {
    double e400_first = 0.0;
    for (Reconstruction r : recs) {
      const double e100 = run_l1(c, 100, f, r), e200 = run_l1(c, 200, f, r), e400 = run_l1(c, 400, f, r);
      const double order = 0.5 * std::log2(e100 / e400);
      std::printf("%-6s %-7s %-21s L1(100)=%.4e L1(200)=%.4e L1(400)=%.4e order=%.2f\n", c.name,
                  to_string(f).c_str(), to_string(r).c_str(), e100, e200, e400, order);
      EXPECT_GT(order, r == Reconstruction::first_order ? 0.4 : 0.6)
          << c.name << " " << to_string(f) << " " << to_string(r);
      EXPECT_LT(e400, e200) << c.name;
      EXPECT_LT(e400, c.ceiling[int(r)]) << c.name << " " << to_string(f) << " " << to_string(r);
      if (r == Reconstruction::first_order)
        e400_first = e400;
      else
        EXPECT_LT(e400, e400_first) << c.name << " second order must beat first order";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(SodAndToro, ShockTube, ::testing::Range(0, 6),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::string(kCases[i.param].name);
                         });

}  // namespace
}  // namespace beamride::cfd

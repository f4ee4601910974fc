// The patch forest (core/cfd/amr): what refinement must not change (uniform flow, conservation) and
// what it must reproduce (the uniform block at the finest spacing, Sedov-Taylor, a clean shock passage).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/cfd/blast.hpp"
#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::cfd {
namespace {

SolverOptions options() {
  SolverOptions o;
  o.cfl = 0.4;
  return o;
}

RefineRegion sphere(const Vec3& c, double r) {
  RefineRegion g;
  g.center = c;
  g.radius = r;
  return g;
}

// A uniform moving state stays bit for bit the same through same-level, coarse-fine and box faces.
void check_uniform(int dim) {
  AmrOptions a;
  a.dim = dim;
  a.box = {{{0, 1}, {0, 1}, {0, 1}}};
  a.min_level = 1;
  a.max_level = 3;
  a.regions = {sphere({0.3, 0.6, 0.5}, 0.15)};
  a.regrid_every = 0;
  AmrSolver s(a, options(), Boundaries::all(BoundaryKind::outflow));
  const Primitive q{1.3, {0.4, -0.25, dim == 3 ? 0.1 : 0.0}, 2.0};
  s.initialize([&](const Vec3&) { return q; });
  const AmrStats st = s.stats();
  ASSERT_EQ(st.finest_level, 3);
  ASSERT_GT(st.leaves, 1 << (dim * 1));
  std::vector<double> before;
  s.for_each_cell([&](const AmrCell& c) {
    for (int v = 0; v < kNumVars; ++v) before.push_back(c[v]);
  });
  for (int n = 0; n < 5; ++n) s.step(s.stable_dt());
  std::size_t i = 0, differ = 0;
  s.for_each_cell([&](const AmrCell& c) {
    for (int v = 0; v < kNumVars; ++v) differ += c[v] != before[i++];
  });
  EXPECT_EQ(differ, 0u) << "of " << before.size() << " values";
}

TEST(AmrUniform, FlowPreservedAcrossCoarseFineFaces2d) {
  check_uniform(2);
}
TEST(AmrUniform, FlowPreservedAcrossCoarseFineFaces3d) {
  check_uniform(3);
}

// A Sedov blast in a closed box (slip walls: nothing crosses its sides, while an outflow side lets the
// blast's first-order precursor out) on a forest that regrids every other step: mass and energy to
// round-off.
void check_conservation(int dim, int patch, int max_level, int steps) {
  AmrOptions a;
  a.dim = dim;
  a.patch = patch;
  a.box = {{{-0.5, 0.5}, {-0.5, 0.5}, {-0.5, 0.5}}};
  a.min_level = 1;
  a.max_level = max_level;
  a.threshold = 0.05;
  a.regrid_every = 2;
  AmrSolver s(a, options(), Boundaries::all(BoundaryKind::slip_wall));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e-3}; });
  // on the coarse cells at the centre (level min_level) until the first regrids refine them
  s.deposit_energy({0, 0, 0}, 0.15, 1.0);
  const Totals t0 = s.totals();
  long max_cells = 0;
  int regrids_changed = 0;
  long last = s.stats().leaves;
  for (int n = 0; n < steps; ++n) {
    s.step(s.stable_dt());
    const AmrStats st = s.stats();
    max_cells = std::max(max_cells, st.cells);
    regrids_changed += st.leaves != last;
    last = st.leaves;
  }
  const Totals t1 = s.totals();
  std::printf(
      "AMR %dD conservation: %d steps, %d regrids changed the forest, leaves %ld, mass %.3e, energy %.3e\n",
      dim, steps, regrids_changed, s.stats().leaves, t1.mass / t0.mass - 1.0, t1.energy / t0.energy - 1.0);
  EXPECT_GE(regrids_changed, 2);
  EXPECT_EQ(s.stats().finest_level, max_level);
  EXPECT_NEAR(t1.mass / t0.mass, 1.0, 1e-12);
  EXPECT_NEAR(t1.energy / t0.energy, 1.0, 1e-12);
}

TEST(AmrConservation, SedovWithRegridding2d) {
  check_conservation(2, 8, 3, 40);
}
TEST(AmrConservation, SedovWithRegridding3d) {
  check_conservation(3, 4, 3, 20);
}

// OpenMP over patches: every ghost cell and every patch's update is one thread's work and the time
// step a maximum, so a blast with regrids (levels 1..3) ends bit for bit the same on 1, 2 and 3 threads
// (3: uneven shares of the leaves), and on 2 asked for inside another parallel region, where OpenMP gives
// the forest's loops a team of one. `a` and `b` are the forest and its sides; the blast is `radius` wide.
void check_threads(const AmrOptions& a, const Boundaries& b, double radius, int steps) {
  auto step_all = [&](int threads, AmrStats& st, int& changed) {
    SolverOptions o = options();
    o.threads = threads;
    AmrSolver s(a, o, b);
    s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e-3}; });
    s.deposit_energy({0, 0, 0}, radius, 1.0);
    changed = 0;
    long last = s.stats().leaves;
    for (int n = 0; n < steps; ++n) {
      s.step(s.stable_dt());
      changed += s.stats().leaves != last;
      last = s.stats().leaves;
    }
    // the team the loops really ran on: as asked, or one inside the outer region
    EXPECT_EQ(s.threads(), omp_in_parallel() ? 1 : threads);
    st = s.stats();
    std::vector<double> state{s.time()};
    s.for_each_cell([&](const AmrCell& c) {
      for (int v = 0; v < kNumVars; ++v) state.push_back(c[v]);
    });
    return state;
  };
  // nested: the forest stepped inside another parallel region (nesting off), whose inner regions get a
  // team of one thread however many the forest asks for: every patch must still be advanced
  auto run = [&](int threads, AmrStats& st, int& changed, bool nested = false) {
    if (!nested) return step_all(threads, st, changed);
    std::vector<double> state;
    const int levels = omp_get_max_active_levels();
    omp_set_max_active_levels(1);
#pragma omp parallel num_threads(2)
#pragma omp single
    try {  // nothing may leave the region: a forest that skipped patches stops on a non-physical state
      state = step_all(threads, st, changed);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "nested: " << e.what();
    }
    omp_set_max_active_levels(levels);
    return state;
  };
  AmrStats st1, st;
  int changed = 0;
  const std::vector<double> one = run(1, st1, changed);
  EXPECT_GE(changed, 2);  // the regrids moved the forest
  EXPECT_EQ(st1.finest_level, 3);
  for (const auto& [threads, nested] : {std::pair{2, false}, std::pair{3, false}, std::pair{2, true}}) {
    int c = 0;
    const std::vector<double> other = run(threads, st, c, nested);
    EXPECT_EQ(st.leaves, st1.leaves) << threads << " threads" << (nested ? ", nested" : "");
    ASSERT_EQ(other.size(), one.size()) << threads << " threads" << (nested ? ", nested" : "");
    std::size_t differ = 0;
    for (std::size_t i = 0; i < one.size(); ++i)
      differ += std::memcmp(&one[i], &other[i], sizeof(double)) != 0;
    EXPECT_EQ(differ, 0u) << threads << " threads" << (nested ? ", nested" : "") << ", of " << one.size()
                          << " values";
  }
  std::printf(
      "AMR %dD%s threads: %ld leaves, %d regrids changed the forest, 1, 2, 3 and 2 nested identical\n", a.dim,
      a.axisymmetric ? " axisymmetric" : "", st1.leaves, changed);
}

// The planar blasts: symmetry and outflow sides.
void check_planar_threads(int dim, int patch, int steps) {
  AmrOptions a;
  a.dim = dim;
  a.patch = patch;
  a.box = {{{0, 0.5}, {0, 0.5}, {0, 0.5}}};
  a.min_level = 1;
  a.max_level = 3;
  a.threshold = 0.05;
  a.regrid_every = 2;
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  for (int d = 0; d < 3; ++d) b.side[d][0].kind = BoundaryKind::symmetry;
  check_threads(a, b, 0.1, steps);
}

TEST(AmrThreads, SedovBitwiseIdenticalOn1And2Threads2d) {
  check_planar_threads(2, 8, 24);
}
TEST(AmrThreads, SedovBitwiseIdenticalOn1And2Threads3d) {
  check_planar_threads(3, 4, 12);
}

// The 2-D (cylindrical) Sedov blast, E = 1 J per metre, on a forest of levels 1..3 against the uniform
// block at the finest spacing (64^2): the same deposit (3.5 finest cells), the same schemes.
TEST(AmrSedov, CylindricalBlastMatchesUniformBlock) {
  const double t_end = 0.04, p0 = 1e-3, e = 1.0;
  const int n = 64;
  const double h = 1.0 / n;
  Solver u(Grid::uniform({n, n, 1}, {{{-0.5, 0.5}, {-0.5, 0.5}, {0, 1}}}), options(),
           Boundaries::all(BoundaryKind::outflow));
  u.initialize([&](const Vec3&) { return Primitive{1.0, {0, 0, 0}, p0}; });
  const DepositionSource src{{0, 0, 0.5}, {0, 0, 0}};
  deposit_energy(u, uniform_energy_field(u.grid(), e, 3.5 * h, src), 1.0, src);
  u.advance(t_end, 100000);
  const double r_uniform = measured_shock_radius(u, {0, 0, 0.5}, 1.0);

  AmrOptions a;
  a.box = {{{-0.5, 0.5}, {-0.5, 0.5}, {0, 1}}};
  a.min_level = 1;
  a.max_level = 3;
  a.threshold = 0.2;
  a.regrid_every = 2;
  a.regions = {sphere({0, 0, 0}, 4 * h)};  // the source at the finest level from the start
  AmrSolver s(a, options(), Boundaries::all(BoundaryKind::outflow));
  s.initialize([&](const Vec3&) { return Primitive{1.0, {0, 0, 0}, p0}; });
  ASSERT_DOUBLE_EQ(s.finest_spacing(0), h);
  s.deposit_energy({0, 0, 0}, 3.5 * h, e);
  long max_cells = 0;
  double sum_cells = 0;
  const long steps = s.advance(t_end, 100000, [&] {
    max_cells = std::max(max_cells, s.stats().cells);
    sum_cells += double(s.stats().cells);
  });
  const double r_amr = measured_shock_radius(s, {0, 0, 0}, 1.0);
  std::printf(
      "AMR 2D Sedov: R = %.5f, uniform 64^2 R = %.5f (%+.3f %%), cells max %ld mean %.0f of %d uniform\n",
      r_amr, r_uniform, 100 * (r_amr / r_uniform - 1), max_cells, sum_cells / double(steps), n * n);
  EXPECT_LT(std::fabs(r_amr / r_uniform - 1.0), 0.005);
  EXPECT_LT(sum_cells / double(steps), 0.6 * n * n);
}

// One octant of the 3-D Sedov case of tests/cfd/test_sedov.cpp (E = 1, rho = 1, p = 1e-5, t = 0.05,
// symmetry planes through the centre) at its finest spacing 1/64, levels 1..2 of 8^3 patches: the
// radius within that test's 2 %.
TEST(AmrSedov, Octant3dFollowsSedovTaylor) {
  AmrOptions a;
  a.dim = 3;
  a.box = {{{0, 0.5}, {0, 0.5}, {0, 0.5}}};
  a.min_level = 1;
  a.max_level = 2;
  a.threshold = 0.05;
  a.regrid_every = 2;
  const double h = 0.5 / 32;
  a.regions = {sphere({0, 0, 0}, 4 * h)};
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  for (int d = 0; d < 3; ++d) b.side[d][0].kind = BoundaryKind::symmetry;
  AmrSolver s(a, options(), b);
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e-5}; });
  s.deposit_energy({0, 0, 0}, 3.5 * h, 1.0 / 8.0);
  const double e0 = s.totals().energy;
  s.advance(0.05, 100000);
  const double r = measured_shock_radius(s, {0, 0, 0}, 1.0), exact = sedov_radius(1.0, 1.0, 0.05);
  std::printf("AMR 3D Sedov octant: R = %.5f, exact %.5f (%+.2f %%), leaves %ld\n", r, exact,
              100 * (r / exact - 1), s.stats().leaves);
  EXPECT_LT(std::fabs(r / exact - 1.0), 0.02);
  EXPECT_NEAR(s.totals().energy / e0, 1.0, 1e-12);
}

// A Mach-1.5 plane shock running along x from a coarse region into a fine one (static interface at
// x = 0.5). The uniform coarse block, stepped with the forest's steps, is the reference: away from the
// interface the coarse cells match it to round-off; what differs is the wave the interface sent back
// (left-going at u2 - c2 = -0.45 c1, seen once the shock is at x = 0.92), under 0.5 % of the jump.
// (A Mach-2 shock's reflection has u2 - c2 ~ 0: it stays at the interface, ~1 %; docs/cfd.md.)
TEST(AmrShock, PlaneShockCrossesCoarseFineInterface) {
  const double g = 1.4, m = 1.5, rho1 = 1.0, p1 = 1.0, c1 = std::sqrt(g * p1 / rho1);
  const double p2 = p1 * (1 + 2 * g / (g + 1) * (m * m - 1));
  const double rho2 = rho1 * (g + 1) * m * m / ((g - 1) * m * m + 2);
  const double us = m * c1, u2 = us * (1 - rho1 / rho2);
  const double x0 = 0.2, t_end = 0.72 / us;
  auto init = [&](const Vec3& x) {
    return x[0] < x0 ? Primitive{rho2, {u2, 0, 0}, p2} : Primitive{rho1, {0, 0, 0}, p1};
  };
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[1][0].kind = b.side[1][1].kind = BoundaryKind::slip_wall;
  const int nx = 64;
  Solver u(Grid::uniform({nx, 8, 1}, {{{0, 1}, {0, 0.125}, {0, 1}}}), options(), b);
  u.initialize(init);

  AmrOptions a;
  a.trees = {8, 1, 1};
  a.box = {{{0, 1}, {0, 0.125}, {0, 1}}};
  a.min_level = 0;
  a.max_level = 1;
  a.regrid_every = 0;
  a.threshold = 1e9;  // no gradient tags: the interface stays where the region puts it
  RefineRegion fine;
  fine.shape = RefineRegion::Shape::box;
  fine.lo = {0.5, -1, -1};
  fine.hi = {2, 2, 2};
  a.regions = {fine};
  AmrSolver s(a, options(), b);
  s.initialize(init);
  ASSERT_EQ(s.stats().leaves, 4 + 4 * 4);
  while (s.time() < t_end) {
    const double dt = std::min(s.stable_dt(), t_end - s.time());
    s.step(dt);
    u.step(dt);
  }
  double worst = 0.0, far = 0.0, shock = 0.0, x_worst = 0.0;
  s.for_each_cell([&](const AmrCell& c) {
    const double rho = c[IDN], vx = c[IM1] / rho, vy = c[IM2] / rho;
    const double p = (g - 1) * (c[IEN] - 0.5 * rho * (vx * vx + vy * vy));
    if (c.level == 0 && c.center[0] < 0.5) {
      const Primitive q = u.primitive(int(c.center[0] * nx), int(c.center[1] * nx), 0);
      const double d = std::fabs(p - q.p) / (p2 - p1);
      if (d > worst) worst = d, x_worst = c.center[0];
      if (c.center[0] < 0.1) far = std::max(far, d);
    }
    if (c.level == 1 && p > 0.5 * (p1 + p2)) shock = std::max(shock, c.center[0]);
  });
  std::printf(
      "AMR plane shock M 1.5: reflected %.2e of the jump at x = %.3f (%.1e far from it), shock at %.3f\n",
      worst, x_worst, far, shock);
  EXPECT_GT(shock, 0.85);  // it crossed
  EXPECT_GT(worst, 1e-4);  // the reflection is there to measure (the comparison sees it)
  EXPECT_LT(worst, 0.005);
  EXPECT_LT(far, 1e-6);  // the coarse cells it has not reached are the uniform block's
}

// A density pulse carried along x at uniform pressure (an entropy wave): the forest refines where it
// goes and coarsens where it has been, between min_level and max_level, with 2:1 balance.
TEST(AmrRegrid, FollowsAnAdvectedPulse) {
  AmrOptions a;
  a.trees = {4, 1, 1};
  a.box = {{{0, 2}, {0, 0.5}, {0, 1}}};
  a.min_level = 0;
  a.max_level = 2;
  a.threshold = 0.02;
  a.regrid_every = 2;
  AmrSolver s(a, options(), Boundaries::all(BoundaryKind::outflow));
  auto pulse = [](const Vec3& x) {
    const double r = (x[0] - 0.5) / 0.08;
    return Primitive{1.0 + 0.5 * std::exp(-r * r), {1.0, 0, 0}, 1.0};
  };
  s.initialize(pulse);
  auto finest_span = [&] {
    double lo = 1e9, hi = -1e9;
    int min_level = 99;
    s.for_each_cell([&](const AmrCell& c) {
      min_level = std::min(min_level, c.level);
      if (c.level == 2) lo = std::min(lo, c.center[0]), hi = std::max(hi, c.center[0]);
    });
    return std::array<double, 3>{lo, hi, double(min_level)};
  };
  const auto s0 = finest_span();
  EXPECT_LT(s0[0], 0.5);
  EXPECT_GT(s0[1], 0.5);
  EXPECT_EQ(s0[2], 0.0);
  s.advance(0.6, 100000);  // the pulse moves to x = 1.1
  const auto s1 = finest_span();
  std::printf("AMR pulse: finest cells over [%.3f, %.3f] at t = 0, [%.3f, %.3f] at t = 0.6\n", s0[0], s0[1],
              s1[0], s1[1]);
  EXPECT_GT(s1[0], 0.6);  // coarsened behind
  EXPECT_LT(s1[0], 1.1);
  EXPECT_GT(s1[1], 1.1);  // refined ahead
  EXPECT_EQ(s1[2], 0.0);
  double peak = 0.0, x_peak = 0.0;
  s.for_each_cell([&](const AmrCell& c) {
    if (c[IDN] > peak) peak = c[IDN], x_peak = c.center[0];
  });
  // carried on the finest cells, the pulse keeps the height it keeps on the uniform block at their spacing
  Solver u(Grid::uniform({128, 32, 1}, a.box), options(), Boundaries::all(BoundaryKind::outflow));
  u.initialize(pulse);
  u.advance(0.6, 100000);
  double peak_u = 0.0;
  for (int i = 0; i < 128; ++i) peak_u = std::max(peak_u, u.conserved()(IDN, i, 16, 0));
  std::printf("AMR pulse: peak %.4f at x = %.3f, uniform 128 x 32 block: %.4f\n", peak, x_peak, peak_u);
  EXPECT_NEAR(peak, peak_u, 0.002 * peak_u);
  EXPECT_NEAR(x_peak, 1.1, 0.02);
}

// --- axisymmetric (x, r) forests -----------------------------------------------------------------

Boundaries axis_box(BoundaryKind outer) {
  Boundaries b = Boundaries::all(outer);
  b.side[1][0].kind = BoundaryKind::axis;
  return b;
}

AmrOptions axisymmetric_forest(int min_level, int max_level) {
  AmrOptions a;
  a.axisymmetric = true;
  a.trees = {2, 1, 1};
  a.box = {{{-0.5, 0.5}, {0, 0.5}, {-0.5, 0.5}}};
  a.min_level = min_level;
  a.max_level = max_level;
  return a;
}

// A forest at one level is the uniform axisymmetric block at its spacing: the same radii, radial-face
// weights, source and axis ghosts, so a smooth pressure bump centred on the axis (with a swirl, so
// that the swirl terms act) evolves as on Grid::axisymmetric to round-off (1e-12 relative after 20
// steps; measured 9e-16). Not bit for bit: the initial states are (sampled from the cell indices),
// but after one step a few dozen values differ in the last bit, mostly the x-momentum of neighbouring
// cells (an x-face flux), scattered over the patches' interiors; the planar one-level forest differs
// from Grid::uniform in the same way, so it is the row kernels on rows of 8 (patch) against 64 cells
// (block), not the axisymmetric terms.
TEST(AmrAxisymmetric, OneLevelForestIsTheUniformBlock) {
  AmrOptions a = axisymmetric_forest(2, 2);
  a.regrid_every = 0;
  const Boundaries b = axis_box(BoundaryKind::slip_wall);
  const int nx = 64, nr = 32;
  // of the cell's indices, not its centre (the patch's and the block's centres differ by round-off)
  auto init = [&](const Vec3& c) {
    const double x = (std::floor((c[0] + 0.5) * nx) + 0.5) / nx - 0.5,
                 r = (std::floor(c[1] * 2 * nr) + 0.5) / (2 * nr);
    const double r2 = x * x + r * r;
    return Primitive{1.0 + 0.3 * std::exp(-r2 / 0.02), {0.1, 0, 0.2 * r}, 1.0 + std::exp(-r2 / 0.01)};
  };
  AmrSolver s(a, options(), b);
  s.initialize(init);
  ASSERT_DOUBLE_EQ(s.finest_spacing(1), 0.5 / nr);
  Solver u(Grid::axisymmetric(nx, nr, {-0.5, 0.5}, {0.0, 0.5}), options(), b);
  u.initialize(init);
  for (int n = 0; n < 20; ++n) {
    const double dt = s.stable_dt();
    s.step(dt);
    u.step(dt);
  }
  double worst = 0.0;
  std::size_t differ = 0;
  s.for_each_cell([&](const AmrCell& c) {
    const int i = int(std::floor((c.center[0] + 0.5) * nx)), j = int(std::floor(c.center[1] * 2 * nr));
    for (int v = 0; v < kNumVars; ++v) {
      const double x = u.conserved()(v, i, j, 0);
      differ += c[v] != x;
      worst = std::max(worst, std::fabs(c[v] - x) / (std::fabs(x) + 1.0));
    }
  });
  std::printf("AMR axisymmetric one level vs uniform 64 x 32 block: %zu values differ, worst %.2e\n", differ,
              worst);
  EXPECT_LT(worst, 1e-12);
}

// Gas at rest on levels 1..3 with the axis and slip walls: the geometric source p / r_c balances
// the radial faces' p (r_lo - r_hi) / (r_c dr) in every cell and the coarse-fine faces carry the
// r-weighted means of equal fluxes, so the state moves only by round-off.
TEST(AmrAxisymmetric, GasAtRestStaysAtRest) {
  AmrOptions a = axisymmetric_forest(1, 3);
  a.regrid_every = 0;
  a.regions = {sphere({0.1, 0.0, 0}, 0.12)};
  AmrSolver s(a, options(), axis_box(BoundaryKind::slip_wall));
  const double rho = 1.2, p = 1e5;
  s.initialize([&](const Vec3&) { return Primitive{rho, {0, 0, 0}, p}; });
  ASSERT_EQ(s.stats().finest_level, 3);
  for (int n = 0; n < 40; ++n) s.step(s.stable_dt());
  double drho = 0.0, dp = 0.0, vmax = 0.0;
  const double c = std::sqrt(1.4 * p / rho);
  s.for_each_cell([&](const AmrCell& cell) {
    const double r = cell[IDN], vx = cell[IM1] / r, vr = cell[IM2] / r;
    const double pr = 0.4 * (cell[IEN] - 0.5 * r * (vx * vx + vr * vr));
    drho = std::max(drho, std::fabs(r / rho - 1.0));
    dp = std::max(dp, std::fabs(pr / p - 1.0));
    vmax = std::max(vmax, std::hypot(vx, vr) / c);
  });
  std::printf("AMR axisymmetric rest, levels 1..3, 40 steps: |drho|/rho %.2e, |dp|/p %.2e, |v|/c %.2e\n",
              drho, dp, vmax);
  EXPECT_LT(drho, 1e-12);
  EXPECT_LT(dp, 1e-12);
  EXPECT_LT(vmax, 1e-12);
}

// A blast on the axis in a closed box (axis, slip walls) on levels 1..3 regridding every other step:
// the per-radian mass and energy sum r_c dx dr U to round-off through the regrids (r-weighted
// restriction, prolongation about the cells' volume centroids, r-weighted refluxing).
TEST(AmrAxisymmetric, ConservedThroughRegrids) {
  AmrOptions a = axisymmetric_forest(1, 3);
  a.threshold = 0.05;
  a.regrid_every = 2;
  AmrSolver s(a, options(), axis_box(BoundaryKind::slip_wall));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e-3}; });
  s.deposit_energy({0, 0, 0}, 0.12, 1.0);
  const Totals t0 = s.totals();
  int changed = 0;
  long last = s.stats().leaves;
  for (int n = 0; n < 40; ++n) {
    s.step(s.stable_dt());
    changed += s.stats().leaves != last;
    last = s.stats().leaves;
  }
  const Totals t1 = s.totals();
  std::printf(
      "AMR axisymmetric conservation: 40 steps, %d regrids changed the forest, mass %.3e, energy %.3e\n",
      changed, t1.mass / t0.mass - 1.0, t1.energy / t0.energy - 1.0);
  EXPECT_GE(changed, 2);
  EXPECT_EQ(s.stats().finest_level, 3);
  EXPECT_NEAR(t1.mass / t0.mass, 1.0, 1e-13);
  EXPECT_NEAR(t1.energy / t0.energy, 1.0, 1e-13);
}

// The spherical Sedov blast (E = 1 J, rho = 1, p = 1e-5, t = 0.05) centred on the axis in (x, r), on
// levels 1..3 of 8^2 patches against the uniform axisymmetric block at the finest spacing (128 x 64,
// as Axisymmetric.AxisBlastFollowsSedov in tests/cfd): the radii within 0.5 % of each other, and of
// Sedov-Taylor within the 3 % of that test (~20 cells per radius).
TEST(AmrAxisymmetric, AxisBlastMatchesUniformBlockAndSedov) {
  const int n = 64;
  const double h = 0.5 / n, t_end = 0.05, p0 = 1e-5;
  Solver u(Grid::axisymmetric(2 * n, n, {-0.5, 0.5}, {0.0, 0.5}), options(), axis_box(BoundaryKind::outflow));
  u.initialize([&](const Vec3&) { return Primitive{1.0, {0, 0, 0}, p0}; });
  const DepositionSource src{{0, 0, 0}, {0, 0, 0}};
  deposit_energy(u, uniform_energy_field(u.grid(), 1.0 / (2 * M_PI), 3.5 * h, src), 1.0, src);
  u.advance(t_end, 100000);
  const double r_uniform = measured_shock_radius(u, {0, 0, 0}, 1.0);

  AmrOptions a = axisymmetric_forest(1, 3);
  a.threshold = 0.05;
  a.regrid_every = 2;
  a.regions = {sphere({0, 0, 0}, 4 * h)};
  AmrSolver s(a, options(), axis_box(BoundaryKind::outflow));
  s.initialize([&](const Vec3&) { return Primitive{1.0, {0, 0, 0}, p0}; });
  ASSERT_DOUBLE_EQ(s.finest_spacing(1), h);
  s.deposit_energy({0, 0, 0}, 3.5 * h, 1.0 / (2 * M_PI));
  const double e0 = s.totals().energy;
  double sum_cells = 0;
  const long steps = s.advance(t_end, 100000, [&] { sum_cells += double(s.stats().cells); });
  const double r_amr = measured_shock_radius(s, {0, 0, 0}, 1.0), exact = sedov_radius(1.0, 1.0, t_end);
  std::printf(
      "AMR axisymmetric Sedov: R = %.5f, uniform 128 x 64 R = %.5f (%+.3f %%), Sedov-Taylor %.5f "
      "(%+.2f %%), mean cells %.0f of %d\n",
      r_amr, r_uniform, 100 * (r_amr / r_uniform - 1), exact, 100 * (r_amr / exact - 1),
      sum_cells / double(steps), 2 * n * n);
  EXPECT_LT(std::fabs(r_amr / r_uniform - 1.0), 0.005);
  EXPECT_LT(std::fabs(r_amr / exact - 1.0), 0.03);
  EXPECT_NEAR(s.totals().energy / e0, 1.0, 1e-3);  // outflow sides: what the precursor carries out
}

// OpenMP over patches on an axisymmetric forest: the blast of ConservedThroughRegrids (the axis and slip
// walls) bit for bit the same on 1, 2 and 3 threads and nested.
TEST(AmrAxisymmetric, BitwiseIdenticalOn1To3Threads) {
  AmrOptions a = axisymmetric_forest(1, 3);
  a.threshold = 0.05;
  a.regrid_every = 2;
  check_threads(a, axis_box(BoundaryKind::slip_wall), 0.12, 24);
}

// Solid-body rotation w = Omega r with its centrifugal pressure p0 + rho Omega^2 r^2 / 2 (the uniform
// block's Axisymmetric.SolidBodyRotationIsAnEquilibrium) on levels 0..1 with the fine level over
// r in [0.125, 0.375]: the swirl source, the axis's odd swirl and the coarse-fine faces keep it steady
// to the discretisation's error: the spurious radial velocity after 2 ms stays below 1 % of Omega R,
// the block test's bound, and within twice what the uniform block at the coarse spacing makes, over
// all cells (1.18 m/s both, at the axis and the outer wall) and between them, where the band's
// coarse-fine faces are (measured 0.158 m/s against the block's 0.146).
TEST(AmrAxisymmetric, SolidBodyRotationAcrossLevels) {
  const double omega = 400.0, rho = 1.0, p0 = 1e5, R = 0.5;
  auto init = [&](const Vec3& x) {
    const double r = x[1];
    return Primitive{rho, {0, 0, omega * r}, p0 + 0.5 * rho * omega * omega * r * r};
  };
  Boundaries b = axis_box(BoundaryKind::slip_wall);
  AmrOptions a;
  a.axisymmetric = true;
  a.trees = {1, 4, 1};
  a.box = {{{0, 0.125}, {0, R}, {0, 1}}};
  a.min_level = 0;
  a.max_level = 1;
  a.regrid_every = 0;
  RefineRegion band;
  band.shape = RefineRegion::Shape::box;
  band.lo = {-1, 0.13, -1};
  band.hi = {1, 0.37, 2};
  a.regions = {band};
  AmrSolver s(a, options(), b);
  s.initialize(init);
  ASSERT_EQ(s.stats().finest_level, 1);
  s.advance(2e-3, 100000);
  // everywhere, and away from the axis and the outer wall (0.1 < r < 0.4: the band and its coarse-fine faces)
  double vr_amr = 0.0, vr_amr_off = 0.0;
  s.for_each_cell([&](const AmrCell& c) {
    const double v = std::fabs(c[IM2] / c[IDN]);
    vr_amr = std::max(vr_amr, v);
    if (c.center[1] > 0.1 && c.center[1] < 0.4) vr_amr_off = std::max(vr_amr_off, v);
  });
  Solver u(Grid::axisymmetric(8, 32, {0.0, 0.125}, {0.0, R}), options(), b);
  u.initialize(init);
  u.advance(2e-3, 100000);
  double vr_block = 0.0, vr_block_off = 0.0;
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 8; ++i) {
      const double v = std::fabs(u.primitive(i, j, 0).velocity[1]);
      vr_block = std::max(vr_block, v);
      if (std::fabs(u.grid().center(i, j, 0)[1] - 0.25) < 0.15) vr_block_off = std::max(vr_block_off, v);
    }
  std::printf(
      "AMR axisymmetric solid-body rotation: max |v_r| %.3f m/s on levels 0..1 (%.4f at 0.1 < r < 0.4), %.3f "
      "on "
      "the "
      "8 x 32 block (%.4f)\n",
      vr_amr, vr_amr_off, vr_block, vr_block_off);
  EXPECT_LT(vr_amr, 0.01 * omega * R);
  EXPECT_LT(vr_amr, 2.0 * vr_block);
  EXPECT_LT(vr_amr_off, 2.0 * vr_block_off);
}

// What the forest refuses: axisymmetric 3-D forests, the axis anywhere but y-lower at r = 0.
TEST(AmrAxisymmetric, RefusesBadCombinations) {
  AmrOptions a = axisymmetric_forest(0, 1);
  a.dim = 3;
  EXPECT_THROW(AmrSolver(a, options(), axis_box(BoundaryKind::outflow)), std::invalid_argument);
  a = axisymmetric_forest(0, 1);
  a.box[1] = {0.1, 0.5};
  EXPECT_THROW(AmrSolver(a, options(), axis_box(BoundaryKind::outflow)), std::invalid_argument);
  a = axisymmetric_forest(0, 1);
  a.axisymmetric = false;
  EXPECT_THROW(AmrSolver(a, options(), axis_box(BoundaryKind::outflow)), std::invalid_argument);
}

}  // namespace
}  // namespace beamride::cfd

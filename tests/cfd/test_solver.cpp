// Solver properties: stationary contacts, direction independence, thread independence, free-stream
// preservation on curvilinear blocks, robustness errors.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "core/cfd/solver.hpp"

namespace beamride::cfd {
namespace {

const std::array<std::array<double, 2>, 3> kUnitBox{{{0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}}};

SolverOptions options(Flux f, Reconstruction r, TimeScheme t = TimeScheme::ssp_rk2, int threads = 1) {
  SolverOptions o;
  o.flux = f;
  o.reconstruction = r;
  o.time = t;
  o.threads = threads;
  return o;
}

// AUSM-DV's pressure-weighted mass-flux splitting resolves a stationary contact exactly: with u = 0 and
// equal pressures on both sides every face flux is the pressure alone, so the density jump must stay
// where it is to round-off (1e-13: a few ulps of the unit pressure in the momentum update).
TEST(StationaryContact, AusmdvKeepsItSharp) {
  for (Reconstruction r : {Reconstruction::first_order, Reconstruction::muscl_characteristic}) {
    Solver s(Grid::uniform({100, 1, 1}, kUnitBox), options(Flux::ausmdv, r),
             Boundaries::all(BoundaryKind::outflow));
    s.initialize([](const Vec3& x) { return Primitive{x[0] < 0.5 ? 1.0 : 0.1, {0, 0, 0}, 1.0}; });
    s.advance(0.5, 100000);
    for (int i = 0; i < 100; ++i) {
      const Primitive q = s.primitive(i, 0, 0);
      EXPECT_NEAR(q.rho, i < 50 ? 1.0 : 0.1, 1e-13) << i;
      EXPECT_NEAR(q.velocity[0], 0.0, 1e-13) << i;
      EXPECT_NEAR(q.p, 1.0, 1e-13) << i;
    }
  }
}

// The same Sod problem along x, y and z: the Cartesian face frame is a permutation of the components, so
// the same arithmetic is done; the rows differ only in length (vector body vs. remainder of a loop),
// which may contract multiply-adds differently, hence a 1e-12 tolerance instead of bitwise equality.
TEST(Directions, SodAlongXYZAgrees) {
  for (Flux f : {Flux::ausmdv, Flux::hllc}) {
    std::vector<double> ref;
    for (int axis = 0; axis < 3; ++axis) {
      std::array<int, 3> cells{1, 1, 1};
      cells[axis] = 200;
      Solver s(Grid::uniform(cells, kUnitBox), options(f, Reconstruction::muscl_characteristic),
               Boundaries::all(BoundaryKind::outflow));
      s.initialize([axis](const Vec3& x) {
        return x[axis] < 0.5 ? Primitive{1.0, {0, 0, 0}, 1.0} : Primitive{0.125, {0, 0, 0}, 0.1};
      });
      s.advance(0.2, 100000);
      std::vector<double> prof;
      for (int m = 0; m < 200; ++m) {
        int c[3] = {0, 0, 0};
        c[axis] = m;
        const Primitive q = s.primitive(c[0], c[1], c[2]);
        prof.push_back(q.rho);
        prof.push_back(q.velocity[axis]);
        prof.push_back(q.p);
        for (int t = 0; t < 3; ++t) {
          if (t != axis) {
            EXPECT_EQ(q.velocity[t], 0.0);
          }
        }
      }
      if (axis == 0)
        ref = prof;
      else
        for (std::size_t n = 0; n < ref.size(); ++n)
          ASSERT_NEAR(prof[n], ref[n], 1e-12) << "axis " << axis << " " << n;
    }
  }
}

// A 3-D blast with oblique shocks (so the shock fix is active) on 1 and 2 threads: each thread owns a
// fixed k range and recomputes the fluxes of its first face plane, so the results must be bitwise equal.
// And on 2 threads asked for inside another parallel region (nesting off), where OpenMP gives the
// sweep a team of one: every plane must still be swept.
TEST(Threads, OneAndTwoThreadsIdentical) {
  for (Flux f : {Flux::ausmdv, Flux::hllc}) {
    std::vector<double> result[3];
    for (int run = 0; run < 3; ++run) {
      auto advance = [&] {
        Solver s(Grid::uniform({20, 18, 17}, kUnitBox),
                 options(f, Reconstruction::muscl_characteristic, TimeScheme::ssp_rk3, run == 0 ? 1 : 2),
                 Boundaries::all(BoundaryKind::slip_wall));
        s.initialize([](const Vec3& x) {
          const double r = norm(x - Vec3{0.4, 0.55, 0.5});
          return Primitive{1.0, {0.1, 0.0, -0.05}, r < 0.15 ? 50.0 : 0.1};
        });
        EXPECT_EQ(s.advance(1.0, 15), 15);
        result[run] = s.conserved().raw();
      };
      if (run < 2) {
        advance();
        continue;
      }
      const int levels = omp_get_max_active_levels();
      omp_set_max_active_levels(1);
#pragma omp parallel num_threads(2)
#pragma omp single
      try {  // nothing may leave the region
        advance();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "nested: " << e.what();
      }
      omp_set_max_active_levels(levels);
    }
    ASSERT_EQ(result[0].size(), result[1].size());
    EXPECT_TRUE(result[0] == result[1]) << "results differ between 1 and 2 threads";
    ASSERT_EQ(result[0].size(), result[2].size());
    EXPECT_TRUE(result[0] == result[2]) << "results differ on 2 threads inside another parallel region";
  }
}

// A distorted curvilinear block: nodes moved by smooth sinusoids. Face area vectors are half cross
// products of the diagonals, so the six of a cell sum to zero identically and a uniform flow must stay
// uniform to round-off (1e-12 relative after 20 steps of a state of order one).
TEST(Curvilinear, FreeStreamPreservation) {
  const int ni = 12, nj = 10, nk = 8;
  std::vector<Vec3> nodes;
  for (int k = 0; k <= nk; ++k)
    for (int j = 0; j <= nj; ++j)
      for (int i = 0; i <= ni; ++i) {
        const double x = double(i) / ni, y = double(j) / nj, z = double(k) / nk;
        const double pi = std::numbers::pi;
        nodes.push_back({x + 0.04 * std::sin(2 * pi * y) * std::sin(2 * pi * z),
                         y + 0.05 * std::sin(2 * pi * x) * std::cos(pi * z),
                         z + 0.03 * std::sin(2 * pi * (x + y))});
      }
  const Primitive free{1.2, {0.9, -0.4, 0.3}, 1.0};
  Boundaries b = Boundaries::all(BoundaryKind::inflow);
  for (auto& d : b.side)
    for (auto& s : d) s.inflow = free;
  for (Flux f : {Flux::ausmdv, Flux::hllc})
    for (Reconstruction r : {Reconstruction::muscl_characteristic, Reconstruction::muscl_primitive}) {
      Solver s(Grid::curvilinear({ni, nj, nk}, nodes), options(f, r), b);
      s.initialize([&](const Vec3&) { return free; });
      s.advance(10.0, 20);
      double dev = 0.0;
      for (int k = 0; k < nk; ++k)
        for (int j = 0; j < nj; ++j)
          for (int i = 0; i < ni; ++i) {
            const Primitive q = s.primitive(i, j, k);
            dev = std::max({dev, std::fabs(q.rho - free.rho), std::fabs(q.p - free.p)});
            for (int m = 0; m < 3; ++m) dev = std::max(dev, std::fabs(q.velocity[m] - free.velocity[m]));
          }
      EXPECT_LT(dev, 1e-12) << to_string(f) << " " << to_string(r);
    }
}

// The curvilinear path on an undistorted block reproduces the Cartesian fast path (same fluxes in a
// rotated frame): 1e-12 absolute on a Sod problem.
TEST(Curvilinear, MatchesCartesianOnUniformNodes) {
  const int n = 64;
  std::vector<Vec3> nodes;
  for (int i = 0; i <= n; ++i) nodes.push_back({double(i) / n, 0.0, 0.0});
  for (int j = 1; j <= 1; ++j)
    for (int i = 0; i <= n; ++i) nodes.push_back({double(i) / n, 1.0, 0.0});
  std::vector<Vec3> all = nodes;
  for (const Vec3& p : nodes) all.push_back({p[0], p[1], 1.0});
  auto init = [](const Vec3& x) {
    return x[0] < 0.5 ? Primitive{1.0, {0, 0, 0}, 1.0} : Primitive{0.125, {0, 0, 0}, 0.1};
  };
  Solver c(Grid::uniform({n, 1, 1}, kUnitBox), options(Flux::ausmdv, Reconstruction::muscl_characteristic),
           Boundaries::all(BoundaryKind::outflow));
  Solver v(Grid::curvilinear({n, 1, 1}, all), options(Flux::ausmdv, Reconstruction::muscl_characteristic),
           Boundaries::all(BoundaryKind::outflow));
  c.initialize(init);
  v.initialize(init);
  c.advance(0.15, 1000);
  v.advance(0.15, 1000);
  EXPECT_EQ(c.steps(), v.steps());
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(c.primitive(i, 0, 0).rho, v.primitive(i, 0, 0).rho, 1e-12);
    EXPECT_NEAR(c.primitive(i, 0, 0).velocity[0], v.primitive(i, 0, 0).velocity[0], 1e-12);
  }
}

// Periodic boundaries and smooth-flow accuracy: a density wave advected once around a periodic box
// (u = 1, p = 1) returns to its start. Mass is conserved to round-off (1e-13), and the L1 error of the
// MUSCL schemes converges at second order away from extrema (minmod clips the two extrema, so the
// observed order over 32 -> 128 cells is above 1.5; measured in docs/cfd.md), first order at ~1.
TEST(Periodic, AdvectedWaveReturnsAndConverges) {
  for (Reconstruction r : {Reconstruction::first_order, Reconstruction::muscl_characteristic}) {
    double err[2];
    int m = 0;
    for (int n : {32, 128}) {
      Solver s(Grid::uniform({n, 1, 1}, kUnitBox), options(Flux::ausmdv, r, TimeScheme::ssp_rk3),
               Boundaries::all(BoundaryKind::periodic));
      auto rho = [](double x) { return 1.0 + 0.2 * std::sin(2 * std::numbers::pi * x); };
      s.initialize([&](const Vec3& x) { return Primitive{rho(x[0]), {1.0, 0, 0}, 1.0}; });
      const double m0 = s.totals().mass;
      s.advance(1.0, 100000);
      EXPECT_NEAR(s.totals().mass, m0, 1e-13);
      double e = 0.0;
      for (int i = 0; i < n; ++i) {
        // exact cell average of the initial wave
        const double a = double(i) / n, b = double(i + 1) / n, k = 2 * std::numbers::pi;
        const double avg = 1.0 + 0.2 * (std::cos(k * a) - std::cos(k * b)) / (k * (b - a));
        e += std::fabs(s.primitive(i, 0, 0).rho - avg) / n;
      }
      err[m++] = e;
    }
    const double order = std::log2(err[0] / err[1]) / 2.0;
    std::printf("periodic wave %s: L1(32)=%.3e L1(128)=%.3e order=%.2f\n", to_string(r).c_str(), err[0],
                err[1], order);
    EXPECT_GT(order, r == Reconstruction::first_order ? 0.8 : 1.5) << to_string(r);
  }
}

// Robustness: a non-physical state is an error that names the cell, the time and the values.
TEST(Robustness, NegativePressureIsAnErrorNamingTheCell) {
  Solver s(Grid::uniform({10, 1, 1}, kUnitBox), options(Flux::ausmdv, Reconstruction::first_order),
           Boundaries::all(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
  s.conserved()(IEN, 7, 0, 0) = -1.0;
  try {
    s.advance(1.0, 10);
    FAIL() << "no error";
  } catch (const SolverError& e) {
    EXPECT_EQ(e.cell(), (std::array<int, 3>{7, 0, 0}));
    EXPECT_NE(std::string(e.what()).find("cell (7, 0, 0)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t = 0"), std::string::npos) << e.what();
    EXPECT_EQ(e.conserved()[IEN], -1.0);
  }
  // NaN
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
  s.conserved()(IDN, 3, 0, 0) = std::nan("");
  EXPECT_THROW(s.advance(1.0, 10), SolverError);
}

TEST(Robustness, CollapsingTimeStepIsAnError) {
  Solver s(Grid::uniform({20, 1, 1}, kUnitBox), options(Flux::hllc, Reconstruction::first_order),
           Boundaries::all(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
  s.advance(1.0, 1);
  // the sound speed jumps by 1e8: the next CFL step is 1e-8 of the first
  s.conserved()(IEN, 5, 0, 0) = 1e16;
  EXPECT_THROW(s.advance(1.0, 1), SolverError);
}

// fill_ghost_cells with GhostSides fills the marked sides' ghosts as the full fill does and leaves the
// others' as they were (a forest's cut-cell window fills only its sides on the box after the first
// stage: docs/cfd.md, "Adaptive refinement").
TEST(Boundaries, GhostSidesFillOnlyTheMarkedSides) {
  const Grid g = Grid::uniform({6, 5, 4}, {{{0, 1}, {0, 1}, {0, 1}}});
  const Extent& e = g.extent();
  Field w(e, kNumVars, -7.0);  // the ghosts' stale value
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i)
        for (int v = 0; v < kNumVars; ++v) w(v, i, j, k) = 1.0 + v + 0.1 * i + 0.01 * j + 0.001 * k;
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[2][1].kind = BoundaryKind::slip_wall;
  Field all = w, some = w;
  fill_ghost_cells(g, b, 1.4, all, 1);
  GhostSides sides{};
  sides[0][0] = sides[2][1] = true;
  fill_ghost_cells(g, b, 1.4, some, 1, 3, &sides);
  const auto inside = [&](int i, int n) { return i >= 0 && i < n; };
  long filled = 0, kept = 0;
  for (int k = -e.ng; k < e.nk + e.ng; ++k)
    for (int j = -e.ng; j < e.nj + e.ng; ++j)
      for (int i = -e.ng; i < e.ni + e.ng; ++i) {
        const bool in[3] = {inside(i, e.ni), inside(j, e.nj), inside(k, e.nk)};
        if (in[0] + in[1] + in[2] < 2) continue;  // edges and corners: either fill's order
        const bool marked = (!in[0] && i < 0) || (!in[2] && k >= e.nk);
        const bool interior = in[0] && in[1] && in[2];
        for (int v = 0; v < kNumVars; ++v) {
          if (interior || marked)
            ASSERT_EQ(some(v, i, j, k), all(v, i, j, k)) << i << " " << j << " " << k;
          else
            ASSERT_EQ(some(v, i, j, k), -7.0) << i << " " << j << " " << k;
        }
        filled += marked, kept += !interior && !marked;
      }
  EXPECT_EQ(filled, long(e.ng) * (e.nj * e.nk + e.ni * e.nj));
  EXPECT_GT(kept, 0);
}

// An inflow side with a profile: each ghost takes the profile's state at its face's centre (both layers
// the same face's), the other sides as before; without the profile the side's fixed state.
TEST(Boundaries, InflowProfileGivesEachFaceItsState) {
  const Grid g = Grid::uniform({6, 5, 1}, {{{0, 3}, {0, 1}, {0, 0.5}}});
  const Extent& e = g.extent();
  Field w(e, kNumVars, 1.0);
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[1][0] = BoundarySide(BoundaryKind::inflow, Primitive{2.0, {0, 1, 0}, 3.0});
  std::vector<Vec3> asked;
  b.side[1][0].inflow_profile = [&](const Vec3& x) {
    asked.push_back(x);
    return Primitive{1.0 + x[0], {0.0, 2.0 + x[0], 0.0}, 1.0 + x[2]};
  };
  fill_ghost_cells(g, b, 1.4, w, 1);
  for (int layer = 1; layer <= e.ng; ++layer)
    for (int i = 0; i < e.ni; ++i) {
      const double xf = (i + 0.5) * 0.5;  // the face centre (x_i, 0, 0.25)
      EXPECT_DOUBLE_EQ(w(IDN, i, -layer, 0), 1.0 + xf);
      EXPECT_DOUBLE_EQ(w(IVY, i, -layer, 0), 2.0 + xf);
      EXPECT_DOUBLE_EQ(w(IPR, i, -layer, 0), 1.25);
    }
  for (const Vec3& x : asked) EXPECT_NEAR(x[1], 0.0, 1e-15);  // on the side's plane
  b.side[1][0].inflow_profile = nullptr;
  fill_ghost_cells(g, b, 1.4, w, 1);
  EXPECT_EQ(w(IDN, 2, -1, 0), 2.0);
  EXPECT_EQ(w(IVY, 2, -2, 0), 1.0);
}

}  // namespace
}  // namespace beamride::cfd

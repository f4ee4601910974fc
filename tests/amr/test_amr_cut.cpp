// Cut-cell walls on the forest (docs/cfd.md, "Adaptive refinement", cut-cell walls): a forest of one
// level against the uniform block with the same body (the windows' geometry, image states and
// redistribution are the block's), a gas at rest around a body with coarse-fine faces, conservation and
// the wall impulse through regrids, and what the body's design rule refuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/cfd/exact_flows.hpp"
#include "core/cfd/solver.hpp"
#include "tests/amr/cut_bodies.hpp"

namespace beamride::cfd {
namespace {

// The forest's cells against the block's at the same spacing: the largest difference relative to
// |value| + 1, and how many cells' fluid fractions differ by more than 1e-12.
struct BlockDifference {
  double worst = 0.0;
  std::size_t kappa = 0, cells = 0;
};
BlockDifference compare_to_block(const AmrSolver& s, const Solver& u, const Grid& g,
                                 const std::array<double, 2>& x0, const std::array<double, 2>& y0) {
  const Extent& e = g.extent();
  const CutCellGeometry* cut = u.body()->cut_cells();
  BlockDifference r;
  s.for_each_cell([&](const AmrCell& c) {
    const int i = int(std::floor((c.center[0] - x0[0]) / (x0[1] - x0[0]) * e.ni)),
              j = int(std::floor((c.center[1] - y0[0]) / (y0[1] - y0[0]) * e.nj));
    const std::size_t q = e.index(i, j, 0);
    r.kappa += std::fabs(c.kappa - cut->kappa()[q]) > 1e-12;
    ++r.cells;
    if (cut->kappa()[q] == 0.0) return;  // solid: no state to compare
    for (int v = 0; v < kNumVars; ++v) {
      const double x = u.conserved()(v, i, j, 0);
      r.worst = std::max(r.worst, std::fabs(c[v] - x) / (std::fabs(x) + 1.0));
    }
  });
  return r;
}

// Steps the forest and the block together with the forest's stable step (the block's must agree to
// round-off), each one's wall impulse summed.
struct Impulses {
  Vec3 forest{0, 0, 0}, block{0, 0, 0};
};
Impulses step_together(AmrSolver& s, Solver& u, int steps) {
  Impulses r;
  for (int n = 0; n < steps; ++n) {
    const double dt = s.stable_dt();
    EXPECT_NEAR(u.stable_dt() / dt, 1.0, 1e-12);
    s.step(dt);
    u.step(dt);
    r.forest = r.forest + dt * s.wall_load().force;
    r.block = r.block + dt * u.wall_load().force;
  }
  return r;
}

// A one-level forest with a body equals the uniform block with the same body at its spacing (20 steps
// of subsonic flow past it): the windows hold the block's geometry, image states and redistribution over
// every patch's cells. The tolerance is the bodiless one-level forest's (1e-12 relative,
// AmrAxisymmetric.OneLevelForestIsTheUniformBlock): the row kernels on rows of 8 against 64 cells, and
// the window's cell centres, which differ from the block's by round-off.
TEST(AmrCutCell, OneLevelForestIsTheUniformBlockPlanarCylinder) {
  AmrOptions a;
  a.box = {{{0, 1}, {0, 1}, {0, 1}}};
  a.min_level = a.max_level = 3;
  a.regrid_every = 0;
  const Boundaries b = Boundaries::all(BoundaryKind::outflow);
  const SolidShape body = body_ball({0.47, 0.52, 0}, 0.17, true);
  const Primitive q{1.0, {0.6, 0.1, 0}, 1.0};
  AmrSolver s(a, cut_options(), b);
  s.initialize([&](const Vec3&) { return q; });
  s.set_body(body);
  const AmrStats st = s.stats();
  ASSERT_EQ(st.leaves, 64);
  EXPECT_GT(st.cut_cells, 40);
  EXPECT_GT(st.small_cells, 0);
  const Grid g = Grid::uniform({64, 64, 1}, a.box);
  Solver u(g, cut_options(), b);
  u.initialize([&](const Vec3&) { return q; });
  u.set_body(body);
  const Impulses im = step_together(s, u, 20);
  ForceMoment fa, fb;
  fa.force = im.forest;
  fb.force = im.block;
  const BlockDifference d = compare_to_block(s, u, g, a.box[0], a.box[1]);
  std::printf(
      "AMR cut cells, planar cylinder, one level vs 64 x 64 block: worst %.2e, %zu of %zu kappa differ; "
      "impulse x %.6e vs %.6e\n",
      d.worst, d.kappa, d.cells, fa.force[0], fb.force[0]);
  EXPECT_EQ(d.kappa, 0u);
  EXPECT_LT(d.worst, 1e-12);
  EXPECT_NEAR(fa.force[0], fb.force[0], 1e-12 * std::fabs(fb.force[0]));
  EXPECT_NEAR(fa.force[1], fb.force[1], 1e-12 * std::fabs(fb.force[0]));
  EXPECT_NEAR(s.totals().mass / u.totals().mass, 1.0, 1e-13);
}

// The same on an axisymmetric forest with a sphere on the axis (its cut cells touch the axis, where
// the windows' sides are the box's and take the axis condition).
TEST(AmrCutCell, OneLevelForestIsTheUniformBlockSphereOnTheAxis) {
  AmrOptions a;
  a.axisymmetric = true;
  a.trees = {2, 1, 1};
  a.box = {{{-0.5, 0.5}, {0, 0.5}, {-0.5, 0.5}}};
  a.min_level = a.max_level = 2;
  a.regrid_every = 0;
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[1][0].kind = BoundaryKind::axis;
  const SolidShape body = body_ball({0.031, 0, 0}, 0.137, false);
  const Primitive q{1.0, {0.5, 0, 0}, 1.0};
  AmrSolver s(a, cut_options(), b);
  s.initialize([&](const Vec3&) { return q; });
  s.set_body(body);
  EXPECT_GT(s.stats().cut_cells, 15);
  const Grid g = Grid::axisymmetric(64, 32, {-0.5, 0.5}, {0.0, 0.5});
  Solver u(g, cut_options(), b);
  u.initialize([&](const Vec3&) { return q; });
  u.set_body(body);
  const Impulses im = step_together(s, u, 20);
  const double ia = im.forest[0], ib = im.block[0];
  const BlockDifference d = compare_to_block(s, u, g, a.box[0], a.box[1]);
  std::printf(
      "AMR cut cells, sphere on the axis, one level vs 64 x 32 block: worst %.2e, %zu of %zu kappa "
      "differ; axial impulse %.6e vs %.6e\n",
      d.worst, d.kappa, d.cells, ia, ib);
  EXPECT_EQ(d.kappa, 0u);
  EXPECT_LT(d.worst, 1e-12);
  EXPECT_NEAR(ia, ib, 1e-12 * std::fabs(ib));
}

// The same in 3-D (p8est) with a sphere off the lattice, 32^3 cells, 10 steps.
TEST(AmrCutCell, OneLevelForestIsTheUniformBlockSphere3d) {
  AmrOptions a;
  a.dim = 3;
  a.box = {{{0, 1}, {0, 1}, {0, 1}}};
  a.min_level = a.max_level = 2;
  a.regrid_every = 0;
  const Boundaries b = Boundaries::all(BoundaryKind::outflow);
  const SolidShape body = body_ball({0.47, 0.52, 0.49}, 0.2, false);
  const Primitive q{1.0, {0.6, 0.1, -0.05}, 1.0};
  AmrSolver s(a, cut_options(), b);
  s.initialize([&](const Vec3&) { return q; });
  s.set_body(body);
  EXPECT_GT(s.stats().cut_cells, 300);
  const Grid g = Grid::uniform({32, 32, 32}, a.box);
  Solver u(g, cut_options(), b);
  u.initialize([&](const Vec3&) { return q; });
  u.set_body(body);
  const Impulses im = step_together(s, u, 10);
  const Vec3 ia = im.forest, ib = im.block;
  const Extent& e = g.extent();
  const CutCellGeometry* cut = u.body()->cut_cells();
  double worst = 0.0;
  std::size_t kappa = 0;
  s.for_each_cell([&](const AmrCell& c) {
    const int i = int(std::floor(c.center[0] * 32)), j = int(std::floor(c.center[1] * 32)),
              k = int(std::floor(c.center[2] * 32));
    const std::size_t x = e.index(i, j, k);
    kappa += std::fabs(c.kappa - cut->kappa()[x]) > 1e-12;
    if (cut->kappa()[x] == 0.0) return;
    for (int v = 0; v < kNumVars; ++v)
      worst = std::max(
          worst, std::fabs(c[v] - u.conserved()(v, i, j, k)) / (std::fabs(u.conserved()(v, i, j, k)) + 1.0));
  });
  std::printf(
      "AMR cut cells, 3-D sphere, one level vs 32^3 block: worst %.2e, %zu kappa differ; impulse x %.6e vs "
      "%.6e\n",
      worst, kappa, ia[0], ib[0]);
  EXPECT_EQ(kappa, 0u);
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(ia[0], ib[0], 1e-12 * std::fabs(ib[0]));
}

// A one-level forest whose windows are trimmed (a cylinder centred on a patch corner, its surface
// crossing only a corner of the patches beside the ones it cuts through: their windows are the near
// cells' box grown by 9, not the whole patch, and read placeholders beyond it) still equals the uniform
// block: the patch cells outside the window run as bodiless ones, as the block's far cells do. The
// tolerance is the test above's.
TEST(AmrCutCell, TrimmedWindowsAreTheUniformBlock) {
  AmrOptions a;
  a.box = {{{0, 1}, {0, 1}, {0, 1}}};
  a.min_level = a.max_level = 3;
  a.regrid_every = 0;
  const Boundaries b = Boundaries::all(BoundaryKind::outflow);
  const SolidShape body = body_ball({0.5, 0.5, 0}, 0.2, true);
  const Primitive q{1.0, {0.5, -0.2, 0}, 1.0};
  AmrSolver s(a, cut_options(), b);
  s.initialize([&](const Vec3&) { return q; });
  s.set_body(body);
  const AmrStats st = s.stats();
  // the whole-patch window of a patch away from the box's sides: (8 + 2 * 9)^2 cells
  std::printf(
      "AMR cut cells, trimmed windows: %ld of %ld windows trimmed, %.0f cells a window (whole: 676)\n",
      st.trimmed_windows, st.cut_patches, double(st.window_cells) / double(st.cut_patches));
  ASSERT_GT(st.trimmed_windows, 4);
  ASSERT_LT(double(st.window_cells), 0.9 * 676.0 * double(st.cut_patches));
  const Grid g = Grid::uniform({64, 64, 1}, a.box);
  Solver u(g, cut_options(), b);
  u.initialize([&](const Vec3&) { return q; });
  u.set_body(body);
  const Impulses im = step_together(s, u, 20);
  const double ia = im.forest[1], ib = im.block[1];
  const BlockDifference d = compare_to_block(s, u, g, a.box[0], a.box[1]);
  std::printf(
      "AMR cut cells, trimmed windows vs 64 x 64 block: worst %.2e, %zu kappa differ; impulse y %.6e vs "
      "%.6e\n",
      d.worst, d.kappa, ia, ib);
  EXPECT_EQ(d.kappa, 0u);
  EXPECT_LT(d.worst, 1e-12);
  EXPECT_NEAR(ia, ib, 1e-12 * std::fabs(ib));
}

// The body's tag on a forest of levels 0..4 at rest (patches of 8, so only the tag refines): a box is
// at max_level when its cells grown by the window's reach (kWindow = 9 cells per direction) hold a near
// cell (centre within kGeometryReach = 5 cells of the surface). A quadtree refines whole families, so
// the max_level patches come in families of 2 x 2 (16 cells a side), each tagged as one box: every cell
// within 5 + 9 - 1 cells of the surface is at max_level (walk 9 cells along the normal and round to the
// lattice: within 4 + sqrt(2)/2 < 5), the nearest cell of every max_level family lies within
// 5 + 9 sqrt(2) = 17.7 cells of the surface and its farthest within 5 + (9 + 15) sqrt(2) = 38.9; the
// whole-patch windows' tag pinned every family whose box came within 5 + (7 + 9) sqrt(2) = 27.6 cells
// (docs/cfd.md, "Adaptive refinement", cut-cell walls).
TEST(AmrCutCell, BodyTagIsTheWindowsBand) {
  AmrOptions a;
  a.box = {{{0, 1}, {0, 1}, {0, 1}}};
  a.min_level = 0;
  a.max_level = 4;  // 128 cells of 1/128 at max_level
  a.regrid_every = 0;
  const SolidShape body = body_ball({0.43, 0.55, 0}, 0.17, true);
  AmrSolver s(a, cut_options(), Boundaries::all(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
  s.set_body(body);
  const double h = 1.0 / 128;
  double farthest = 0.0, coarse_nearest = 1e9;
  std::map<std::pair<int, int>, double> family_nearest;  // per family of max_level patches: its nearest cell
  long fine = 0;
  s.for_each_cell([&](const AmrCell& c) {
    const double dist = body.distance(c.center) / h;
    if (c.level != a.max_level) {
      coarse_nearest = std::min(coarse_nearest, dist);
      return;
    }
    ++fine;
    farthest = std::max(farthest, dist);
    const std::pair<int, int> key{int(c.center[0] / (16 * h)), int(c.center[1] / (16 * h))};
    const auto it = family_nearest.find(key);
    family_nearest[key] = it == family_nearest.end() ? dist : std::min(it->second, dist);
  });
  double band = 0.0;
  for (const auto& [key, nearest] : family_nearest) band = std::max(band, nearest);
  std::printf(
      "AMR body tag, 2-D, patches of 8: max_level families' nearest cell within %.2f cells, farthest cell "
      "%.2f, coarser cells from %.2f cells; %ld cells at max_level of %d\n",
      band, farthest, coarse_nearest, fine, 128 * 128);
  ASSERT_LT(coarse_nearest, 1e8) << "some cells coarser than max_level";
  EXPECT_GT(coarse_nearest, 5.0 + 9.0 - 1.0);
  EXPECT_LE(band, 5.0 + 9.0 * std::sqrt(2.0));
  EXPECT_LT(band, 5.0 + 16.0 * std::sqrt(2.0));  // the whole-patch windows' bound
  EXPECT_LE(farthest, 5.0 + 24.0 * std::sqrt(2.0));
}

// Gas at rest around a body on levels 1..3 (the body's patches at 3, a region at 3 elsewhere, so that
// coarse-fine faces exist): the apertures close every cell exactly (the wall's area vector from the
// divergence theorem), the wall pressure of a gas at rest is its pressure, and the coarse-fine faces
// carry equal fluxes, so the state moves only by round-off (the block's own test of rest,
// CutCell.GasAtRest, holds it to 1e-12 as well).
void check_rest_with_body(bool axisymmetric) {
  AmrOptions a;
  a.axisymmetric = axisymmetric;
  a.trees = {2, 1, 1};
  a.box = {{{-1, 1}, {0, 1}, {-0.5, 0.5}}};
  a.min_level = 1;
  a.max_level = 3;
  a.regrid_every = 0;
  Boundaries b = Boundaries::all(BoundaryKind::slip_wall);
  if (axisymmetric) b.side[1][0].kind = BoundaryKind::axis;
  const double rho = 1.2, p = 1e5;
  AmrSolver s(a, cut_options(), b);
  s.initialize([&](const Vec3&) { return Primitive{rho, {0, 0, 0}, p}; });
  s.set_body(body_ball({-0.4, axisymmetric ? 0.0 : 0.45, 0}, 0.13, !axisymmetric));
  const AmrStats st = s.stats();
  ASSERT_EQ(st.finest_level, 3);
  int levels = 0;
  s.for_each_cell([&](const AmrCell& c) { levels |= 1 << c.level; });
  ASSERT_EQ(levels, 0b1110) << "levels 1, 2 and 3 present";
  for (int n = 0; n < 40; ++n) s.step(s.stable_dt());
  double drho = 0.0, dp = 0.0, vmax = 0.0;
  const double c = std::sqrt(1.4 * p / rho);
  s.for_each_cell([&](const AmrCell& cell) {
    if (cell.kappa == 0.0) return;
    const double r = cell[IDN], vx = cell[IM1] / r, vr = cell[IM2] / r;
    const double pr = 0.4 * (cell[IEN] - 0.5 * r * (vx * vx + vr * vr));
    drho = std::max(drho, std::fabs(r / rho - 1.0));
    dp = std::max(dp, std::fabs(pr / p - 1.0));
    vmax = std::max(vmax, std::hypot(vx, vr) / c);
  });
  std::printf(
      "AMR cut cells at rest (%s), levels 1..3, %ld cut cells, 40 steps: |drho|/rho %.2e, |dp|/p %.2e, "
      "|v|/c %.2e\n",
      axisymmetric ? "axisymmetric" : "planar", st.cut_cells, drho, dp, vmax);
  EXPECT_LT(drho, 1e-12);
  EXPECT_LT(dp, 1e-12);
  EXPECT_LT(vmax, 1e-12);
}
TEST(AmrCutCell, GasAtRestStaysAtRestPlanar) {
  check_rest_with_body(false);
}
TEST(AmrCutCell, GasAtRestStaysAtRestAxisymmetric) {
  check_rest_with_body(true);
}

// Two pressure bumps in a closed box, 40 steps: one on a cylinder, which pushes it, one far from it,
// whose waves move the refinement (the body's patches stay). The box walls lie 16 coarse cells or more
// from the bumps, so that they see the ambient pressure on both sides (in a box half as large, with the
// walls 7 coarse cells from the bumps, the numerical precursors of the waves reached them and moved the
// bodiless forest's momentum by 1.4e-11 in 40 steps).
struct BumpRun {
  double mass, energy;     // relative changes
  Vec3 residual, impulse;  // fluid momentum + impulse on the body (from rest: 0), the impulse
  int changed;             // regrids that changed the forest
  double time;
};
BumpRun run_bumps(int min_level, int regrid_every, int threads = 1, std::vector<double>* state = nullptr) {
  AmrOptions a;
  a.trees = {4, 2, 1};
  a.box = {{{-2, 2}, {-0.5, 1.5}, {0, 1}}};
  a.min_level = min_level;
  a.max_level = 3;
  a.regrid_every = regrid_every;
  a.threshold = 0.01;
  SolverOptions o = cut_options();
  o.threads = threads;
  AmrSolver s(a, o, Boundaries::all(BoundaryKind::slip_wall));
  auto bump = [](const Vec3& x, double x0, double y0) {
    return std::exp(-((x[0] - x0) * (x[0] - x0) + (x[1] - y0) * (x[1] - y0)) / 0.0025);
  };
  s.initialize([&](const Vec3& x) {
    return Primitive{1.0, {0, 0, 0}, 1.0 + 0.5 * bump(x, -0.38, 0.53) + 0.5 * bump(x, 0.55, 0.5)};
  });
  RigidMotion m;
  m.center = {-0.5, 0.5, 0};
  s.set_body(body_ball({-0.5, 0.5, 0}, 0.1, true), m);
  const Totals t0 = s.totals();
  BumpRun r{};
  for (int n = 0; n < 40; ++n) {
    const double dt = s.stable_dt();
    const long before = s.stats().leaves;
    s.step(dt);
    r.changed += s.stats().leaves != before;
    r.impulse = r.impulse + dt * s.wall_load().force;
  }
  const Totals t1 = s.totals();
  r.mass = t1.mass / t0.mass - 1.0;
  r.energy = t1.energy / t0.energy - 1.0;
  r.residual = t1.momentum + r.impulse;
  r.time = s.time();
  if (state)
    s.for_each_cell([&](const AmrCell& c) {
      for (int v = 0; v < kNumVars; ++v) state->push_back(c[v]);
    });
  std::printf(
      "AMR cut cells, bumps beside a cylinder, levels %d..3, 40 steps, %d regrids changed the forest: "
      "mass %.2e, energy %.2e, momentum + impulse (%.2e, %.2e) of impulse (%.3e, %.3e)\n",
      min_level, r.changed, r.mass, r.energy, r.residual[0], r.residual[1], r.impulse[0], r.impulse[1]);
  return r;
}

// Levels 1..3 regridding every other step: mass and energy to round-off, and the fluid's momentum
// changes by minus the impulse on the body, to round-off of the box walls' ambient pressure times their
// area and the time.
TEST(AmrCutCell, ConservedThroughRegridsAroundABody) {
  const BumpRun r = run_bumps(1, 2);
  EXPECT_GE(r.changed, 1);
  EXPECT_NEAR(r.mass, 0.0, 1e-13);
  EXPECT_NEAR(r.energy, 0.0, 1e-13);
  ASSERT_GT(std::fabs(r.impulse[0]), 1e-4);  // the bump pushed the body
  EXPECT_NEAR(r.residual[0], 0.0, 1e-13 * 2.0 * r.time);
  EXPECT_NEAR(r.residual[1], 0.0, 1e-13 * 4.0 * r.time);
}

// The same on one level (no coarse-fine face).
TEST(AmrCutCell, MomentumChangesByTheWallImpulse) {
  const BumpRun r = run_bumps(3, 0);
  EXPECT_NEAR(r.mass, 0.0, 1e-13);
  EXPECT_NEAR(r.energy, 0.0, 1e-13);
  ASSERT_GT(std::fabs(r.impulse[0]), 1e-4);
  EXPECT_NEAR(r.residual[0], 0.0, 1e-13 * 2.0 * r.time);
  EXPECT_NEAR(r.residual[1], 0.0, 1e-13 * 4.0 * r.time);
}

// The solid deeper than the body's tag (more than kGeometryReach + kWindow finest cells inside) may lie on
// any level: a cylinder of radius 0.7 (45 finest cells) with a pressure bump beside it, levels 0..3,
// regridding every other step, 40 steps. Its core coarsens, and the fluid is bitwise the run whose core a
// region keeps at max_level (nothing the fluid reads reaches that deep), the wall impulse too; mass to
// round-off. Before the core was tagged with the band, every solid cell at max_level.
struct CoreRun {
  std::map<std::array<double, 3>, std::array<double, kNumVars>> fluid;  // (level, x, y) -> u
  Vec3 impulse{0, 0, 0};
  double mass = 0.0;
  long solid_cells = 0, coarse_solid = 0, leaves = 0, cells = 0;
};
CoreRun run_core(bool region) {
  AmrOptions a;
  a.trees = {4, 2, 1};
  a.box = {{{-2, 2}, {-1, 1}, {0, 1}}};
  a.min_level = 0;
  a.max_level = 3;
  a.regrid_every = 2;
  a.threshold = 0.01;
  if (region) {
    RefineRegion core;
    core.center = {0, 0, 0};
    core.radius = 0.3;
    a.regions.push_back(core);
  }
  AmrSolver s(a, cut_options(), Boundaries::all(BoundaryKind::slip_wall));
  s.initialize([&](const Vec3& x) {
    const double r2 = (x[0] - 0.85) * (x[0] - 0.85) + x[1] * x[1];
    return Primitive{1.0, {0, 0, 0}, 1.0 + 0.5 * std::exp(-r2 / 0.0025)};
  });
  s.set_body(body_ball({0, 0, 0}, 0.7, true));
  const double m0 = s.totals().mass;
  CoreRun r;
  for (int n = 0; n < 40; ++n) {
    const double dt = s.stable_dt();
    s.step(dt);
    r.impulse = r.impulse + dt * s.wall_load().force;
  }
  r.mass = s.totals().mass / m0 - 1.0;
  r.solid_cells = s.stats().solid_cells;
  r.leaves = s.stats().leaves;
  s.for_each_cell([&](const AmrCell& c) {
    ++r.cells;
    if (c.kappa == 0.0) {
      r.coarse_solid += c.level < a.max_level;
      return;
    }
    std::array<double, kNumVars> u{};
    for (int v = 0; v < kNumVars; ++v) u[std::size_t(v)] = c[v];
    r.fluid[{double(c.level), c.center[0], c.center[1]}] = u;
  });
  return r;
}
TEST(AmrCutCell, DeepSolidCoarsensWithoutTouchingTheFluid) {
  const CoreRun coarse = run_core(false), fine = run_core(true);
  std::printf(
      "AMR cut cells, a cylinder's core: %ld cells (%ld solid, %ld of them below max_level) against %ld "
      "(%ld solid, %ld) with the core at max_level; impulse x %.6e, mass %.1e\n",
      coarse.cells, coarse.solid_cells, coarse.coarse_solid, fine.cells, fine.solid_cells, fine.coarse_solid,
      coarse.impulse[0], coarse.mass);
  EXPECT_GT(coarse.coarse_solid, 0);
  EXPECT_EQ(fine.coarse_solid, 0);
  EXPECT_LT(coarse.cells, fine.cells);
  ASSERT_GT(std::fabs(coarse.impulse[0]), 1e-5);  // the bump reached the wall
  EXPECT_EQ(coarse.impulse[0], fine.impulse[0]);
  EXPECT_EQ(coarse.impulse[1], fine.impulse[1]);
  ASSERT_EQ(coarse.fluid.size(), fine.fluid.size());
  std::size_t differ = 0;
  for (const auto& [key, u] : coarse.fluid) {
    const auto it = fine.fluid.find(key);
    differ += it == fine.fluid.end() || it->second != u;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_NEAR(coarse.mass, 0.0, 1e-13);
}

// A Mach 3 cylinder (R = 1, the half plane y >= 0 with a symmetry side) from an impulsive start to
// t = 8 R/c (28 body radii of the free stream; the stand-off on 32 cells per radius was 0.550, 0.651,
// 0.686, 0.702 and 0.698 R at t = 2, 4, 6, 8 and 10): the bow shock's stand-off on the stagnation line
// (where the pressure first crosses the mean of the free stream's and the shock's, interpolated
// between cells) on a forest of levels 0..2 (16 cells per radius at max_level, where the body's tag
// puts the body and the shock layer) and on the uniform block at that spacing. The Euler solution's stand-off
// is 0.699 R (the body-fitted block converged, tests/cfd/test_wall_cases.cpp,
// BowShock.CylinderStandOffBesideBillig), 7.8 % above Billig's correlation (an experimental fit); the cut
// cells' target is 3 % of it, as the block's (BowShock.CutCellStandOffWithinThreePercent), and the forest's
// within a tenth of a cell of the block's.
double standoff(const std::vector<std::pair<double, double>>& line, double p_inf, double p_shock) {
  const double mid = 0.5 * (p_inf + p_shock);
  for (std::size_t i = 1; i < line.size(); ++i)
    if (line[i].second >= mid && line[i - 1].second < mid)
      return -1.0 - (line[i - 1].first + (mid - line[i - 1].second) / (line[i].second - line[i - 1].second) *
                                             (line[i].first - line[i - 1].first));
  return std::nan("");
}
TEST(AmrCutCell, SupersonicCylinderStandOff) {
  const double mach = 3.0, g = 1.4;
  const Primitive inf{1.0, {mach * std::sqrt(g), 0.0, 0.0}, 1.0};
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[0][0] = BoundarySide(BoundaryKind::inflow);
  b.side[0][0].inflow = inf;
  b.side[1][0].kind = BoundaryKind::symmetry;
  AmrOptions a;
  a.trees = {3, 2, 1};
  a.box = {{{-4, 2}, {0, 4}, {0, 1}}};
  a.min_level = 0;
  a.max_level = 2;
  a.regrid_every = 4;
  a.threshold = 0.2;
  const SolidShape body = body_ball({0, 0, 0}, 1.0, true);
  const double t_end = 8.0;
  AmrSolver s(a, cut_options(), b);
  s.initialize([&](const Vec3&) { return inf; });
  s.set_body(body);
  s.advance(t_end, 100000);
  const double h = s.finest_spacing(0);
  std::vector<std::pair<double, double>> fl, bl;
  s.for_each_cell([&](const AmrCell& c) {
    if (c.center[1] < h && c.level == a.max_level && c.center[0] < -1.0 && c.kappa > 0.0)
      fl.push_back({c.center[0],
                    (g - 1) * (c[IEN] - 0.5 * c[IM1] * c[IM1] / c[IDN] - 0.5 * c[IM2] * c[IM2] / c[IDN])});
  });
  std::sort(fl.begin(), fl.end());
  long cells = 0;
  s.for_each_cell([&](const AmrCell&) { ++cells; });
  const Grid grid = Grid::uniform({96, 64, 1}, a.box);
  Solver u(grid, cut_options(), b);
  u.initialize([&](const Vec3&) { return inf; });
  u.set_body(body);
  u.advance(t_end, 100000);
  for (int i = 0; i < 96; ++i) {
    const Vec3 x = grid.center(i, 0, 0);
    if (x[0] < -1.0 && u.body()->cut_cells()->kappa()[grid.extent().index(i, 0, 0)] > 0.0)
      bl.push_back({x[0], u.primitive(i, 0, 0).p});
  }
  // the pressure behind a normal shock of Mach 3
  const double p2 = 1.0 * (2 * g * mach * mach - (g - 1)) / (g + 1);
  const double df = standoff(fl, 1.0, p2), db = standoff(bl, 1.0, p2);
  const double billig = billig_standoff_cylinder(mach);
  std::printf(
      "AMR cut cells, Mach 3 cylinder, t = %.1f R/c: stand-off forest %.4f R (%ld cells), block %.4f R (%d "
      "cells), forest/block %.4f; Billig %.4f R (forest %+.1f %%), the Euler solution 0.699 R (forest %+.1f "
      "%%)\n",
      t_end, df, cells, db, 96 * 64, df / db, billig, 100 * (df / billig - 1), 100 * (df / 0.699 - 1));
  EXPECT_NEAR(df / 0.699, 1.0, 0.03);
  EXPECT_NEAR(df, db, 0.1 * h);
  EXPECT_LT(cells, 96 * 64);  // the forest is coarser away from the body
}

// The patches' windows are gathered, redistributed and written back in parallel loops whose every
// write is one patch's: the state is bitwise the same on one and two threads (with regrids).
TEST(AmrCutCell, BitwiseIdenticalOn1And2Threads) {
  std::vector<double> one, two;
  run_bumps(1, 2, 1, &one);
  run_bumps(1, 2, 2, &two);
  ASSERT_EQ(one.size(), two.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < one.size(); ++i) differ += one[i] != two[i];
  EXPECT_EQ(differ, 0u);
}

// What set_body refuses, naming it: a shape whose "distance" overstates the distance (100 times it), so
// that the body's tag misses patches a window reads (they stay coarse: the design rule), and a plate
// thinner than the cell (the block's own refusal, CutCell.ThinWallsRefused), each leaving
// the forest without a body; set_body before initialize and after a step. The same refusals on several
// ranks: test_amr_mpi_body.cpp.
TEST(AmrCutCell, RefusesWhatBreaksTheRule) {
  AmrOptions a;
  a.min_level = 1;
  a.max_level = 3;
  a.regrid_every = 0;
  AmrSolver s(a, cut_options(), Boundaries::all(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
  const SolidShape ball = body_ball({0.5, 0.5, 0}, 0.1, true);
  const SolidShape steep{[&](const Vec3& x) { return 100.0 * ball.distance(x); }, ball.normal};
  try {
    s.set_body(steep);
    ADD_FAILURE() << "a distance 100 times too large was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_level"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.stats().cut_patches, 0);
  EXPECT_NO_THROW(s.step(s.stable_dt()));  // the forest runs on without a body
  AmrOptions t;
  t.min_level = t.max_level = 1;  // 16 cells: h = 1/16
  AmrSolver p(t, cut_options(), Boundaries::all(BoundaryKind::outflow));
  p.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
  // the block's thin slab (16 cells: at least 4 refused)
  const Vec3 n = (1.0 / std::sqrt(1.0 + 0.09)) * Vec3{1.0, 0.3, 0.0};
  const SolidShape plate{[=](const Vec3& x) {
                           return std::fabs(dot(x - Vec3{0.513, 0.5, 0.0}, n)) - 0.5 * 0.3 / 16;
                         },
                         {}};
  try {
    p.set_body(plate);
    ADD_FAILURE() << "a plate 0.3 cells thick was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("thinner than the cell"), std::string::npos) << e.what();
  }
}

// The windows are built in parallel over the patches: on two threads a refused body names the same
// cell as on one (the first patch's error in leaf order), and an accepted one gives the same geometry.
TEST(AmrCutCell, WindowsBuiltOnTwoThreadsAreOneThreads) {
  // a forest at rest on levels min_level..3 with the given threads
  auto forest = [](int min_level, int threads) {
    AmrOptions a;
    a.min_level = min_level;
    a.max_level = 3;
    a.regrid_every = 0;
    SolverOptions o = cut_options();
    o.threads = threads;
    auto s = std::make_unique<AmrSolver>(a, o, Boundaries::all(BoundaryKind::outflow));
    s->initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
    return s;
  };
  auto refusal = [&](int threads) {
    const auto s = forest(1, threads);
    const SolidShape ball = body_ball({0.5, 0.5, 0}, 0.1, true);
    try {
      s->set_body({[&](const Vec3& x) { return 100.0 * ball.distance(x); }, ball.normal});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string one = refusal(1), two = refusal(2);
  EXPECT_NE(one, "accepted");
  EXPECT_EQ(one, two);
  auto stats = [&](int threads) {
    const auto s = forest(0, threads);
    s->set_body(body_ball({0.5, 0.5, 0}, 0.2, true));
    const AmrStats st = s->stats();
    return std::array<long, 5>{st.cells, st.cut_cells, st.small_cells, st.solid_cells, st.window_cells};
  };
  EXPECT_EQ(stats(1), stats(2));
}

// A distance 4 times too large on a forest of one level (so no coarse patch refuses it first): the cut
// cells then lie "more than kGeometryReach cells" from the surface, which the body's tag and the
// windows' reach assume, and set_body refuses the body rather than run windows outside the tag.
TEST(AmrCutCell, RefusesADistanceThatOverstatesTheReach) {
  AmrOptions a;
  a.min_level = a.max_level = 3;
  a.regrid_every = 0;
  AmrSolver s(a, cut_options(), Boundaries::all(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
  const SolidShape ball = body_ball({0.5, 0.5, 0}, 0.2, true);
  const SolidShape steep{[&](const Vec3& x) { return 4.0 * ball.distance(x); }, ball.normal};
  try {
    s.set_body(steep);
    ADD_FAILURE() << "a distance 4 times too large was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kGeometryReach"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.stats().cut_patches, 0);
  EXPECT_EQ(s.stats().window_cells, 0);
  EXPECT_NO_THROW(s.set_body(ball));  // the signed distance itself is accepted
  EXPECT_GT(s.stats().cut_patches, 0);
  EXPECT_NO_THROW(s.step(s.stable_dt()));
}

// set_body before initialize and after a step.
TEST(AmrCutCell, RefusesSetBodyOutOfOrder) {
  AmrOptions a;
  a.min_level = a.max_level = 2;
  AmrSolver s(a, cut_options(), Boundaries::all(BoundaryKind::outflow));
  const SolidShape body = body_ball({0.5, 0.5, 0}, 0.2, true);
  EXPECT_THROW(s.set_body(body), std::logic_error);
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
  s.step(s.stable_dt());
  EXPECT_THROW(s.set_body(body), std::logic_error);
}

}  // namespace
}  // namespace beamride::cfd

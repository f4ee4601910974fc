// AUSM-DV's shock fix on the forest's patches (docs/cfd.md, "Adaptive refinement", the shock fix on
// patches): a forest of one level against the uniform block with the fix on, where the fix fires (the
// block's own result moves when it is switched off): a planar blast reaching the box's sides, a blast on
// the axis of an axisymmetric forest, and a blast against a cut-cell cylinder. Conservation with the fix
// across levels is AmrConservation's and AmrAxisymmetric.ConservedThroughRegrids' (test_amr.cpp, whose
// options keep the fix on), several ranks AmrMpi's (test_amr_mpi.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/cfd/solver.hpp"
#include "tests/amr/cut_bodies.hpp"

namespace beamride::cfd {
namespace {

SolverOptions with_fix(bool fix, bool cut = false) {
  SolverOptions o = cut ? cut_options() : SolverOptions{};
  o.cfl = 0.4;
  o.shock_fix = fix;
  return o;
}

// A blast of pressure ratio 1000 in a disc (a strong shock, whose flow behind it is supersonic: the pair
// test flags it in the lab frame; a weak blast's never is), sampled from the cell's indices on the block's
// lattice (the patch's and the block's centres differ by round-off; the state must not).
std::function<Primitive(const Vec3&)> blast(const Grid& g, const Vec3& c, double r) {
  const Extent& e = g.extent();
  const double x0 = g.center(0, 0, 0)[0] - 0.5 * g.spacing(0), y0 = g.center(0, 0, 0)[1] - 0.5 * g.spacing(1);
  const double hx = g.spacing(0), hy = g.spacing(1);
  return [=](const Vec3& p) {
    const int i = std::clamp(int(std::floor((p[0] - x0) / hx)), 0, e.ni - 1),
              j = std::clamp(int(std::floor((p[1] - y0) / hy)), 0, e.nj - 1);
    const double x = x0 + (i + 0.5) * hx - c[0], y = y0 + (j + 0.5) * hy - c[1];
    return Primitive{1.0, {0, 0, 0}, x * x + y * y < r * r ? 1000.0 : 1.0};
  };
}

// The largest difference of the forest's conserved values from the block's cell with the same centre,
// relative to |value| + 1 (solid cells of a body left out), and the same between two blocks.
double forest_vs_block(const AmrSolver& s, const Solver& u) {
  const Grid& g = u.grid();
  const Extent& e = g.extent();
  const CutCellGeometry* cut = u.body() ? u.body()->cut_cells() : nullptr;
  const double x0 = g.center(0, 0, 0)[0] - 0.5 * g.spacing(0), y0 = g.center(0, 0, 0)[1] - 0.5 * g.spacing(1);
  double worst = 0.0;
  s.for_each_cell([&](const AmrCell& c) {
    const int i = int(std::floor((c.center[0] - x0) / g.spacing(0))),
              j = int(std::floor((c.center[1] - y0) / g.spacing(1)));
    if (cut && cut->kappa()[e.index(i, j, 0)] == 0.0) return;
    for (int v = 0; v < kNumVars; ++v) {
      const double x = u.conserved()(v, i, j, 0);
      worst = std::max(worst, std::fabs(c[v] - x) / (std::fabs(x) + 1.0));
    }
  });
  return worst;
}
double block_vs_block(const Solver& a, const Solver& b) {
  const Extent& e = a.grid().extent();
  double worst = 0.0;
  for (int j = 0; j < e.nj; ++j)
    for (int i = 0; i < e.ni; ++i)
      for (int v = 0; v < kNumVars; ++v) {
        const double x = a.conserved()(v, i, j, 0), y = b.conserved()(v, i, j, 0);
        worst = std::max(worst, std::fabs(x - y) / (std::fabs(y) + 1.0));
      }
  return worst;
}

struct OneLevel {
  double forest = 0.0;   // the forest against the block, both with the fix
  double without = 0.0;  // the same, both without it (the round-off the fix is measured against)
  double fix = 0.0;      // the block with the fix against the block without it
};

// `steps` steps of the forest and of the block (with the fix, and without it) from `init`, the block's
// time steps the forest's; a body when given.
OneLevel run_one_level(const AmrOptions& a, const Grid& g, const Boundaries& b,
                       const std::function<Primitive(const Vec3&)>& init, int steps,
                       const SolidShape* body = nullptr) {
  const bool cut = body != nullptr;
  AmrSolver s(a, with_fix(true, cut), b), s_off(a, with_fix(false, cut), b);
  Solver u(g, with_fix(true, cut), b), off(g, with_fix(false, cut), b);
  s.initialize(init), s_off.initialize(init);
  u.initialize(init), off.initialize(init);
  if (body) s.set_body(*body), s_off.set_body(*body), u.set_body(*body), off.set_body(*body);
  for (int n = 0; n < steps; ++n) {
    const double dt = s.stable_dt(), dt_off = s_off.stable_dt();
    EXPECT_NEAR(u.stable_dt() / dt, 1.0, 1e-12) << "step " << n;
    EXPECT_NEAR(off.stable_dt() / dt_off, 1.0, 1e-12) << "step " << n;
    s.step(dt), u.step(dt);
    s_off.step(dt_off), off.step(dt_off);
  }
  return {forest_vs_block(s, u), forest_vs_block(s_off, off), block_vs_block(u, off)};
}

// The tolerance: the one-level forest differs from the block by round-off even without the fix in
// Release (the vectorised row kernels on rows of 8 against 64 cells: a few values in the last bits
// after a step, AmrAxisymmetric.OneLevelForestIsTheUniformBlock), up to 2.3e-14 of |value| + 1 here
// after 40 steps without the fix, hence 1e-13 (the -O1 sanitizer build gives 0 with and without it).
// A face whose flags differ from the block's moves its cells by the difference of Haenel's flux and
// AUSM-DV's: leaving out the same-level ghosts' flags gives 1e-2.
constexpr double kRoundOff = 1e-13;

// A blast off the centre of a 64^2 box of 8^2 patches (level 3): the shock crosses patch faces and
// corners and reaches the symmetry side x = -0.5 and the outflow side y = -0.5.
TEST(AmrShockFix, OneLevelForestIsTheUniformBlockPlanarBlast) {
  AmrOptions a;
  a.box = {{{-0.5, 0.5}, {-0.5, 0.5}, {0, 1}}};
  a.min_level = a.max_level = 3;
  a.regrid_every = 0;
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[0][0].kind = BoundaryKind::symmetry;
  b.side[1][1].kind = BoundaryKind::slip_wall;
  const Grid g = Grid::uniform({64, 64, 1}, a.box);
  const OneLevel r = run_one_level(a, g, b, blast(g, {-0.33, -0.31, 0}, 0.12), 40);
  std::printf(
      "AMR shock fix, planar blast, one level vs 64^2 block: worst %.2e (without the fix %.2e; the block "
      "with vs without %.2e)\n",
      r.forest, r.without, r.fix);
  EXPECT_GT(r.fix, 1e-4);  // the fix fired
  EXPECT_LT(r.forest, kRoundOff);
  EXPECT_LT(r.without, kRoundOff);
}

// A blast on the axis of an axisymmetric forest (64 x 32, 8^2 patches, level 2): the axis condition's
// mirrored ghosts and the radial weights with the fix.
TEST(AmrShockFix, OneLevelForestIsTheUniformBlockAxisymmetricBlast) {
  AmrOptions a;
  a.axisymmetric = true;
  a.trees = {2, 1, 1};
  a.box = {{{-0.5, 0.5}, {0, 0.5}, {-0.5, 0.5}}};
  a.min_level = a.max_level = 2;
  a.regrid_every = 0;
  Boundaries b = Boundaries::all(BoundaryKind::slip_wall);
  b.side[1][0].kind = BoundaryKind::axis;
  const Grid g = Grid::axisymmetric(64, 32, {-0.5, 0.5}, {0.0, 0.5});
  const OneLevel r = run_one_level(a, g, b, blast(g, {0.07, 0.0, 0}, 0.1), 40);
  std::printf(
      "AMR shock fix, blast on the axis, one level vs 64 x 32 block: worst %.2e (without the fix %.2e; the "
      "block with vs without %.2e)\n",
      r.forest, r.without, r.fix);
  EXPECT_GT(r.fix, 1e-4);
  EXPECT_LT(r.forest, kRoundOff);
  EXPECT_LT(r.without, kRoundOff);
}

// A blast against a cut-cell cylinder (AmrCutCell.OneLevelForestIsTheUniformBlockPlanarCylinder's body
// and lattice): the shock reaches the body's cut and covered cells, whose flags the patches compute over
// their own cells as the block over all of its.
TEST(AmrShockFix, OneLevelForestIsTheUniformBlockCutCylinder) {
  AmrOptions a;
  a.box = {{{0, 1}, {0, 1}, {0, 1}}};
  a.min_level = a.max_level = 3;
  a.regrid_every = 0;
  const Boundaries b = Boundaries::all(BoundaryKind::outflow);
  const SolidShape body = body_ball({0.47, 0.52, 0}, 0.17, true);
  const Grid g = Grid::uniform({64, 64, 1}, a.box);
  const OneLevel r = run_one_level(a, g, b, blast(g, {0.18, 0.5, 0}, 0.08), 40, &body);
  std::printf(
      "AMR shock fix, blast on a cut-cell cylinder, one level vs 64^2 block: worst %.2e (without the fix "
      "%.2e; the block with vs without %.2e)\n",
      r.forest, r.without, r.fix);
  EXPECT_GT(r.fix, 1e-4);
  EXPECT_LT(r.forest, kRoundOff);
  EXPECT_LT(r.without, kRoundOff);
}

}  // namespace
}  // namespace beamride::cfd

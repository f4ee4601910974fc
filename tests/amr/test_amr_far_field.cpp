// The far-field level cap of the forest (AmrOptions::far_distance; docs/cfd.md, "Adaptive refinement",
// the far-field cap): its geometry about a body (the levels graded by the distance, the band kept, 2:1
// balance, no ping-pong between the cap and the balance), conservation of a blast on the capped forest,
// and the shock radius of a blast whose front crosses the cap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/cfd/solver.hpp"
#include "tests/amr/cut_bodies.hpp"

namespace beamride::cfd {
namespace {

// Every leaf cell as (centre x, centre y, level): what a regrid must leave alone.
std::vector<std::tuple<double, double, int>> leaf_cells(const AmrSolver& s) {
  std::vector<std::tuple<double, double, int>> cells;
  s.for_each_cell([&](const AmrCell& c) { cells.emplace_back(c.center[0], c.center[1], c.level); });
  return cells;
}

// The largest level difference between face neighbours of a 2-D forest: every leaf cell's footprint on the
// max_level lattice (nx x ny cells of spacing h from lo), then the lattice's face pairs.
int largest_face_jump(const AmrSolver& s, int nx, int ny, double h, const Vec3& lo, int max_level) {
  std::vector<int> level(std::size_t(nx) * ny, -1);
  s.for_each_cell([&](const AmrCell& c) {
    const int w = 1 << (max_level - c.level);  // finest cells per side of this cell
    const int i0 = int(std::lround((c.center[0] - lo[0]) / h - 0.5 * w)),
              j0 = int(std::lround((c.center[1] - lo[1]) / h - 0.5 * w));
    for (int j = std::max(0, j0); j < std::min(ny, j0 + w); ++j)
      for (int i = std::max(0, i0); i < std::min(nx, i0 + w); ++i) level[std::size_t(j) * nx + i] = c.level;
  });
  int jump = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int l = level[std::size_t(j) * nx + i];
      EXPECT_GE(l, 0) << "a lattice cell no leaf covers at " << i << ", " << j;
      if (i + 1 < nx) jump = std::max(jump, std::abs(l - level[std::size_t(j) * nx + i + 1]));
      if (j + 1 < ny) jump = std::max(jump, std::abs(l - level[std::size_t(j + 1) * nx + i]));
    }
  return jump;
}

// A cylinder in a 4 x 2 box of 4 x 2 trees (levels 0..3 of 8^2 patches, 1/64 at max_level) in a density
// whose gradient tag asks for max_level everywhere (stripes of wavelength 1/2: the normalised difference
// exceeds the threshold on every patch at every level below max_level). With the cap (one level per
// D = 0.4 beyond the band; the body 3 units from the far side, so that level 0 is reached) every cell's level
// is fixed by its distance alone, from both sides: a cell at level l > 0 was refined from a parent box whose
// gap was below (3 - l + 1) D, so its centre lies within the band's reach + (4 - l) D + the parent's diagonal
// of the surface; a cell at level l < 3 was not refined, so its patch's gap was at least (3 - l) D and its
// centre lies at least the reach + (3 - l) D from the surface. The band stays at max_level, the forest is 2:1
// balanced across faces and a regrid of the same state changes nothing (twice).
TEST(AmrFarField, CapGradesTheLevelsByTheDistanceFromTheBody) {
  AmrOptions a;
  a.trees = {4, 2, 1};
  a.box = {{{0, 4}, {0, 2}, {0, 1}}};
  a.min_level = 0;
  a.max_level = 3;
  a.threshold = 0.02;
  a.regrid_every = 0;
  const double h = 1.0 / 64, D = 0.4;
  const SolidShape body = body_ball({0.8, 1.0, 0}, 0.25, true);
  const auto stripes = [](const Vec3& x) {
    return Primitive{1.0 + 0.5 * std::sin(4.0 * M_PI * x[0]), {0, 0, 0}, 1.0};
  };

  AmrSolver uncapped(a, cut_options(), Boundaries::all(BoundaryKind::outflow));
  uncapped.initialize(stripes);
  uncapped.set_body(body);
  a.far_distance = D;
  ASSERT_GE(D, far_cap_min_distance(a));
  AmrSolver s(a, cut_options(), Boundaries::all(BoundaryKind::outflow));
  s.initialize(stripes);
  s.set_body(body);

  const double reach = (5.0 + 9.0 * std::sqrt(2.0)) * h;  // the band's, as the forest's far_gap
  long per_level[4] = {0, 0, 0, 0};
  double worst_far = -1e9, worst_near = -1e9;  // the bounds' margins (negative: held)
  s.for_each_cell([&](const AmrCell& c) {
    const int l = c.level;
    ++per_level[l];
    const double dist = body.distance(c.center);
    if (dist < 13.0 * h) {
      EXPECT_EQ(l, a.max_level) << "a band cell at " << c.center[0] << ", " << c.center[1];
    }
    if (l > a.min_level) {
      const double parent_diagonal = std::sqrt(2.0) * (1.0 / double(1 << (l - 1)));
      worst_far = std::max(worst_far, dist - (reach + (a.max_level - l + 1) * D + parent_diagonal));
    }
    if (l < a.max_level) worst_near = std::max(worst_near, reach + (a.max_level - l) * D - dist);
  });
  long uncapped_fine = 0;
  uncapped.for_each_cell([&](const AmrCell& c) { uncapped_fine += c.level == a.max_level; });
  std::printf(
      "AMR far-field cap about a cylinder, levels 0..3, D = %.2f: cells per level %ld %ld %ld %ld (uncapped: "
      "%ld "
      "of %ld at level 3); margins far %.3f near %.3f\n",
      D, per_level[0], per_level[1], per_level[2], per_level[3], uncapped_fine, uncapped.stats().cells,
      worst_far, worst_near);
  EXPECT_EQ(uncapped_fine, uncapped.stats().cells) << "the tag asks for max_level everywhere";
  for (int l = 0; l <= 3; ++l) EXPECT_GT(per_level[l], 0) << "level " << l;
  EXPECT_LT(worst_far, 0.0);
  EXPECT_LE(worst_near, 0.0);
  EXPECT_LT(s.stats().cells, uncapped.stats().cells);
  EXPECT_LE(largest_face_jump(s, 256, 128, h, {0, 0, 0}, a.max_level), 1);

  const auto before = leaf_cells(s);
  s.regrid();
  EXPECT_EQ(leaf_cells(s), before) << "a regrid of the same state changed the capped forest";
  s.regrid();
  EXPECT_EQ(leaf_cells(s), before);
}

// far_distance below a patch diagonal at min_level + 2 is refused where two capped levels could meet
// across a face (the balance would then refine a leaf beyond its cap); with one capped level any
// distance is accepted.
TEST(AmrFarField, RefusesADistanceBelowThePatchDiagonal) {
  AmrOptions a;
  a.trees = {4, 2, 1};
  a.box = {{{0, 4}, {0, 2}, {0, 1}}};
  a.max_level = 3;
  const double least = std::sqrt(2.0) / 4.0;  // a level-2 patch's diagonal
  EXPECT_NEAR(far_cap_min_distance(a), least, 1e-15);
  a.far_distance = 0.99 * least;
  EXPECT_NE(check(a).find("far_distance"), std::string::npos) << check(a);
  EXPECT_THROW(AmrSolver(a, cut_options(), Boundaries::all(BoundaryKind::outflow)), std::invalid_argument);
  a.far_levels = 1;
  EXPECT_EQ(check(a), "");
  a.far_levels = 0;
  EXPECT_NE(check(a).find("far_levels"), std::string::npos);
  a.far_levels = 2;
  a.far_distance = -1.0;
  EXPECT_NE(check(a).find("far_distance"), std::string::npos);
}

// The 2-D (cylindrical) Sedov blast of AmrSedov.CylindricalBlastMatchesUniformBlock (E = 1 J/m, levels
// 1..3, 1/64 at max_level) in a closed box to t = 0.1, the source's sphere (4 finest cells) the region,
// with and without a cap of one level beyond D = 0.06 from it: the front is refined to level 3 near the
// source and carried on level 2 once its patches' boxes lie beyond r = 0.1225; the shock radius (0.31) is
// measured there.
struct BlastRun {
  double radius, centroid, mass, energy, mean_cells;
  long fine_beyond;       // level-3 cells farther than the cap's reach at the end
  long fine_front_early;  // level-3 cells in the front (p > 2 p0) while it was inside the cap
};
double pressure(const AmrCell& c) {
  return 0.4 * (c[IEN] - 0.5 * (c[IM1] * c[IM1] + c[IM2] * c[IM2]) / c[IDN]);
}
BlastRun run_blast(double far_distance) {
  const double t_end = 0.1, p0 = 1e-3, h = 1.0 / 64;
  AmrOptions a;
  a.box = {{{-0.5, 0.5}, {-0.5, 0.5}, {0, 1}}};
  a.min_level = 1;
  a.max_level = 3;
  a.threshold = 0.2;
  a.regrid_every = 2;
  RefineRegion src;
  src.radius = 4 * h;
  a.regions = {src};
  a.far_distance = far_distance;
  a.far_levels = 1;
  SolverOptions o;
  o.cfl = 0.4;
  AmrSolver s(a, o, Boundaries::all(BoundaryKind::slip_wall));
  s.initialize([&](const Vec3&) { return Primitive{1.0, {0, 0, 0}, p0}; });
  s.deposit_energy({0, 0, 0}, 3.5 * h, 1.0);
  const Totals t0 = s.totals();
  BlastRun r{};
  double cells = 0.0;
  long steps = 0;
  bool early = false;
  s.advance(t_end, 100000, [&] {
    cells += double(s.stats().cells);
    ++steps;
    if (!early && s.time() > 0.006) {  // the front near r = 0.09, inside 4 h + D
      early = true;
      s.for_each_cell(
          [&](const AmrCell& c) { r.fine_front_early += c.level == 3 && pressure(c) > 2.0 * p0; });
    }
  });
  const Totals t1 = s.totals();
  r.radius = measured_shock_radius(s, {0, 0, 0}, 1.0);
  double moment = 0.0,
         excess = 0.0;  // the compressed shell's centroid: sum V (rho - 1)+ r / sum V (rho - 1)+
  s.for_each_cell([&](const AmrCell& c) {
    const double q = std::max(0.0, c[IDN] - 1.0) * c.volume;
    moment += q * std::hypot(c.center[0], c.center[1]);
    excess += q;
  });
  r.centroid = moment / excess;
  r.mass = t1.mass / t0.mass - 1.0;
  r.energy = t1.energy / t0.energy - 1.0;
  r.mean_cells = cells / double(steps);
  // a level-3 cell in the front (p > 2 p0) whose parent box (the level-2 patch, a quarter of the box a
  // side) lies D or more from the source's sphere: the cap forbids it
  s.for_each_cell([&](const AmrCell& c) {
    if (c.level != 3 || pressure(c) <= 2.0 * p0) return;
    Vec3 lo{0, 0, 0}, hi{0, 0, 1};
    for (int d = 0; d < 2; ++d) {
      lo[d] = -0.5 + 0.25 * std::floor((c.center[d] + 0.5) / 0.25);
      hi[d] = lo[d] + 0.25;
    }
    r.fine_beyond += src.distance(lo, hi, 2) >= 0.06;
  });
  return r;
}

const BlastRun& capped_blast() {
  static const BlastRun r = run_blast(0.06);
  return r;
}

// Mass and energy of the blast on the capped forest to round-off (the cap only withholds refinement:
// every regrid is the forest's conservative one).
TEST(AmrFarField, BlastConservedOnTheCappedForest) {
  const BlastRun& r = capped_blast();
  std::printf("AMR far-field cap, 2-D blast in a closed box: mass %.2e, energy %.2e\n", r.mass, r.energy);
  EXPECT_NEAR(r.mass, 0.0, 1e-13);
  EXPECT_NEAR(r.energy, 0.0, 1e-13);
}

// The blast crossing the cap: refined to level 3 while inside it, carried on level 2 once beyond (no
// level-3 front cell where the cap forbids it at the end, where the uncapped forest has hundreds), its
// shock radius (the peak shell, shells of half a finest cell) within one cell of the capped level (1/32,
// 10 % of R = 0.31: a front carried on level 2 is located to its cell; measured: 0.016, the peak one
// level-2 cell's half further in on the smeared front) and the compressed shell's centroid within half a
// level-2 cell (1/64; measured: 0.004).
TEST(AmrFarField, BlastCrossingTheCapKeepsItsShockRadius) {
  const BlastRun& c = capped_blast();
  const BlastRun u = run_blast(0.0);
  std::printf(
      "AMR far-field cap, 2-D blast: R = %.7f capped, %.7f uncapped (%+.2e); shell centroid %.6f, %.6f "
      "(%+.2e); mean cells %.0f against %.0f; "
      "level-3 front cells early %ld, level-3 cells beyond the cap at the end %ld (uncapped %ld)\n",
      c.radius, u.radius, c.radius / u.radius - 1.0, c.centroid, u.centroid, c.centroid / u.centroid - 1.0,
      c.mean_cells, u.mean_cells, c.fine_front_early, c.fine_beyond, u.fine_beyond);
  EXPECT_GT(c.fine_front_early, 0);
  EXPECT_EQ(c.fine_beyond, 0);
  EXPECT_GT(u.fine_beyond, 0);  // the uncapped front is at level 3 out there
  EXPECT_LT(c.mean_cells, u.mean_cells);
  EXPECT_NEAR(c.radius, u.radius, 1.0 / 32);
  EXPECT_NEAR(c.centroid, u.centroid, 1.0 / 64);
}

}  // namespace
}  // namespace beamride::cfd

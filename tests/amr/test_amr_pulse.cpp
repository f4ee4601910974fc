// The coupled pulse on the forest (core/coupling/pulse_forest.hpp, docs/coupling.md, "The pulse on the
// forest"): one level over the uniform block's box is the uniform pulse; three levels reach the uniform
// block's dU at the same finest spacing; the kernel's energy is the uniform block's, cell by cell, and
// none of it on a solid cell; the frame shift keeps each cell's internal energy and moves the momentum by
// exactly the mass times dv; the wall loads by part sum to the wall load; 16-cell patches give the 8-cell
// patches' pulse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/coupling/coupled_body.hpp"
#include "core/coupling/flow_plane.hpp"
#include "core/coupling/pulse_forest.hpp"
#include "core/coupling/pulse_grid.hpp"
#include "core/coupling/pulse_loop.hpp"
#include "core/optics/ray_tracer.hpp"
#include "tests/coupling/small_pulse.hpp"

namespace beamride::coupling {
namespace {

using cfd::operator+;

// An on-axis cut-cell pulse, AUSM-DV with its shock fix (the block's scheme, on the forest too).
PulseSetup cut_cell_case(int cells_per_radius, PulseMode mode) {
  PulseSetup s = small_case();
  s.cells_per_radius = cells_per_radius;
  s.mode = mode;
  s.solver.walls = cfd::WallModel::cut_cell;
  return s;
}

// The margins that make the uniform block's box the forest's (whole trees): the fore and lateral
// margins end half a cell inside the forest's box, so the block's ceil() lands on its side.
PulseSetup on_forest_box(PulseSetup s, const PulseRefinement& r) {
  const PulseEstimate f = forest_plan(s, r);
  const double h = f.spacing_m, radius = s.vehicle.reference_radius_m;
  const vehicle::LightcraftGeometry& g = s.geometry;
  s.margins.fore = (f.box[0][1] - 0.5 * h - g.body_x(g.nose_station_m)) / radius;
  s.margins.lateral = (f.box[1][1] - 0.5 * h - g.shroud_outer_radius_m) / radius;
  const PulseEstimate u = estimate(s);
  EXPECT_EQ(u.cells, f.cells);
  for (int d = 0; d < 3; ++d)
    for (int e = 0; e < 2; ++e) EXPECT_NEAR(u.box[d][e], f.box[d][e], 1e-12);
  return s;
}

void expect_same_pulse(const PulseResult& a, const PulseResult& b, double tol) {
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.end_reason, b.end_reason);
  EXPECT_NEAR(a.dU_mps.x(), b.dU_mps.x(), tol * std::fabs(b.dU_mps.x()));
  EXPECT_NEAR(a.impulse_Ns.x(), b.impulse_Ns.x(), tol * std::fabs(b.impulse_Ns.x()));
  EXPECT_NEAR(a.peak_force_N, b.peak_force_N, tol * b.peak_force_N);
  EXPECT_NEAR(a.deposited_J, b.deposited_J, 1e-13 * b.deposited_J);
  for (int q = 0; q < vehicle::kSurfaceParts; ++q)
    EXPECT_NEAR(a.part_impulse_Ns[q].x(), b.part_impulse_Ns[q].x(), tol * std::fabs(b.impulse_Ns.x()))
        << "part " << q;
  ASSERT_EQ(a.wall_impulse_Ns.size(), b.wall_impulse_Ns.size());
  for (std::size_t w = 0; w < b.wall_impulse_Ns.size(); ++w)
    EXPECT_NEAR(a.wall_impulse_Ns[w].x(), b.wall_impulse_Ns[w].x(), tol * std::fabs(b.impulse_Ns.x()))
        << "wall bin " << w;
}

// The study's pictures of a pulse (coupling::plane_tiles at the single_pulse kind's times, 60 tiles
// across), of the block or of the forest.
struct Pictures {
  explicit Pictures(const PulseSetup& s) : gamma(s.solver.gamma) {}
  double gamma;
  std::vector<double> times;
  std::vector<std::vector<PlaneTile>> tiles;
  FlowSnapshots snapshots(std::vector<double> at = {0.0, 0.5, 1.0, 2.0}) {
    FlowSnapshots f;
    f.times_tstar = std::move(at);
    f.take = [this](cfd::Solver& solver, double t, int) {
      times.push_back(t);
      tiles.push_back(plane_tiles(solver, 60));
    };
    f.take_forest = [this](cfd::AmrSolver& solver, double t, int) {
      times.push_back(t);
      tiles.push_back(plane_tiles(solver, gamma, 60));
    };
    return f;
  }
};

// The same tiles (index and centre to 1e-12 of the box, pressure to tol relative) at the same times.
void expect_same_pictures(const Pictures& a, const Pictures& b, std::size_t count, double tol) {
  ASSERT_EQ(a.times.size(), count);
  ASSERT_EQ(b.times.size(), count);
  for (std::size_t k = 0; k < count; ++k) {
    EXPECT_NEAR(a.times[k], b.times[k], tol * b.times.back()) << "picture " << k;
    ASSERT_EQ(a.tiles[k].size(), b.tiles[k].size()) << "picture " << k;
    ASSERT_GT(b.tiles[k].size(), 100u);
    for (std::size_t t = 0; t < b.tiles[k].size(); ++t) {
      const PlaneTile &x = a.tiles[k][t], &y = b.tiles[k][t];
      ASSERT_EQ(x.index, y.index) << "picture " << k;
      EXPECT_NEAR(x.x_m, y.x_m, 1e-12) << "picture " << k << " tile " << y.index;
      EXPECT_NEAR(x.y_m, y.y_m, 1e-12) << "picture " << k << " tile " << y.index;
      EXPECT_NEAR(x.p_Pa, y.p_Pa, tol * y.p_Pa) << "picture " << k << " tile " << y.index;
    }
  }
}

// (a) One level (min_level = max_level) over the uniform block's box: the forest's one-level path is the
// block's to 1e-15 a step (AmrCutCell.OneLevelForestIsTheUniformBlock); over the pulse's ~700 steps the
// differences (the loads summed by patch instead of by plane, the deposit's kernel on a block of another
// origin) stay at round-off, which the blast amplifies little: 1e-10 relative allows 10^5 of them.
// The pictures of the flow (the study's plane tiles at 0, 0.5, 1 and 2 t*) are the block's too, to the
// same round-off, and so is the impulse along the wall (4 bins a part).
TEST(AmrPulse, OneLevelForestIsTheUniformPulseAxisymmetric) {
  const PulseRefinement one{1, 1, 8, 0.1, 0.25, 4};
  PulseSetup s = on_forest_box(cut_cell_case(16, PulseMode::axisymmetric), one);
  s.wall_bins = 4;
  Pictures forest_pictures(s), block_pictures(s);
  const PulseResult forest = run_pulse_forest(s, one, {}, forest_pictures.snapshots());
  const PulseResult block = run_pulse(s, {}, block_pictures.snapshots());
  EXPECT_EQ(forest.leaf_cells_initial, long(block.grid.cell_count));
  EXPECT_DOUBLE_EQ(forest.leaf_cells_mean, double(block.grid.cell_count));
  // every leaf at level 1: nothing a subcycled march would save
  ASSERT_EQ(forest.leaf_cells_mean_per_level.size(), 2u);
  EXPECT_EQ(forest.leaf_cells_mean_per_level[0], 0.0);
  EXPECT_DOUBLE_EQ(forest.leaf_cells_mean_per_level[1], double(block.grid.cell_count));
  EXPECT_DOUBLE_EQ(forest.subcycled_update_fraction, 1.0);
  expect_same_pulse(forest, block, 1e-10);
  expect_same_pictures(forest_pictures, block_pictures, 4, 1e-10);
}

// The same in 3-D with the z-symmetry plane, a short pulse (1.5 t*: the blast's load on every part).
TEST(AmrPulse, OneLevelForestIsTheUniformPulse3d) {
  const PulseRefinement one{0, 0, 8, 0.1, 0.25, 4};
  PulseSetup s = cut_cell_case(16, PulseMode::three_d);
  s.max_tstar = 1.5;
  s = on_forest_box(s, one);
  const PulseResult forest = run_pulse_forest(s, one);
  const PulseResult block = run_pulse(s);
  ASSERT_TRUE(block.grid.symmetric);
  EXPECT_EQ(forest.leaf_cells_initial, long(block.grid.cell_count));
  expect_same_pulse(forest, block, 1e-10);
}

// (b) Levels 0..2 against the uniform block at the same finest spacing (on the forest's box), on the
// axis: dU_x within 1 % (the forest's target). 32 cells per radius: at 16 the max_level band around the
// body already covers most of the box (measured in docs/coupling.md, "The pulse on the forest").
TEST(AmrPulse, ThreeLevelsReachTheUniformDeltaU) {
  const PulseRefinement three{0, 2, 8, 0.1, 0.25, 4};
  PulseSetup s = on_forest_box(cut_cell_case(32, PulseMode::axisymmetric), three);
  s.max_tstar = 40.0;
  s.end_quiet_tstar = 2.0;
  const PulseResult forest = run_pulse_forest(s, three);
  const PulseResult block = run_pulse(s);
  EXPECT_LT(forest.leaf_cells_mean, 0.9 * double(block.grid.cell_count));
  EXPECT_NEAR(forest.dU_mps.x(), block.dU_mps.x(), 0.01 * block.dU_mps.x());
  EXPECT_NEAR(forest.deposited_J, block.deposited_J, 1e-12 * block.deposited_J);
}

// The patch size is a cost, not a result (docs/coupling.md, "The pulse on the forest", the patch size):
// 8- and 16-cell patches on the same box (whole trees of both), levels 0-2, to 1 t*: the same energy
// (the kernel's support is at max_level in both, on the same lattice) and the same steps and dU_x to
// round-off (measured 2e-14: up to 1 t* every cell the vehicle's load depends on is at max_level in
// both, the forests differing only in the coarse air ahead of the front), on 1.3 times the leaf
// cells or more. (Later the coarse levels matter: at 384 cells to 2.5 t*, 1.1e-4.)
TEST(AmrPulse, SixteenCellPatchesGiveTheEightCellPatchesPulse) {
  const PulseRefinement eight{0, 2, 8, 0.1, 0.25, 4}, sixteen{0, 2, 16, 0.1, 0.25, 4};
  PulseSetup s = on_forest_box(cut_cell_case(32, PulseMode::axisymmetric), sixteen);
  s.max_tstar = 1.0;
  s.end_quiet_tstar = 0.5;
  s.end_force_fraction = 1e-12;
  EXPECT_EQ(forest_plan(s, eight).cells, forest_plan(s, sixteen).cells);
  const PulseResult a = run_pulse_forest(s, eight), b = run_pulse_forest(s, sixteen);
  EXPECT_NEAR(b.deposited_J, a.deposited_J, 1e-12 * a.deposited_J);
  EXPECT_EQ(b.steps, a.steps);
  EXPECT_NEAR(b.dU_mps.x(), a.dU_mps.x(), 1e-12 * a.dU_mps.x());
  EXPECT_GT(b.leaf_cells_mean, 1.3 * a.leaf_cells_mean);
  // the levels' means add up to the leaf cells' mean, and the subcycled march's share of the updates
  // is theirs weighted by 1/4, 1/2, 1 (levels 0, 1, 2); both forests carry coarse cells
  for (const PulseResult* r : {&a, &b}) {
    ASSERT_EQ(r->leaf_cells_mean_per_level.size(), 3u);
    const std::vector<double>& n = r->leaf_cells_mean_per_level;
    EXPECT_NEAR(n[0] + n[1] + n[2], r->leaf_cells_mean, 1e-9 * r->leaf_cells_mean);
    EXPECT_GT(n[0] + n[1], 0.0);
    EXPECT_GT(n[2], 0.0);
    EXPECT_NEAR(r->subcycled_update_fraction, (0.25 * n[0] + 0.5 * n[1] + n[2]) / (n[0] + n[1] + n[2]),
                1e-12);
    EXPECT_LT(r->subcycled_update_fraction, 1.0);
  }
}

// The pictures on three levels, taken after the deposit (0 t*, before the first step), are the uniform
// block's at the same finest spacing: the kernel's support is at max_level with the block's energy cell
// by cell (KernelEnergyOnTheForestIsTheUniformBlocks), the coarser cells hold the ambient air, and a
// coarse cell counts as the finest cells it covers, in the tiles of each. 1e-12: the kernel's round-off
// at another lattice origin.
void expect_pictures_on_three_levels_are_the_blocks(PulseMode mode, int cells_per_radius) {
  const PulseRefinement three{0, 2, 8, 0.1, 0.25, 4};
  PulseSetup s = on_forest_box(cut_cell_case(cells_per_radius, mode), three);
  s.max_tstar = 0.02;  // a few steps: the pictures are taken at 0
  s.end_quiet_tstar = 0.01;
  Pictures forest_pictures(s), block_pictures(s);
  const PulseResult forest = run_pulse_forest(s, three, {}, forest_pictures.snapshots({0.0}));
  run_pulse(s, {}, block_pictures.snapshots({0.0}));
  const PulseEstimate lattice = forest_plan(s, three);
  ASSERT_LT(forest.leaf_cells_initial, long(lattice.cell_count));  // coarser cells in the forest
  expect_same_pictures(forest_pictures, block_pictures, 1, 1e-12);
  double highest = 0;
  for (const PlaneTile& t : block_pictures.tiles[0]) highest = std::max(highest, t.p_Pa);
  EXPECT_GT(highest, 2.0 * s.ambient_pressure_Pa) << "the deposit is in the picture";
}

// 32 cells per radius: a box of 128 finest cells makes tiles of 3, which the 2-cell-wide cells of
// level 1 straddle.
TEST(AmrPulse, PicturesOnThreeLevelsAreTheUniformBlocksTilesAxisymmetric) {
  expect_pictures_on_three_levels_are_the_blocks(PulseMode::axisymmetric, 32);
}

// In 3-D the plane is the cells at z = 0 (the symmetry plane's first layer, coarse cells included). Slow:
// the 3-D forest's cut-cell set-up takes ~20 s.
TEST(AmrPulse, PicturesOnThreeLevelsAreTheUniformBlocksTiles3d) {
  expect_pictures_on_three_levels_are_the_blocks(PulseMode::three_d, 16);
}

// A forest of three levels with the vehicle, at rest in the ambient air (the pulse's forest before the
// deposit), and the uniform block over its box.
struct Both {
  PulseSetup setup;
  PulseEstimate plan;
  cfd::AmrOptions amr;
  std::vector<KernelPoint> points;
  double width = 0;
};

Both pulse_forest_setup(int cells_per_radius) {
  Both b;
  const PulseRefinement three{0, 2, 8, 0.1, 0.25, 4};
  b.setup = on_forest_box(cut_cell_case(cells_per_radius, PulseMode::axisymmetric), three);
  b.plan = forest_plan(b.setup, three);
  b.amr = forest_options(b.plan, three, b.setup.vehicle.reference_radius_m);
  PulseResult res;
  const optics::TraceResult trace = detail::trace_beam(b.setup, res);
  b.width = detail::source_width(b.setup, b.plan.spacing_m);
  b.points = detail::source_points(b.plan, trace, b.setup.source, b.width);
  b.amr.regions.push_back(detail::kernel_region(b.amr, b.points, b.width, false));
  return b;
}

// (c) The kernel's energy on the forest is the uniform block's cell by cell: each forest cell's energy
// rise times its fluid volume equals the block's energy of the cell with the same centre (round-off of
// the kernel's lattice at another origin, 1e-12 of the largest), the total to 1e-13, none on a solid cell,
// and no cell coarser than max_level in the support.
TEST(AmrPulse, KernelEnergyOnTheForestIsTheUniformBlocks) {
  const Both b = pulse_forest_setup(16);
  const cfd::Primitive air{b.setup.ambient_density_kgm3, {0, 0, 0}, b.setup.ambient_pressure_Pa};
  const cfd::SolidShape shape = detail::vehicle_shape(b.setup.geometry, true);
  const cfd::DepositionSource ring = detail::focal_ring_source(b.setup.geometry);
  cfd::SolverOptions o = b.setup.solver;
  cfd::AmrSolver forest(b.amr, o, detail::make_boundaries(b.plan, air));
  forest.initialize([&](const cfd::Vec3&) { return air; });
  forest.set_body(shape);
  std::map<std::tuple<long, long>, double> before;
  const double h = forest.finest_spacing(0);
  auto key = [&](const cfd::Vec3& x) {
    return std::make_tuple(long(std::floor((x[0] - b.amr.box[0][0]) / h)), long(std::floor(x[1] / h)));
  };
  forest.for_each_cell([&](const cfd::AmrCell& c) { before[key(c.center)] = c[cfd::IEN]; });
  const detail::ForestDeposit dep =
      detail::deposit_on_forest(forest, b.amr.regions[0], shape, b.points, b.width, false,
                                b.setup.vehicle.pulse.internal_fraction, ring);
  cfd::Solver block(detail::make_grid(b.plan), o, detail::make_boundaries(b.plan, air));
  block.initialize([&](const cfd::Vec3&) { return air; });
  block.set_body(shape);
  KernelBlock kb;
  kb.grid = &block.grid();
  kb.fluid = block.body()->fluid_mask();
  kb.distance = shape.distance;
  kb.kappa = block.body()->cut_cells()->kappa();
  const KernelDeposit ref = deposit_with_kernel(kb, b.points, b.width);
  double largest = 0.0;
  for (const double e : ref.energy_J) largest = std::max(largest, e);
  ASSERT_GT(largest, 0.0);
  EXPECT_NEAR(dep.deposited_J, ref.deposited_J, 1e-13 * ref.deposited_J);
  EXPECT_NEAR(dep.in_solid_J, ref.in_solid_J, 1e-12 * ref.deposited_J);
  const cfd::Extent& e = block.grid().extent();
  long compared = 0, solid = 0;
  forest.for_each_cell([&](const cfd::AmrCell& c) {
    const double rise = (c[cfd::IEN] - before[key(c.center)]) * c.kappa * c.volume;
    if (c.kappa == 0.0) {
      ++solid;
      EXPECT_EQ(c[cfd::IEN], before[key(c.center)]) << "solid cell at " << c.center[0] << ", " << c.center[1];
      return;
    }
    if (c.level != b.amr.max_level) {
      EXPECT_EQ(rise, 0.0);
      return;
    }
    const auto [i, j] = key(c.center);
    const double want = ref.energy_J[e.index(int(i), int(j), 0)];
    EXPECT_NEAR(rise, want, 1e-12 * largest) << "cell " << i << ", " << j;
    compared += want > 0.0;
  });
  EXPECT_GT(solid, 0);
  EXPECT_EQ(compared, dep.cells);
}

// (d) The frame shift on the forest: every fluid cell keeps its internal energy (to round-off of E and
// rho u^2 / 2, 1e-12 relative), the fluid's momentum sum_kappaV rho u drops by exactly dv sum_kappaV rho
// (1e-12 of it), the mass is untouched, and a solid cell is left as it was.
TEST(AmrPulse, FrameShiftKeepsInternalEnergyAndShiftsMomentum) {
  Both b = pulse_forest_setup(16);
  const cfd::SolidShape shape = detail::vehicle_shape(b.setup.geometry, true);
  cfd::AmrSolver forest(b.amr, b.setup.solver, detail::make_boundaries(b.plan, {1.2, {0, 0, 0}, 1e5}));
  // a flow that varies from cell to cell (all of it physical)
  forest.initialize([](const cfd::Vec3& x) {
    return cfd::Primitive{1.2 + 0.3 * std::sin(40.0 * x[0]),
                          {30.0 * std::cos(25.0 * x[1]), 10.0 * x[0], 0.0},
                          1e5 * (1.0 + 0.2 * std::cos(30.0 * x[0] * x[1]))};
  });
  forest.set_body(shape);
  struct Cell {
    double eint, rho, e;
  };
  std::vector<Cell> was;
  auto internal = [](const cfd::AmrCell& c) {
    return c[cfd::IEN] -
           0.5 * (c[cfd::IM1] * c[cfd::IM1] + c[cfd::IM2] * c[cfd::IM2] + c[cfd::IM3] * c[cfd::IM3]) /
               c[cfd::IDN];
  };
  forest.for_each_cell([&](const cfd::AmrCell& c) {
    was.push_back({internal(c), c[cfd::IDN], c[cfd::IEN]});
  });
  const cfd::Totals t0 = forest.totals();
  const cfd::Vec3 dv{3.5, -1.25, 0.0};
  shift_gas_velocity(forest, dv);
  const cfd::Totals t1 = forest.totals();
  std::size_t n = 0;
  long solid = 0;
  forest.for_each_cell([&](const cfd::AmrCell& c) {
    const Cell& w = was[n++];
    EXPECT_EQ(c[cfd::IDN], w.rho);
    if (c.kappa == 0.0) {
      ++solid;
      EXPECT_EQ(c[cfd::IEN], w.e);
      return;
    }
    EXPECT_NEAR(internal(c), w.eint, 1e-12 * w.e);
  });
  EXPECT_GT(solid, 0);
  EXPECT_EQ(t1.mass, t0.mass);
  for (int d = 0; d < 2; ++d)
    EXPECT_NEAR(t1.momentum[d], t0.momentum[d] - dv[d] * t0.mass, 1e-12 * std::fabs(dv[d] * t0.mass)) << d;
}

// The forest's wall loads by part sum to its wall load (each cut cell counted once, by its patch), before
// and after a few steps of the blast, through a regrid.
TEST(AmrPulse, WallLoadsByPartSumToTheWallLoad) {
  Both b = pulse_forest_setup(16);
  const cfd::Primitive air{b.setup.ambient_density_kgm3, {0, 0, 0}, b.setup.ambient_pressure_Pa};
  const cfd::SolidShape shape = detail::vehicle_shape(b.setup.geometry, true);
  b.amr.regrid_every = 2;
  cfd::AmrSolver forest(b.amr, b.setup.solver, detail::make_boundaries(b.plan, air));
  forest.initialize([&](const cfd::Vec3&) { return air; });
  forest.set_body(shape);
  forest.set_wall_parts(vehicle::kSurfaceParts, detail::wall_part_of(b.setup.geometry, true));
  detail::deposit_on_forest(forest, b.amr.regions[0], shape, b.points, b.width, false,
                            b.setup.vehicle.pulse.internal_fraction,
                            detail::focal_ring_source(b.setup.geometry));
  for (int step = 0; step < 6; ++step) forest.step(forest.stable_dt());
  cfd::Vec3 sum{0, 0, 0};
  for (const cfd::ForceMoment& l : forest.wall_load_by_part()) sum = sum + l.force;
  const cfd::Vec3 total = forest.wall_load().force;
  ASSERT_GT(std::fabs(total[0]), 0.0);
  EXPECT_NEAR(sum[0], total[0], 1e-12 * std::fabs(total[0]));
  EXPECT_NEAR(sum[1], total[1], 1e-12 * std::fabs(total[0]));
}

}  // namespace
}  // namespace beamride::coupling

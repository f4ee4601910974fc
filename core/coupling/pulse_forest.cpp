#include "core/coupling/pulse_forest.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/cfd/immersed.hpp"
#include "core/coupling/coupled_body.hpp"
#include "core/coupling/pulse_grid.hpp"
#include "core/coupling/pulse_loop.hpp"

namespace beamride::coupling {

void shift_gas_velocity(cfd::AmrSolver& solver, const cfd::Vec3& dv) {
  const double half_dv2 = 0.5 * cfd::dot(dv, dv);
  solver.update_cells([&](const cfd::AmrCell& c, double* u) {
    // the block's fluid mask: 1 where the cell holds fluid, 0 in a solid cell (kappa = 0)
    const double f = c.kappa > 0.0 ? 1.0 : 0.0;
    const std::size_t n = c.plane;
    shift_cell(u[cfd::IM1 * n], u[cfd::IM2 * n], u[cfd::IM3 * n], u[cfd::IEN * n], u[cfd::IDN * n], f, dv,
               half_dv2);
  });
}

PulseEstimate forest_plan(const PulseSetup& setup, const PulseRefinement& r) {
  PulseEstimate p = detail::plan(setup);
  const int tree = r.patch << r.max_level;  // finest cells per tree side
  const auto whole = [tree](int cells) { return (cells + tree - 1) / tree * tree; };
  const double h = p.spacing_m;
  const int nx = whole(p.cells[0]);
  p.box[0][1] = p.box[0][0] + nx * h;
  if (p.mode == PulseMode::axisymmetric) {
    const int nr = whole(p.cells[1]);
    p.cells = {nx, nr, 1};
    p.box[1] = {0.0, nr * h};
  } else {
    const int half = whole(p.cells[1] / 2);  // the half width, whole trees each side of the axis
    p.cells = {nx, 2 * half, p.symmetric ? half : 2 * half};
    p.box[1] = {-half * h, half * h};
    p.box[2] = {p.symmetric ? 0.0 : -half * h, half * h};
  }
  p.cell_count = std::size_t(p.cells[0]) * p.cells[1] * p.cells[2];
  return p;
}

cfd::AmrOptions forest_options(const PulseEstimate& plan, const PulseRefinement& r,
                               double reference_radius_m) {
  cfd::AmrOptions o;
  const bool axisym = plan.mode == PulseMode::axisymmetric;
  o.dim = axisym ? 2 : 3;
  o.axisymmetric = axisym;
  const int tree = r.patch << r.max_level;
  for (int d = 0; d < o.dim; ++d) o.trees[d] = plan.cells[d] / tree;
  o.box = plan.box;
  o.patch = r.patch;
  o.min_level = r.min_level;
  o.max_level = r.max_level;
  o.threshold = r.threshold;
  o.coarsen_fraction = r.coarsen_fraction;
  o.regrid_every = r.regrid_every;
  o.far_distance = r.far_distance_radii * reference_radius_m;
  o.far_levels = r.far_levels;
  return o;
}

namespace detail {

namespace {
// The finest spacing and the max_level cells along each active direction of a forest.
double finest_h(const cfd::AmrOptions& o) {
  return (o.box[0][1] - o.box[0][0]) / (double(o.trees[0]) * double(o.patch << o.max_level));
}
int finest_cells(const cfd::AmrOptions& o, int d) {
  return o.trees[d] * (o.patch << o.max_level);
}
}  // namespace

cfd::RefineRegion kernel_region(const cfd::AmrOptions& forest, const std::vector<KernelPoint>& points,
                                double width_m, bool mirror_z) {
  const double h = finest_h(forest), cut = kernel_cutoff(width_m);
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const KernelPoint& p : points)
    for (int d = 0; d < forest.dim; ++d)
      lo[d] = std::min(lo[d], p.position[d]), hi[d] = std::max(hi[d], p.position[d]);
  cfd::RefineRegion r;
  r.shape = cfd::RefineRegion::Shape::box;
  r.lo = {forest.box[0][0], forest.box[1][0], forest.box[2][0]};
  r.hi = {forest.box[0][1], forest.box[1][1], forest.box[2][1]};
  for (int d = 0; d < forest.dim; ++d) {
    if (!(lo[d] <= hi[d])) continue;  // no points: the whole box (nothing will be deposited)
    const double o = forest.box[d][0];
    const int n = finest_cells(forest, d);
    // deposit_with_kernel's lattice is the cells from floor((lo - cut) / h) to floor((hi + cut) / h);
    // one more each side keeps the block's clamping at the box sides the only one
    int a = std::clamp(int(std::floor((lo[d] - cut - o) / h)) - 1, 0, n - 1);
    const int b = std::clamp(int(std::floor((hi[d] + cut - o) / h)) + 1, 0, n - 1);
    if (mirror_z && d == 2) a = 0;  // the mirror image below z = 0 reads the cells from the plane
    r.lo[d] = o + a * h;
    r.hi[d] = o + (b + 1) * h;
  }
  return r;
}

ForestDeposit deposit_on_forest(cfd::AmrSolver& solver, const cfd::RefineRegion& region,
                                const cfd::SolidShape& shape, const std::vector<KernelPoint>& points,
                                double width_m, bool mirror_z, double internal_fraction,
                                const cfd::DepositionSource& source) {
  const cfd::AmrOptions& o = solver.amr_options();
  const double h = finest_h(o);
  // the uniform block of the forest's max_level lattice over the region
  std::array<int, 3> cells{1, 1, 1};
  std::array<std::array<double, 2>, 3> box = o.box;
  int first[3] = {0, 0, 0};
  for (int d = 0; d < o.dim; ++d) {
    first[d] = int(std::llround((region.lo[d] - o.box[d][0]) / h));
    cells[d] = int(std::llround((region.hi[d] - region.lo[d]) / h));
    box[d] = {o.box[d][0] + first[d] * h, o.box[d][0] + (first[d] + cells[d]) * h};
  }
  const cfd::Grid grid = o.axisymmetric ? cfd::Grid::axisymmetric(cells[0], cells[1], box[0], box[1])
                                        : cfd::Grid::uniform(cells, box);
  const cfd::ImmersedBoundary body(grid, shape, cfd::WallModel::cut_cell);
  const cfd::CutCellGeometry& cut = *body.cut_cells();
  KernelBlock block;
  block.grid = &grid;
  block.fluid = body.fluid_mask();
  block.distance = shape.distance;
  block.kappa = cut.kappa();
  block.mirror_z = mirror_z && box[2][0] == 0.0;
  const KernelDeposit k = deposit_with_kernel(block, points, width_m);

  // each forest cell with a block cell's centre: the block's fluid fraction checked, its energy added
  const cfd::Extent& e = grid.extent();
  // the forest's cells on this rank; the counts summed over the ranks, a rank's refusal agreed by all
  ForestDeposit res;
  res.in_solid_J = k.in_solid_J;
  long off_level = 0, kappa_differs = 0, fluid_cells = 0;
  cfd::Vec3 where{0, 0, 0};
  solver.update_cells([&](const cfd::AmrCell& c, double* u) {
    int idx[3] = {0, 0, 0};
    for (int d = 0; d < o.dim; ++d) {
      idx[d] = int(std::floor((c.center[d] - box[d][0]) / h));
      if (idx[d] < 0 || idx[d] >= cells[d]) return;
    }
    if (c.level != o.max_level) {
      if (!off_level++) where = c.center;
      return;
    }
    const std::size_t b = e.index(idx[0], idx[1], idx[2]);
    // the same cut-cell geometry over a lattice of another origin: equal to round-off (1e-15 measured,
    // the sub-cell quadrature's node positions); a cell of another geometry differs by O(1)
    if (std::fabs(c.kappa - cut.kappa()[b]) > 1e-12) {
      if (!kappa_differs++) where = c.center;
      return;
    }
    const double q = k.energy_J[b];
    if (q == 0.0 || !(c.kappa > 0.0)) return;  // a solid cell takes none (the block skips it)
    cfd::deposit_in_cell(u, c.plane, q, c.kappa * c.volume, c.center, internal_fraction, source);
    ++res.cells;
  });
  for (std::size_t b = 0; b < k.energy_J.size(); ++b)
    if (k.energy_J[b] > 0.0 && cut.kappa()[b] > 0.0) res.deposited_J += k.energy_J[b], ++fluid_cells;
  const std::string at = "(" + std::to_string(where[0]) + ", " + std::to_string(where[1]) + ", " +
                         std::to_string(where[2]) + ") m";
  std::exception_ptr refused;
  if (off_level > 0)
    refused = std::make_exception_ptr(std::logic_error(
        "deposit_on_forest: the cell at " + at + " in the source kernel's support is not at max_level"));
  else if (kappa_differs > 0)
    refused = std::make_exception_ptr(
        std::logic_error("deposit_on_forest: the forest's fluid fraction of the cell at " + at +
                         " differs from the uniform block's"));
  solver.agree(refused);
  res.cells = solver.sum(res.cells);
  if (res.cells != fluid_cells)
    throw std::logic_error("deposit_on_forest: " + std::to_string(fluid_cells - res.cells) +
                           " cells of the kernel's support have no forest cell");
  return res;
}

}  // namespace detail

PulseResult run_pulse_forest(const PulseSetup& setup, const PulseRefinement& refinement,
                             const std::function<bool()>& should_stop, const FlowSnapshots& snapshots,
                             cfd::AmrComm comm) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  setup.validate();
  if (setup.solver.walls != cfd::WallModel::cut_cell)
    throw std::invalid_argument(
        "walls: cut_cell with refinement (the forest's body has cut-cell walls only)");
  if (setup.viscous) throw std::invalid_argument("viscous: false with refinement (inviscid patches only)");
  if (setup.steady_initial) throw std::invalid_argument("steady_initial: false with refinement");
  PulseResult res;
  res.grid = forest_plan(setup, refinement);
  const PulseEstimate& plan = res.grid;
  const bool axisym = plan.mode == PulseMode::axisymmetric;
  cfd::AmrOptions amr = forest_options(plan, refinement, setup.vehicle.reference_radius_m);
  if (const std::string bad = cfd::check(amr); !bad.empty())
    throw std::invalid_argument("refinement: " + bad);
  const double bytes = double(cfd::amr_estimated_bytes(amr, 1.0));
  if (bytes > setup.max_memory_bytes)
    throw std::invalid_argument(
        "resolution: the forest of " + std::to_string(plan.cells[0]) + " x " + std::to_string(plan.cells[1]) +
        " x " + std::to_string(plan.cells[2]) + " finest cells needs up to " + std::to_string(bytes / 1e9) +
        " GB, over the limit of " + std::to_string(setup.max_memory_bytes / 1e9) + " GB");
  res.grid.memory_bytes = bytes;
  const vehicle::Vehicle& v = setup.vehicle;
  const optics::TraceResult trace = detail::trace_beam(setup, res);
  res.source_width_m = detail::source_width(setup, plan.spacing_m);
  const std::vector<KernelPoint> points =
      detail::source_points(plan, trace, setup.source, res.source_width_m);
  const cfd::RefineRegion support = detail::kernel_region(amr, points, res.source_width_m, plan.symmetric);
  amr.regions.push_back(support);  // the kernel's support at max_level: the block's deposit, cell by cell

  // the forest with the solids and the energy
  const cfd::Primitive ambient{setup.ambient_density_kgm3, {0, 0, 0}, setup.ambient_pressure_Pa};
  // the block's scheme, AUSM-DV's shock fix included (the patches flag shocks as the block:
  // docs/cfd.md, "Adaptive refinement")
  cfd::AmrSolver solver(amr, setup.solver, detail::make_boundaries(plan, ambient), comm);
  const cfd::SolidShape shape = detail::vehicle_shape(setup.geometry, axisym);
  const std::vector<Eigen::Vector3d> ambient_part_N =
      detail::vehicle_in_still_air(solver, setup, plan, shape);
  const auto t_source = Clock::now();
  const detail::ForestDeposit source =
      detail::deposit_on_forest(solver, support, shape, points, res.source_width_m, plan.symmetric,
                                v.pulse.internal_fraction, detail::focal_ring_source(setup.geometry));
  res.source_wall_s = since(t_source);
  const double share = detail::block_share(plan);
  res.deposited_J = share * source.deposited_J;
  res.source_in_solid_J = share * source.in_solid_J;
  const cfd::AmrStats stats = solver.stats();
  res.solid_cells = std::size_t(stats.solid_cells);
  res.cut_cells = std::size_t(stats.cut_cells);
  res.small_cells = std::size_t(stats.small_cells);
  solver.for_each_cell([&](const cfd::AmrCell& c) {  // every cell on rank 0, none on the others
    if (c.kappa > 0.0) res.min_kappa = std::min(res.min_kappa, c.kappa);
  });
  res.min_kappa = solver.broadcast(res.min_kappa);
  res.threads = solver.threads();
  res.leaf_cells_initial = res.leaf_cells_max = stats.cells;
  res.setup_wall_s = since(t0);

  // flow and body together; the leaf cells of each step, in all and per level
  double leaf_sum = 0.0;
  std::vector<double> level_sum(std::size_t(refinement.max_level) + 1, 0.0);
  const auto take_pictures = detail::picture_clock(snapshots.times_tstar, res, solver, snapshots.take_forest);
  detail::run_coupled(solver, setup, ambient_part_N, res, should_stop, take_pictures, [&] {
    const cfd::AmrStats now = solver.stats();
    res.leaf_cells_max = std::max(res.leaf_cells_max, now.cells);
    leaf_sum += double(now.cells);
    for (std::size_t l = 0; l < level_sum.size(); ++l) level_sum[l] += double(now.cells_per_level[l]);
    return double(now.cells);
  });
  res.leaf_cells_mean = res.steps > 0 ? leaf_sum / double(res.steps) : double(res.leaf_cells_initial);
  res.leaf_cells_mean_per_level.resize(level_sum.size());
  double subcycled = 0.0, total = 0.0;
  for (std::size_t l = 0; l < level_sum.size(); ++l) {
    const double mean = res.steps > 0 ? level_sum[l] / double(res.steps) : double(stats.cells_per_level[l]);
    res.leaf_cells_mean_per_level[l] = mean;
    subcycled += std::ldexp(mean, int(l) - refinement.max_level);
    total += mean;
  }
  res.subcycled_update_fraction = total > 0.0 ? subcycled / total : 1.0;
  res.grid.cell_count = std::size_t(std::llround(res.leaf_cells_mean));
  res.threads = solver.threads();
  res.wall_s = since(t0);
  return res;
}

}  // namespace beamride::coupling

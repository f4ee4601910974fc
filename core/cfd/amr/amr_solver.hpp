// Block-structured adaptive refinement on a p4est forest (docs/cfd.md, "Adaptive refinement"): a brick
// of quadtrees (2-D, p4est) or octrees (3-D, p8est) over the box; every leaf holds a patch of n^d cells
// with two ghost layers, advanced with the uniform block's reconstruction and flux row kernels
// (reconstruct/, flux/) and its AUSM-DV shock fix (flux/shock_fix.hpp). Ghost layers are filled each stage
// from face neighbours (same-level copy, coarse-to-fine linear prolongation with MC-limited slopes,
// fine-to-coarse volume average) and at the box by the block's boundary conditions (fill_ghost_cells); the
// coarse face flux at a coarse-fine face is replaced by the mean of the fine faces' fluxes, so mass, momentum
// and energy are conserved to round-off. One global time step (the finest cells' CFL), no subcycling by
// level. Axisymmetric 2-D forests (x, r) weight all of it by the radius: volumes r_c dx dr, radial faces r_f
// dx, r-weighted restriction and refluxing, prolongation about the cells' volume centroids, the axis at r =
// 0. On MPI_COMM_WORLD the forest is partitioned over the ranks (p4est's partition, the neighbours' patches
// exchanged through its ghost layer) with the one-process result bit for bit, with or without a body.
// References: Berger & Colella, J. Comput. Phys. 82 (1989); Burstedde, Wilcox & Ghattas, SIAM J. Sci.
// Comput. 33 (2011) (p4est); Calhoun & Burstedde, ForestClaw (2017).
#pragma once

#include <array>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/cfd/boundary.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::cfd {

// Where the forest is always refined to max_level (a box or a sphere; the geometric tag).
struct RefineRegion {
  enum class Shape { sphere, box } shape = Shape::sphere;
  Vec3 center{0, 0, 0};
  double radius = 0.0;            // sphere
  Vec3 lo{0, 0, 0}, hi{0, 0, 0};  // box
  bool intersects(const Vec3& lo_p, const Vec3& hi_p, int dim) const;
  // The Euclidean distance from the box [lo_p, hi_p] to the region over the first dim directions (0 where
  // they meet).
  double distance(const Vec3& lo_p, const Vec3& hi_p, int dim) const;
};

inline constexpr int kMaxAmrLevel = 12;  // the finest level a forest may have (p4est's quadrants go deeper)

struct AmrOptions {
  int dim = 2;                        // 2 (p4est, x-y; z one inactive cell) or 3 (p8est)
  std::array<int, 3> trees{1, 1, 1};  // the brick of root trees along x, y, z (z: 1 in 2-D)
  std::array<std::array<double, 2>, 3> box{{{0, 1}, {0, 1}, {0, 1}}};
  int patch = 8;  // cells per patch side, even, >= 4
  int min_level = 0, max_level = 2;
  // Gradient tag: a patch is refined where max over its cells and directions of the normalised
  // difference |q(i+1) - q(i-1)| / (2 q(i)), q density or pressure, exceeds `threshold`; a family
  // is coarsened where all of its patches are below coarsen_fraction * threshold.
  double threshold = 0.1;
  double coarsen_fraction = 0.25;
  int regrid_every = 4;               // steps between regrids (0: never)
  std::vector<RefineRegion> regions;  // always at max_level
  // The far-field cap (docs/cfd.md, "Adaptive refinement", the far-field cap): a patch whose box lies at
  // least k far_distance (m) beyond the band a body keeps at max_level (the body's tag reaches at most
  // kGeometryReach + sqrt(d) kWindow finest cells from the surface) and k far_distance from every region
  // is refined no finer than max_level - k, for k up to far_levels, never below min_level: the gradient
  // tag's front is carried on coarser levels as it leaves the body. 0: no cap. Without a body or a
  // region every patch is "far": min_level. far_distance must be at least the diagonal of a patch at
  // min_level + 2 (far_cap_min_distance), so that the caps of face neighbours differ by one level at most
  // where 2:1 balance reaches (the cap and the balance never fight).
  double far_distance = 0.0;
  int far_levels = 12;
  // 2-D only: the forest's (x, y) is the meridional plane (x, r), r = y >= 0, per radian of azimuth as
  // Grid::axisymmetric (cell volumes r_c dx dr, radial faces r_f dx, the geometric source); the side
  // y = 0 may then take BoundaryKind::axis.
  bool axisymmetric = false;
};

// Returns a description of the first bad option ("patch: an even size >= 4"), or empty.
std::string check(const AmrOptions& o);
// The smallest far_distance check accepts: the diagonal of a patch at min_level + 2 (0 where the cap
// removes one level at most, far_levels or max_level - min_level below 2: no two caps then differ by two).
double far_cap_min_distance(const AmrOptions& o);

// One cell of the forest, as for_each_cell reports it.
struct AmrCell {
  Vec3 center;
  double volume;
  const double* u;  // kNumVars conserved values (stride: u[v * plane])
  std::size_t plane;
  int level;
  double kappa = 1.0;  // fluid volume fraction (cut cells, AmrSolver::set_body): 0 solid, 1 full
  double operator[](int v) const { return u[std::size_t(v) * plane]; }
};

// Of the whole forest, on every rank.
struct AmrStats {
  long leaves = 0;
  long cells = 0;
  int finest_level = 0;
  std::vector<long> leaves_per_rank;  // the partition: rank r's leaves (one entry on one process)
  std::vector<long> cells_per_level;  // the leaf cells at level l, l = 0 .. max_level
  // with a body (AmrSolver::set_body): cut cells (0 < kappa, a wall in it), of them the small ones
  // (kappa < 1/2, redistributed), solid cells (kappa = 0), and the patches that carry a geometry
  long cut_cells = 0, small_cells = 0, solid_cells = 0, cut_patches = 0;
  // their windows' cells (what the gathers, image states and redistribution run over) and the windows
  // trimmed to the patch's cells near the body (docs/cfd.md, "Adaptive refinement", cut-cell walls)
  long window_cells = 0, trimmed_windows = 0;
};

// The processes a forest lives on: one (MPI_COMM_SELF), or every rank of MPI_COMM_WORLD, over which it
// is partitioned (docs/cfd.md, "Adaptive refinement"). On the world every AmrSolver call is collective:
// all ranks make the same calls in the same order.
enum class AmrComm { self, world };

// MPI_COMM_WORLD's size and this process's rank in it (MPI initialised if nobody has).
int amr_world_size();
int amr_world_rank();

class AmrForest;  // the p4est/p8est implementation

class AmrSolver {
 public:
  // SolverOptions: gamma, flux, reconstruction, time scheme, cfl, redistribution, shock_fix (AUSM-DV's,
  // the block's flags on each patch; see forest_impl.hpp, detect_shocks); viscous: not on patches,
  // refused. Boundaries: one kind per box side (no side patches), not periodic.
  AmrSolver(const AmrOptions& amr, const SolverOptions& options, const Boundaries& boundaries,
            AmrComm comm = AmrComm::self);
  ~AmrSolver();
  AmrSolver(const AmrSolver&) = delete;
  AmrSolver& operator=(const AmrSolver&) = delete;

  // The initial state; the forest is adapted to it (region and gradient tags) up to max_level.
  void initialize(const std::function<Primitive(const Vec3&)>& state);
  // Adds energy_J as heat, uniformly by volume, to the cells whose centre lies within `radius` of
  // `center`; returns what was deposited (exactly energy_J). Throws if no cell centre is inside.
  double deposit_energy(const Vec3& center, double radius, double energy_J);

  // An embedded body with cut-cell walls (docs/cfd.md, "Adaptive refinement", cut-cell walls on the
  // forest): the uniform block's method (cut_cell.hpp) on the patches near it, which are refined to
  // max_level and kept there (the design rule). After initialize and before the first step (the
  // forest is adapted to the body and sampled again from initialize's state, solid cells included).
  // Throws std::invalid_argument naming what breaks the rule (a window cell off max_level, an image
  // point beyond a window, a cell split by a wall thinner than it), std::logic_error before initialize
  // or after a step, the same on every rank. The shape's distance must be a distance (|grad phi| <= 1):
  // the tag bounds it.
  void set_body(const SolidShape& shape, const RigidMotion& motion = {});
  void set_wall_motion(const RigidMotion& motion);
  // The load on the body over the last step (the stages' loads with the time scheme's weights, as
  // Solver::wall_load): force, and moment about RigidMotion::center.
  ForceMoment wall_load() const;
  bool has_body() const;                   // set_body has given it one
  const RigidMotion& wall_motion() const;  // the body's motion (set_body, set_wall_motion)
  // Wall loads by part, as Solver::set_wall_parts (docs/cfd.md, "Wall loads by part"): every window
  // tags its geometry's cut cells with part_of (cut_wall_parts, the block's rule), and each cut cell's
  // load is counted once, by the patch that owns it; wall_load_by_part()[p] is part p's share of
  // wall_load() with the same stage weights. After set_body (which clears them, as the block's), kept
  // through regrids. Throws std::logic_error without a body, std::invalid_argument for a part outside
  // [0, parts).
  void set_wall_parts(int parts, const std::function<WallPart(const Vec3& fluid_point)>& part_of);
  const std::vector<ForceMoment>& wall_load_by_part() const;
  // The load by part of the current state (the walls' fluxes from its primitives, nothing changed).
  std::vector<ForceMoment> current_wall_load_by_part();
  // fn(cell, u) for every cell this rank holds, in leaf order; it may change the cell's conserved values
  // u[v * cell.plane] (densities per fluid volume kappa V, as AmrCell reports them). The coupling's
  // frame shift and heat use it. Collective on several ranks (each rank visits its own cells).
  void update_cells(const std::function<void(const AmrCell& cell, double* u)>& fn);

  double stable_dt();
  void step(double dt);  // one step of the time scheme; regrids every regrid_every steps after it
  long advance(double t_end, long max_steps, const std::function<void()>& after_step = {});
  void regrid();

  Totals totals() const;  // over fluid volumes kappa V; the same on every rank (summed on rank 0 in leaf
                          // order, as one process)
  AmrStats stats() const;
  double finest_spacing(int dir) const;      // the spacing of max_level cells
  double spacing(int dir, int level) const;  // the spacing of cells at `level`
  // Every cell in leaf order. On several ranks: rank 0 visits every cell of the forest (gathered to it in
  // the global leaf order), the others none.
  void for_each_cell(const std::function<void(const AmrCell&)>& fn) const;
  std::size_t patch_bytes() const;  // bytes of one patch's arrays
  double time() const;
  long steps() const;
  // OpenMP threads over patches: SolverOptions::threads, or (0) OpenMP's default while the forest holds
  // at least 32768 cells and one below, as the uniform block. Returns the largest team OpenMP has given
  // a loop over patches so far (1 inside another parallel region with nesting off).
  int threads() const;
  const AmrOptions& amr_options() const;
  int rank() const;                      // in the forest's communicator (0 on one process)
  int ranks() const;                     // its size
  double broadcast(double value) const;  // rank 0's value on every rank
  long sum(long value) const;            // the sum of every rank's value (integers: exact), on every rank
  // Rethrows on every rank the exception of the lowest rank that has one (local: this rank's, or
  // null), so that an error on one rank (an output file) ends them all; nothing if none has.
  void agree(std::exception_ptr local) const;

 private:
  std::unique_ptr<AmrForest> impl_;
  AmrOptions amr_;
  double first_dt_ = 0.0;
};

// Bytes of the forest's patch arrays if every leaf were at max_level somewhere in a fraction `fill` of
// the box (the memory estimate a case checks against its limit).
std::size_t amr_estimated_bytes(const AmrOptions& o, double fill);

// The shock radius of a blast on the forest: measured_shock_radius's shells, cells weighted by volume
// (on rank 0, the same value returned on every rank).
double measured_shock_radius(const AmrSolver& solver, const Vec3& center, double ambient_rho);

}  // namespace beamride::cfd

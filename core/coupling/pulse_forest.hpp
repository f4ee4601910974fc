// The coupled pulse on the adaptive forest (docs/coupling.md, "The pulse on the forest"): run_pulse's
// vehicle, beam, energy, body and time loop on a cfd::AmrSolver whose finest level has the case's
// cells per radius, max_level kept near the vehicle (the cut-cell windows' rule) and over the source
// kernel's support, the rest of the box refined by the gradient tag (the blast front). Compiled into the
// forest's library (beamride_amr), which links the block's core.
#pragma once

#include <functional>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/cfd/energy_deposition.hpp"
#include "core/coupling/pulse.hpp"
#include "core/coupling/source_kernel.hpp"

namespace beamride::coupling {

// The case's `refinement` (the cfd case's fields, cfd::AmrOptions' meaning).
struct PulseRefinement {
  int min_level = 0, max_level = 2;
  int patch = 8;  // a case file's default: default_patch
  double threshold = 0.1;
  double coarsen_fraction = 0.25;
  int regrid_every = 4;
  // The far-field level cap (cfd::AmrOptions::far_distance in reference radii, far_levels; 0: none).
  double far_distance_radii = 0.0;
  int far_levels = 12;
};

// A case's cells per patch side when it names none: 16 at 64 finest cells per radius and above, else 8.
// 16-cell patches run the pulse in 0.61-0.80 of the time of 8-cell ones at 64-384 cells per radius, with
// the same answer to 1e-4 (their fixed costs, the cut-cell windows' above all, over 4 times the cells);
// below 64 the larger trees (patch 2^max_level finest cells) enlarge the box by up to a tree, 1.6 radii
// at 20 cells on levels 0-1 (docs/coupling.md, "The pulse on the forest", the patch size).
inline int default_patch(int cells_per_radius) {
  return cells_per_radius >= 64 ? 16 : 8;
}

// The uniform plan's box enlarged (never shrunk) to whole trees of patch 2^max_level finest cells per
// direction: the far x end and the lateral half width grow (the axis, the symmetry plane stay).
PulseEstimate forest_plan(const PulseSetup& setup, const PulseRefinement& refinement);
// The forest of that plan (trees, box, levels, the axisymmetric (x, r) plane or 3-D), without regions;
// the far-field cap's distance in metres from the vehicle's reference radius.
cfd::AmrOptions forest_options(const PulseEstimate& plan, const PulseRefinement& refinement,
                               double reference_radius_m);

// The pulse on the forest. Refuses (std::invalid_argument naming the field) staircase walls, viscous
// flow and a steady initial flow; the memory estimate (cfd::amr_estimated_bytes, every leaf at
// max_level: the bound) against max_memory_bytes ("resolution: ...").
// comm world: one pulse over every rank of MPI_COMM_WORLD (the forest partitioned over them, every
// call collective; the result the one-process pulse's, bit for bit, on every rank). should_stop, if
// given, must answer the same on every rank. snapshots: its take_forest at its times (FlowSnapshots), on
// every rank.
PulseResult run_pulse_forest(const PulseSetup& setup, const PulseRefinement& refinement,
                             const std::function<bool()>& should_stop = {},
                             const FlowSnapshots& snapshots = {}, cfd::AmrComm comm = cfd::AmrComm::self);

namespace detail {

struct ForestDeposit {
  double deposited_J = 0;  // into the forest's fluid cells (J; per radian axisymmetric; summed over the
                           // uniform block's cells in its order, the same on every rank)
  double in_solid_J = 0;   // the kernels' share over the solids, given to their gas
  long cells = 0;          // the forest cells that received energy (on every rank)
};

// The kernel's support in the forest's box as a box of whole max_level cells (the points' extent
// with the kernel's cutoff and one cell more, as deposit_with_kernel's lattice), from z = 0 with the
// symmetry plane.
cfd::RefineRegion kernel_region(const cfd::AmrOptions& forest, const std::vector<KernelPoint>& points,
                                double width_m, bool mirror_z);
// The points spread by the source kernel (deposit_with_kernel on a uniform block of the forest's
// max_level lattice over `region`, its cut-cell geometry from `shape`) and deposited as
// cfd::deposit_energy does into the forest cell with each block cell's centre. Throws std::logic_error
// where a forest cell's fluid fraction differs from the block's, or where a cell of the region is not
// at max_level.
ForestDeposit deposit_on_forest(cfd::AmrSolver& solver, const cfd::RefineRegion& region,
                                const cfd::SolidShape& shape, const std::vector<KernelPoint>& points,
                                double width_m, bool mirror_z, double internal_fraction,
                                const cfd::DepositionSource& source);

}  // namespace detail
}  // namespace beamride::coupling

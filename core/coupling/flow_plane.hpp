// The pressure on a pulse's symmetry plane, averaged on tiles: the single_pulse study's pictures of the
// flow (docs/coupling.md, "Pictures of the flow"), of the uniform block and of the forest alike. The plane
// is the (x, r) plane of an axisymmetric pulse, in 3-D the cells at z = 0 (the block's layer nearest z = 0;
// the forest's cells whose z range holds z = 0, or the box's first layer when it starts above it). Tiles
// are squares of s x s finest cells, s the smallest that fits at most `max_tiles` across either
// direction; tile (a, b) has the index b * tiles_x + a. A tile averages over its fluid cells (cut cells
// with any fluid count whole, solid ones not), by area: on the forest a coarser cell counts as the
// finest cells it covers, so one level over the block's lattice gives the block's tiles.
#pragma once

#include <cstdint>
#include <vector>

namespace beamride::cfd {
class Solver;
class AmrSolver;
}  // namespace beamride::cfd

namespace beamride::coupling {

struct PlaneTile {
  std::int64_t index = 0;
  double x_m = 0, y_m = 0;  // the mean centre of its fluid cells
  double p_Pa = 0;          // their mean pressure
};

// The tiles with fluid, in index order.
std::vector<PlaneTile> plane_tiles(cfd::Solver& solver, int max_tiles);
// The same on the forest, the pressure from its conserved state with the gas's gamma. On several ranks:
// the tiles on rank 0, none on the others (collective: AmrSolver::for_each_cell).
std::vector<PlaneTile> plane_tiles(const cfd::AmrSolver& solver, double gamma, int max_tiles);

}  // namespace beamride::coupling

// Cell-centre gradients by Green-Gauss with face values averaged from the two cells
// (Blazek, Computational Fluid Dynamics, §5.3): grad q_c = (1/V) sum_f (q_f - q_c) S_f,out. The
// q_c term vanishes because a cell's area vectors sum to zero (grid.hpp), and it makes an inactive
// direction (one cell) contribute nothing. On a uniform block this is the central difference
// (q_{i+1} - q_{i-1}) / (2 dx).
//
// Face gradients ("edge-normal correction", Blazek §5.4.2; Weiss et al., AIAA J. 37(1), 1999): the
// average of the two cells' gradients with its component along the line joining the centres replaced
// by the compact difference,
//   grad q_f = avg + [(q_R - q_L)/L - avg . e] e,   e = (x_R - x_L)/L,
// second order, and on a uniform block exactly (q_R - q_L)/dx normal to the face with the averaged
// central differences along it.
#pragma once

#include <cstddef>

#include "core/cfd/grid.hpp"

namespace beamride::cfd {

// Gradient of q (one value per cell, ghosts included) at every cell of the box [-1, n] in the active
// directions (interior only in inactive ones), into g[0..2] (x, y, z components, same indexing).
// Ghost cells of the first layer need the second ghost layer filled.
void cell_gradients(const Grid& grid, const double* q, double* const g[3], int threads);

// Active directions of a block (more than one cell).
inline bool active(const Extent& e, int d) {
  return e.n(d) > 1;
}

}  // namespace beamride::cfd

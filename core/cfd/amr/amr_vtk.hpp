// Legacy VTK output of a forest, readable by ParaView beside the uniform block's flow.vtk
// (docs/cfd.md, "Adaptive refinement"): an UNSTRUCTURED_GRID of the leaves' cells, voxels in 3-D and
// pixels in the (x, y) plane in 2-D, each cell with its own corner points (no point is shared, so a
// coarse-fine face needs no hanging-node care), binary big-endian float32. Cell data: density,
// pressure, velocity, level (0 the root trees' patches) and fluid_fraction (the cut cells' kappa: 0
// solid, 1 without a body).
#pragma once

#include <ostream>
#include <string>

#include "core/cfd/amr/amr_solver.hpp"

namespace beamride::cfd {

// gamma: the gas's ratio of specific heats (the pressure from the conserved energy).
void write_vtk(const AmrSolver& solver, double gamma, std::ostream& out, const std::string& title);

}  // namespace beamride::cfd

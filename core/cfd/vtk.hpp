// Legacy VTK output readable by ParaView: STRUCTURED_POINTS with cell data for uniform blocks,
// STRUCTURED_GRID of the cell centres with point data for curvilinear ones. Binary (big-endian float32).
#pragma once

#include <ostream>

#include "core/cfd/solver.hpp"

namespace beamride::cfd {

// Writes density, velocity, pressure (and the fluid mask when there is a body) of the current solution.
void write_vtk(Solver& solver, std::ostream& out, const std::string& title = "beamride cfd");

}  // namespace beamride::cfd

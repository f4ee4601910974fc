// The wall verification cases of `beamride cfd` (docs/cfd.md, "Wall verification cases"):
// supersonic_vortex (Aftosmis, Gaitonde & Tavares, AIAA J. 33(11), 1995), bow_shock (Billig,
// J. Spacecraft Rockets 4(6), 1967) and wedge (the theta-beta-M relation), each marched to a steady
// state with Solver::solve_steady and measured against its reference. The walls are immersed solids
// given by their signed distance, put into the solver by the case's wall model (wall_models() in
// cfd_case.hpp), except the body-fitted wedge, whose ramp is the block's lower side.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "core/cfd/exact_flows.hpp"
#include "core/cfd/solver.hpp"
#include "studies/cfd/cfd_case.hpp"

namespace beamride::studies {

// Sets the case's block (cells and box) from its resolution and geometry (parse_cfd_case calls it).
void lay_out_wall_case(CfdCase& c);

// The case's solver: grid, boundaries, initial flow and solids (with the case's wall model).
cfd::Solver make_wall_case_solver(const CfdCase& c);

// Marches the case to a steady state and writes DIR/summary.json, DIR/profile.csv, DIR/flow.vtk (and
// DIR/shock.csv for wedge); returns the summary.
nlohmann::json run_wall_case(const CfdCase& c, const std::string& out_dir);

// --- the measurements (also called by the tests) ---

// Volume-weighted L1 and the largest |rho - rho_exact(r)| over the interior fluid cells, r the
// distance of the cell centre from the z axis.
struct DensityErrors {
  double l1 = 0.0, linf = 0.0;
  std::size_t cells = 0;
};
DensityErrors vortex_density_errors(cfd::Solver& s, const cfd::IsentropicVortex& v);

// The x where the pressure along the first cell row (the stagnation line, half a cell off it) first
// exceeds p_threshold, scanning downstream from the inflow; linear between the two cell centres.
// Throws std::runtime_error when it never does.
double stagnation_line_shock_x(cfd::Solver& s, double p_threshold);

// The oblique shock of the wedge: in each column of cells whose centres lie in [x_from, x_to], the
// point where the pressure first exceeds p_mid coming down from the top of the block (linear between
// the two cell centres). The shock angle is that of the line from the ramp's corner (the origin) to
// the farthest station's point; the least-squares line through all of them gives the shock's slope
// and its height at the corner (its offset: a shock leaving the corner has none).
struct ShockLine {
  std::vector<std::array<double, 2>> points;
  double angle_deg = 0.0;       // atan(y / x) of the farthest station
  double line_angle_deg = 0.0;  // atan(slope) of the least-squares line
  double offset_m = 0.0;        // the line's height at x = 0
};
ShockLine measure_shock_line(cfd::Solver& s, double x_from, double x_to, double p_mid);

}  // namespace beamride::studies

// Runs a flow-solver case and writes its outputs (docs/cfd.md): DIR/summary.json, DIR/profile.csv
// (x, rho, u, v, w, p along the case's probe line), DIR/flow.vtk, and DIR/forces.csv for blast_body.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "studies/cfd/cfd_case.hpp"

namespace beamride::studies {

// Returns the summary (also written to DIR/summary.json). Solver errors propagate (exit status 1).
nlohmann::json run_cfd_case(const CfdCase& c, const std::string& out_dir);

}  // namespace beamride::studies

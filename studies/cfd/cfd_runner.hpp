// Runs a flow-solver case and writes its outputs (docs/cfd.md): DIR/summary.json, DIR/profile.csv
// (x, rho, u, v, w, p along the case's probe line), DIR/flow.vtk, and DIR/forces.csv for blast_body.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

#include "studies/cfd/cfd_case.hpp"

namespace beamride::studies {

// Returns the summary (also written to DIR/summary.json). Solver errors propagate (exit status 1).
nlohmann::json run_cfd_case(const CfdCase& c, const std::string& out_dir);
// What every case's summary says of the run's size, speed and scheme: cells, grid, wall_s,
// cell_updates_per_s (cells x updates / wall_s; updates: time steps or steady iterations), threads,
// memory_bytes, flux, reconstruction, time_scheme.
void summarize_size_and_scheme(nlohmann::json& summary, const cfd::Solver& s, const CfdCase& c, long updates,
                               double wall_s);
// The scheme alone (flux, reconstruction, time_scheme), and the mass and energy before and after
// (mass_*, energy_*_J, energy_relative_change): the parts a forest's run reports alike.
void summarize_scheme(nlohmann::json& summary, const CfdCase& c);
void summarize_totals(nlohmann::json& summary, const cfd::Totals& t0, const cfd::Totals& t1);
// A forest's shape in a summary's `refinement` object: dim, axisymmetric, patch, min_level, max_level,
// trees, finest_spacing_m.
void summarize_forest(nlohmann::json& refinement, const cfd::AmrOptions& a, const cfd::AmrSolver& s);

// The memory the case's solver will take, before it is allocated: the solver's bytes per cell
// (ghost layers included) measured on a block of at most 8 cells a side with the case's options and
// body, times the case's cells with ghosts, plus 64 MiB for the rest of the process. Its arrays
// grow with the cells and its row scratch only with the longest row, so the small block's figure
// per cell is an upper bound (docs/cfd.md, "Memory").
std::uint64_t estimate_cfd_memory_bytes(const CfdCase& c);

}  // namespace beamride::studies

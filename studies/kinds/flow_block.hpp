// A flow block over the case's memory limit, or a flow whose cost is over its bounds, as the input
// problems the pulse and aero kinds report (before anything is allocated or run).
#pragma once

#include <fmt/format.h>

#include <string>
#include <vector>

#include "core/coupling/pulse.hpp"
#include "optimizers/nearest_names.hpp"
#include "studies/files/input_error.hpp"

namespace beamride::studies {

// Throws InputError (source) when the block's estimate is over max_bytes.
inline void check_flow_block_memory(const coupling::PulseEstimate& e, double max_bytes,
                                    const std::string& source) {
  if (e.memory_bytes <= max_bytes) return;
  throw InputError(
      source,
      InputIssue{"/resolution", fmt::format("a flow block within max_memory_GB = {} GB", max_bytes / 1e9),
                 fmt::format("{} x {} x {} cells, about {:.3g} GB", e.cells[0], e.cells[1], e.cells[2],
                             e.memory_bytes / 1e9)});
}

// The most cell updates (steps x cells) a case may cost: about 12 days of one core at the flow
// solver's 10 M cell updates a second (README, "Limits").
inline constexpr double kMaxCellUpdates = 1e13;

// Throws InputError (source) when the flow's lower bound of steps (min_steps: coupling::minimum_steps
// or minimum_aero_steps) is over max_steps (at /max_steps) or its steps x cells over kMaxCellUpdates
// (at /resolution); `why` says where the steps come from.
inline void check_flow_cost(const coupling::PulseEstimate& e, double min_steps, long max_steps,
                            const std::string& why, const std::string& source) {
  if (!(min_steps <= static_cast<double>(max_steps)))
    throw InputError(
        source,
        InputIssue{"/max_steps", fmt::format("a flow that ends within max_steps = {} steps", max_steps),
                   fmt::format("at least {:.3g} steps ({})", min_steps, why)});
  const double updates = min_steps * static_cast<double>(e.cell_count);
  if (!(updates <= kMaxCellUpdates))
    throw InputError(source, InputIssue{"/resolution",
                                        fmt::format("a flow of at most {:.0e} cell updates (steps x cells)",
                                                    kMaxCellUpdates),
                                        fmt::format("at least {:.3g} steps x {} cells = {:.3g} ({})",
                                                    min_steps, e.cell_count, updates, why)});
}

// The walls of a pulse or aero case's solids (its "walls"): the staircase of wall faces or cut cells
// (docs/cfd.md, "Cut-cell walls"). Throws InputError (source) at /walls for another name (with the
// nearest one) and for cut cells with viscous flow (they are inviscid only).
inline cfd::WallModel parse_case_walls(const std::string& walls, bool viscous, const std::string& source) {
  const std::vector<std::string> names{"staircase", "cut_cell"};
  if (walls == "staircase") return cfd::WallModel::staircase;
  if (walls != "cut_cell")
    throw InputError(source, InputIssue{"/walls", "a wall model: staircase or cut_cell",
                                        "'" + walls + "'" + opt::did_you_mean(walls, names)});
  if (viscous)
    throw InputError(source,
                     InputIssue{"/walls", "staircase with viscous: true (cut-cell walls are inviscid only)",
                                "'cut_cell'"});
  return cfd::WallModel::cut_cell;
}

// The input issue of cut-cell walls on a block the solver refuses (cells holding fluid on both sides
// of a wall thinner than them, with over a quarter of the cell on the minor side), `found` saying what.
inline InputIssue refused_cut_cells_issue(const std::string& found) {
  return {"/walls",
          "staircase, or cut_cell at a resolution where no cell holds more than a quarter of itself on the "
          "minor side of a wall (docs/coupling.md, \"Cut-cell walls\")",
          found};
}

// run() (a pulse or an aero point), with the solver's refusal of such a block (cfd::CutCellsRefused,
// found when the solver takes the solids) as an InputError (source) at /walls.
template <class Run>
auto refusing_thin_cut_cells(const std::string& source, Run&& run) -> decltype(run()) {
  try {
    return run();
  } catch (const cfd::CutCellsRefused& e) {
    throw InputError(source, refused_cut_cells_issue(e.what()));
  }
}

}  // namespace beamride::studies

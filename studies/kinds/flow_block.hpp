// A flow block over the case's memory limit as the input problem the pulse and aero kinds report at
// /resolution (before anything is allocated).
#pragma once

#include <fmt/format.h>

#include <string>

#include "core/coupling/pulse.hpp"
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

}  // namespace beamride::studies

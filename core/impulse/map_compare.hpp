// Two impulse data-maps side by side (beamride datamap compare, docs/datamap.md): both evaluated by
// their own interpolants at the same points of a slice at fixed z and tilt (tilt-aligned frame), and
// their largest differences.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "core/impulse/datamap.hpp"

namespace beamride::impulse {

struct SliceComparison {
  double z_m = 0, tilt_rad = 0;
  // The y nodes of both maps inside the y range they share (all nodes of both when they share none),
  // increasing, without repeats (nodes closer than 1e-9 m are one).
  std::vector<double> y_m;
  std::vector<std::optional<Increment>> a, b;  // nothing where a map's lookup is outside (beam_lost)
  // components 0–2: ΔU, ΔV, ΔW (m/s); 3–5: ΔP, ΔQ, ΔR (rad/s); over the points where both have values
  std::array<double, 6> max_abs_difference{};
  std::size_t common = 0;  // points where both have values
};

// Both maps as they are (the caller scales one to the other's vehicle when they differ).
SliceComparison compare_slice(const DataMap& a, const DataMap& b, double z_m, double tilt_rad);

}  // namespace beamride::impulse

// The pulse's impulse along the wall (docs/coupling.md, "The impulse along the wall"): each surface part
// of the vehicle cut into bins of equal length along its meridional coordinate — the radius on the
// mirror, the base, the forebody and the shroud's end faces, the station on the shroud's two
// cylinders — so that where on a part its impulse is made can be compared between grids (the bins are
// lengths, not cells). The flow solvers' wall parts carry the bins: part q, bin b is wall part
// q * bins + b.
#pragma once

#include <vector>

#include "core/cfd/solver.hpp"
#include "core/vehicle/geometry.hpp"

namespace beamride::coupling {

// The most bins per part: the flow solvers hold at most 255 wall parts.
inline constexpr int kMaxWallBins = 255 / vehicle::kSurfaceParts;

struct WallBin {
  vehicle::SurfacePart part = vehicle::SurfacePart::mirror;
  int bin = 0;
  bool along_station = false;  // the bin's coordinate: the station s (true) or the radius r
  double lo_m = 0, hi_m = 0;   // its range of that coordinate
  double area_m2 = 0;          // the whole revolved surface's area in the bin
};

// The bins of every part of g (kSurfaceParts x bins, part-major; a part g lacks has bins of zero
// area). Throws std::invalid_argument for bins outside [1, kMaxWallBins].
std::vector<WallBin> wall_bins(const vehicle::LightcraftGeometry& g, int bins);

// The bin of part `part` holding the meridional point (r, station s): its coordinate clamped to the
// part's range.
int wall_bin_of(const vehicle::LightcraftGeometry& g, vehicle::SurfacePart part, double r_m, double station_m,
                int bins);

}  // namespace beamride::coupling

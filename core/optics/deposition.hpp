// The absorbed laser energy on a fine cylindrical grid around the focal ring (paper Section II.D:
// "ray-tracing is conducted on a denser grid ... and the deposited distribution is interpolated to
// the grid for flowfield computation"). A plain value: cell energies in joules, cylindrical cells
// (r, φ, x) in the body frame, φ from +y towards +z; resample_to_cartesian() hands it to a
// Cartesian flow-solver block, conserving energy.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cstddef>
#include <vector>

#include "core/vehicle/geometry.hpp"

namespace beamride::optics {

struct DepositionGrid {
  double r_min_m = 0, r_max_m = 0;  // annular region r_min <= r < r_max
  double x_min_m = 0, x_max_m = 0;  // body x
  int nr = 0, nphi = 0, nx = 0;
  std::vector<double> energy_J;  // index(ir, iphi, ix) = (ix * nphi + iphi) * nr + ir

  // A zeroed grid; throws std::invalid_argument for empty or inverted bounds.
  static DepositionGrid make(double r_min_m, double r_max_m, double x_min_m, double x_max_m, int nr, int nphi,
                             int nx);
  // The cavity under the shroud: r_f ± (shroud inner radius - r_f), shroud aft face to mirror rim.
  // Its extent scales with the geometry; the cell counts do not.
  static DepositionGrid around_focal_ring(const vehicle::LightcraftGeometry& g, int nr = 40, int nphi = 64,
                                          int nx = 80);

  std::size_t index(int ir, int iphi, int ix) const {
    return (static_cast<std::size_t>(ix) * nphi + iphi) * nr + ir;
  }
  double dr() const { return (r_max_m - r_min_m) / nr; }
  double dphi() const;
  double dx() const { return (x_max_m - x_min_m) / nx; }
  double cell_volume(int ir) const;                             // exact annular-sector volume (m³)
  Eigen::Vector3d cell_centre(int ir, int iphi, int ix) const;  // body frame
  double energy_density(int ir, int iphi, int ix) const {
    return energy_J[index(ir, iphi, ix)] / cell_volume(ir);
  }
  double total_energy() const;
  // Cell containing a body-frame point, or false when outside.
  bool locate(const Eigen::Vector3d& p, int& ir, int& iphi, int& ix) const;
};

// A Cartesian block: cells of size spacing_m, cell (i, j, k) spans origin + spacing·[(i, j, k), (i+1, j+1,
// k+1)).
struct CartesianEnergy {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  double spacing_m = 0;
  std::array<int, 3> cells{0, 0, 0};
  std::vector<double> energy_J;  // index (k * ny + j) * nx + i, i along x
  double outside_J = 0;          // deposited energy that fell outside the block
};

// Each cylindrical cell is split into `sub` × `sub` × `sub` sub-cells of equal volume whose energy
// goes to the Cartesian cell holding the sub-cell's centre: exact conservation, resolution-limited
// placement. Throws for sub < 1 or a non-positive spacing.
CartesianEnergy resample_to_cartesian(const DepositionGrid& grid, const Eigen::Vector3d& origin_m,
                                      double spacing_m, const std::array<int, 3>& cells, int sub = 2);

}  // namespace beamride::optics

// The absorbed laser energy on a fine cylindrical grid around the focal ring (paper Section II.D:
// "ray-tracing is conducted on a denser grid ... and the deposited distribution is interpolated to
// the grid for flowfield computation"). A plain value: cell energies in joules, cylindrical cells
// (r, φ, x) in the body frame, φ from +y towards +z; the coupled pulse spreads each cell's energy
// over the flow's gas with a kernel of fixed width (core/coupling/source_kernel.hpp).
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

}  // namespace beamride::optics

#include "core/optics/deposition.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>

namespace beamride::optics {

DepositionGrid DepositionGrid::make(double r_min_m, double r_max_m, double x_min_m, double x_max_m, int nr,
                                    int nphi, int nx) {
  if (!(r_min_m >= 0 && r_max_m > r_min_m && x_max_m > x_min_m) || !std::isfinite(r_max_m) ||
      !std::isfinite(x_min_m) || !std::isfinite(x_max_m))
    throw std::invalid_argument("deposition grid: need 0 <= r_min < r_max and x_min < x_max");
  if (nr < 1 || nphi < 1 || nx < 1) throw std::invalid_argument("deposition grid: cell counts must be >= 1");
  DepositionGrid g;
  g.r_min_m = r_min_m;
  g.r_max_m = r_max_m;
  g.x_min_m = x_min_m;
  g.x_max_m = x_max_m;
  g.nr = nr;
  g.nphi = nphi;
  g.nx = nx;
  g.energy_J.assign(static_cast<std::size_t>(nr) * nphi * nx, 0.0);
  return g;
}

DepositionGrid DepositionGrid::around_focal_ring(const vehicle::LightcraftGeometry& g, int nr, int nphi,
                                                 int nx) {
  g.validate();
  const double half = g.shroud_inner_radius_m - g.focal_ring_radius_m;
  return make(std::max(0.0, g.focal_ring_radius_m - half), g.shroud_inner_radius_m,
              g.body_x(g.shroud_aft_station_m), g.body_x(g.mirror_rim_station_m()), nr, nphi, nx);
}

double DepositionGrid::dphi() const {
  return 2.0 * std::numbers::pi / nphi;
}

double DepositionGrid::cell_volume(int ir) const {
  const double r0 = r_min_m + ir * dr(), r1 = r0 + dr();
  return 0.5 * (r1 * r1 - r0 * r0) * dphi() * dx();
}

Eigen::Vector3d DepositionGrid::cell_centre(int ir, int iphi, int ix) const {
  const double r = r_min_m + (ir + 0.5) * dr(), phi = (iphi + 0.5) * dphi();
  return {x_min_m + (ix + 0.5) * dx(), r * std::cos(phi), r * std::sin(phi)};
}

double DepositionGrid::total_energy() const {
  return std::accumulate(energy_J.begin(), energy_J.end(), 0.0);
}

bool DepositionGrid::locate(const Eigen::Vector3d& p, int& ir, int& iphi, int& ix) const {
  const double r = std::hypot(p.y(), p.z());
  if (r < r_min_m || r >= r_max_m || p.x() < x_min_m || p.x() >= x_max_m) return false;
  double phi = std::atan2(p.z(), p.y());
  if (phi < 0) phi += 2.0 * std::numbers::pi;
  ir = std::min(nr - 1, static_cast<int>((r - r_min_m) / dr()));
  iphi = std::min(nphi - 1, static_cast<int>(phi / dphi()));
  ix = std::min(nx - 1, static_cast<int>((p.x() - x_min_m) / dx()));
  return true;
}

}  // namespace beamride::optics

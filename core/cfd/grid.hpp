// Structured block geometry: cell centres, volumes and face area vectors (docs/cfd.md).
// A uniform Cartesian block stores only its origin and spacing (the fast path); a curvilinear block
// computes metrics from its node coordinates. Ghost-layer nodes are extrapolated linearly, so every
// cell including ghosts has a geometry.
#pragma once

#include <array>
#include <vector>

#include "core/cfd/field.hpp"
#include "core/cfd/state.hpp"

namespace beamride::cfd {

class Grid {
 public:
  // Uniform Cartesian block: cells[d] cells over [box[d][0], box[d][1]].
  static Grid uniform(const std::array<int, 3>& cells, const std::array<std::array<double, 2>, 3>& box,
                      int ghosts = 2);
  // Curvilinear block from (ni+1)(nj+1)(nk+1) interior nodes, i fastest. Throws on a cell of
  // non-positive volume, naming the cell.
  static Grid curvilinear(const std::array<int, 3>& cells, const std::vector<Vec3>& nodes, int ghosts = 2);
  // Axisymmetric block (docs/models.md#the-flow-solvers-numerics): a uniform lattice in x along the axis and
  // y the radius r >= 0, z the azimuth (one inactive cell of one radian; its velocity is the swirl). Metrics
  // per radian from the radius of each row: volume r_c Δr Δx, x-faces r_c Δr, r-faces r_f Δx (zero on the
  // axis); ghost rows below r = 0 mirror those above it. The solver weights the radial fluxes by r_f/(r_c Δr)
  // and adds the geometric source (p + ρw², −ρvw)/r_c to the radial and swirl momenta; the axis needs
  // BoundaryKind::axis at y-lower.
  static Grid axisymmetric(int nx, int nr, const std::array<double, 2>& x_m, const std::array<double, 2>& r_m,
                           int ghosts = 2);

  const Extent& extent() const { return extent_; }
  bool is_uniform() const { return uniform_; }
  // Curvilinear direction whose last node plane coincides with its first (an O-grid): its ghost nodes
  // wrap around; give it periodic boundaries.
  bool is_closed(int dir) const { return closed_[dir]; }
  // Cell centres on a uniform lattice: uniform (also axisymmetric) blocks (immersed solids, probes).
  bool has_lattice() const { return lattice_; }
  bool is_axisymmetric() const { return axisymmetric_; }  // is_uniform() too
  // Blocks with a lattice.
  double spacing(int dir) const { return dx_[dir]; }
  const Vec3& origin() const { return origin_; }  // lower corner of cell (0, 0, 0)
  // Axisymmetric blocks: radius of row j's cell centres and of its lower face (|r|: mirrored below
  // the axis).
  double ring_radius(int j) const;
  double face_radius(int j) const;
  // Any block (axisymmetric: per radian).
  Vec3 center(int i, int j, int k) const;
  double volume(int i, int j, int k) const;
  // Area vector of the face between cell (i,j,k) and its lower neighbour in direction dir
  // (pointing towards increasing index).
  Vec3 face_area(int dir, int i, int j, int k) const;

  // Curvilinear metric arrays (empty for uniform blocks), indexed by Extent::index.
  const std::vector<double>& volumes() const { return volume_; }
  const double* face_component(int dir, int comp) const { return face_[dir * 3 + comp].data(); }
  const double* center_component(int comp) const { return center_[comp].data(); }
  std::size_t metric_bytes() const;

 private:
  Extent extent_;
  bool uniform_ = true;
  bool closed_[3] = {false, false, false};
  bool lattice_ = true;
  bool axisymmetric_ = false;
  Vec3 dx_{1, 1, 1};
  Vec3 origin_{0, 0, 0};
  std::vector<double> volume_;
  std::array<std::vector<double>, 9> face_;  // face_[dir*3 + comp]
  std::array<std::vector<double>, 3> center_;
};

}  // namespace beamride::cfd

// Immersed solids on a block with a uniform cell lattice (docs/cfd.md, "Immersed solids").
// A solid region is given by its signed distance (negative inside): any number of disjoint solids,
// of any shape (the lightcraft's centre body and shroud, a sphere, a slab).
//
//   Cells whose centre lies inside a solid are solid; their state is frozen.
//   Wall faces are the faces whose centre-to-centre segment meets a solid: between a fluid and a
//   solid cell, and also between two fluid cells with a wall thinner than a cell between them. The
//   flux through a wall face is computed, for each fluid side separately, from that side's face state
//   and its mirror image (density and pressure copied, normal velocity reflected relative to the
//   wall's velocity): a slip wall on both faces of a thin wall, so no mass crosses it.
//   The solid cells within two cells of the fluid are ghost cells, filled every stage with the state at
//   their image point across the surface (velocity reflected relative to the wall): they give the
//   fluid cells next to a wall their reconstruction stencils.
//   The load on the solids is the momentum that the wall faces take out of the fluid, accumulated by
//   the sweep over the stages with the time scheme's weights: the fluid's momentum change and the
//   impulse on the solids balance to round-off (a staircase surface, first order in the geometry).
//
// WallModel::cut_cell replaces the staircase by embedded-boundary cut cells (cut_cell.hpp: select
// them with SolverOptions::walls = WallModel::cut_cell or Solver::set_body(shape, WallModel::cut_cell)):
// a cell is fluid when any of it is (kappa > 0), faces are open by their aperture, no wall faces.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "core/cfd/body_of_revolution.hpp"
#include "core/cfd/cut_cell.hpp"
#include "core/cfd/field.hpp"
#include "core/cfd/grid.hpp"

namespace beamride::cfd {

// Solids by their signed distance (m): negative inside, positive outside. normal (optional) is the
// outward unit normal at the surface point closest to p; without it, central differences of distance.
// The unit gradient of a signed distance by central differences over `step` (throws
// std::invalid_argument where they vanish).
Vec3 central_difference_normal(const std::function<double(const Vec3&)>& distance, const Vec3& p,
                               double step);

struct SolidShape {
  std::function<double(const Vec3&)> distance;
  std::function<Vec3(const Vec3&)> normal;
  static SolidShape of(const BodyOfRevolution& body);
  Vec3 normal_at(const Vec3& p, double h) const;
};

// Rigid motion of the solids in the solver's frame: velocity of the point `center` and angular
// velocity; wall velocity at x is velocity + omega × (x − center). Moments are taken about center.
struct RigidMotion {
  Vec3 velocity{0, 0, 0};
  Vec3 omega{0, 0, 0};
  Vec3 center{0, 0, 0};
  Vec3 at(const Vec3& x) const { return velocity + cross(omega, x - center); }
};

struct GhostCell {
  std::size_t cell;                    // Extent::index of the ghost cell
  std::array<std::size_t, 8> donor{};  // fluid cells around the image point
  std::array<double, 8> weight{};      // trilinear weights renormalised over fluid donors
  Vec3 normal;                         // outward surface normal
};

// Force and moment (about RigidMotion::center) on the solids.
struct ForceMoment {
  Vec3 force{0, 0, 0};
  Vec3 moment{0, 0, 0};
};

class ImmersedBoundary {
 public:
  ImmersedBoundary(const Grid& grid, const SolidShape& shape, WallModel walls = WallModel::staircase,
                   Redistribution redistribution = Redistribution::linear);
  ImmersedBoundary(const Grid& grid, const BodyOfRevolution& body, WallModel walls = WallModel::staircase);

  WallModel walls() const { return cut_ ? WallModel::cut_cell : WallModel::staircase; }
  // Cut-cell walls: the geometry (fractions, apertures, cut cells, redistribution), else nullptr.
  const CutCellGeometry* cut_cells() const { return cut_ ? &*cut_ : nullptr; }
  // Cut-cell walls: cells whose fluid falls in disjoint parts (a wall thinner than the cell), of
  // which the covered ones (their minor parts made solid; the fluid volume covered, m^3 or per radian,
  // and the largest covered fraction of a cell) and the refused ones (the solver refuses the body);
  // 0 with staircase walls (see thin_wall_faces).
  std::size_t thin_cells() const { return cut_ ? cut_->thin_cells() : 0; }
  std::size_t covered_cells() const { return cut_ ? cut_->covered_cells() : 0; }
  double covered_volume() const { return cut_ ? cut_->covered_volume() : 0.0; }
  double max_covered_fraction() const { return cut_ ? cut_->max_covered_fraction() : 0.0; }
  std::size_t refused_cells() const { return cut_ ? cut_->refused_cells() : 0; }

  // 1 for fluid cells, 0 for solid ones (ghosts included), indexed by Extent::index.
  const std::vector<double>& fluid_mask() const { return fluid_; }
  bool is_fluid(std::size_t cell) const { return fluid_[cell] != 0.0; }
  std::size_t solid_cells() const { return solid_count_; }
  // Per cell: bit d set when the cell's lower face in direction d is a wall face.
  const std::vector<std::uint8_t>& wall_flags() const { return walls_; }
  std::size_t wall_faces() const { return wall_count_; }
  std::size_t thin_wall_faces() const { return thin_count_; }  // wall faces between two fluid cells
  const std::vector<GhostCell>& ghosts() const { return ghosts_; }

  const SolidShape& shape() const { return shape_; }
  // No-slip walls (viscous flow): ghost velocity 2 V_wall - v_image instead of the normal reflection.
  void set_no_slip(bool on) { no_slip_ = on; }
  bool no_slip() const { return no_slip_; }
  // Fluid cells next to a wall face: distance of the centre to the surface and the outward normal there
  // (the no-slip wall stress of the sweep), or nullptr for other cells.
  struct WallCell {
    double distance;
    Vec3 normal;
  };
  const WallCell* wall_cell(std::size_t cell) const {
    const std::int32_t i = wall_cell_index_.empty() ? -1 : wall_cell_index_[cell];
    return i < 0 ? nullptr : &wall_cells_[std::size_t(i)];
  }
  const RigidMotion& motion() const { return motion_; }
  void set_motion(const RigidMotion& m) { motion_ = m; }
  // Fills ghost cells of the primitive field w from their image points.
  void fill(Field& w) const;

 private:
  void classify(const Grid& grid, const SolidShape& shape);
  void classify_cut(const Grid& grid, const SolidShape& shape, Redistribution redistribution);
  std::optional<CutCellGeometry> cut_;
  void find_ghosts(const Grid& grid, const SolidShape& shape, const std::vector<double>& phi);
  std::vector<double> fluid_;
  std::vector<std::uint8_t> walls_;
  std::vector<GhostCell> ghosts_;
  std::vector<Vec3> ghost_center_;
  std::size_t solid_count_ = 0, wall_count_ = 0, thin_count_ = 0;
  RigidMotion motion_;
  SolidShape shape_;
  bool no_slip_ = false;
  std::vector<std::int32_t> wall_cell_index_;
  std::vector<WallCell> wall_cells_;
};

// Pressure force and moment about `reference` on a triangulated surface: F = -sum p_t S_t,
// M = sum (x_t - reference) x (-p_t S_t), p_t interpolated trilinearly from cell centres (ghost cells
// hold the mirrored pressure, so the interpolation straddles the wall consistently). A diagnostic
// beside the wall-face loads of the solver (Solver::wall_loads).
ForceMoment integrate_pressure(const Grid& grid, const Field& w, const Surface& surface,
                               const Vec3& reference);

// Trilinear interpolation of primitive variable `var` at point x from cell centres (blocks with a
// uniform lattice); points outside the cell-centre lattice are clamped to it.
double interpolate(const Grid& grid, const Field& w, int var, const Vec3& x);

}  // namespace beamride::cfd

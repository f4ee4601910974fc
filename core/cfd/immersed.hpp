// Immersed body by the ghost-cell method (DESIGN §4.4): cells whose centre lies inside the body's signed
// distance are solid; solid cells within two cells of the fluid are ghost cells, filled each stage with
// the flow state at their image point mirrored across the surface (density and pressure copied, velocity
// reflected: an inviscid slip wall). Deeper solid cells are frozen. Forces integrate the pressure over
// the body's triangulated surface.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/cfd/body_of_revolution.hpp"
#include "core/cfd/field.hpp"
#include "core/cfd/grid.hpp"

namespace beamride::cfd {

struct GhostCell {
  std::size_t cell;                    // Extent::index of the ghost cell
  std::array<std::size_t, 8> donor{};  // fluid cells around the image point
  std::array<double, 8> weight{};      // trilinear weights renormalised over fluid donors
  Vec3 normal;                         // outward surface normal
};

class ImmersedBoundary {
 public:
  ImmersedBoundary(const Grid& grid, const BodyOfRevolution& body);
  // 1 for fluid cells, 0 for solid ones (ghosts included), indexed by Extent::index.
  const std::vector<double>& fluid_mask() const { return fluid_; }
  const std::vector<GhostCell>& ghosts() const { return ghosts_; }
  bool is_fluid(std::size_t cell) const { return fluid_[cell] != 0.0; }
  std::size_t solid_cells() const { return solid_count_; }
  // Fills ghost cells of the primitive field w from their image points.
  void fill(Field& w) const;
  const BodyOfRevolution& body() const { return body_; }

 private:
  BodyOfRevolution body_;
  std::vector<double> fluid_;
  std::vector<GhostCell> ghosts_;
  std::size_t solid_count_ = 0;
};

// Pressure force and moment about `reference` on a triangulated surface: F = -sum p_t S_t,
// M = sum (x_t - reference) x (-p_t S_t), p_t interpolated trilinearly from cell centres (ghost cells
// hold the mirrored pressure, so the interpolation straddles the wall consistently). Uniform blocks.
struct ForceMoment {
  Vec3 force{0, 0, 0};
  Vec3 moment{0, 0, 0};
};
ForceMoment integrate_pressure(const Grid& grid, const Field& w, const Surface& surface,
                               const Vec3& reference);

// Trilinear interpolation of primitive variable `var` at point x from cell centres (uniform blocks);
// points outside the cell-centre lattice are clamped to it.
double interpolate(const Grid& grid, const Field& w, int var, const Vec3& x);

}  // namespace beamride::cfd

// Boundary conditions of a block's six sides, applied to the primitive ghost layers.
// Mirror kinds (slip wall, symmetry, no-slip wall) fill ghost layer g with the state of interior layer
// g - 1 counted from the boundary face, so a linear profile through the face is odd about it:
//   slip wall / symmetry: normal velocity reversed about the boundary face;
//   no-slip wall: u_ghost = 2 V_wall(x_face) - u_image (density and pressure copied), so the face
//     average is the wall velocity and the viscous face gradient sees it; V_wall = V + Omega x (x - x0)
//     moves and rotates the wall (a rotating cylinder, a spinning body of revolution);
//   isothermal walls keep the mirrored density/pressure for the inviscid flux (no mass through the
//     face) and set the wall temperature only in the viscous terms' temperature ghosts
//     (fill_wall_temperature: T_ghost = 2 T_wall - T_image).
// farfield: characteristic (Riemann-invariant) condition of a subsonic or supersonic free stream:
// R+ = u_n + 2c/(gamma-1) from the interior and R- = u_n - 2c/(gamma-1) from the free stream along the
// outward normal; tangential velocity and entropy from the upwind side (e.g. Blazek, Computational
// Fluid Dynamics: Principles and Applications, §8.5). Supersonic inflow takes the free stream, supersonic
// outflow the interior. It takes the free stream's velocity in R-, so inside a boundary layer leaving
// the block it drives the slow near-wall flow towards the free-stream speed: boundary layers leave
// through a pressure outlet (the static pressure of `inflow` imposed, density and velocity extrapolated,
// as the TMR's flat-plate set-ups do; supersonic outflow is extrapolated as a whole).
// polar axis: the side's faces have zero area (a spherical or cylindrical O-grid's axis); ghost layer g
// is interior layer g - 1 at azimuth + pi, velocity as it is (global components).
// A side can be split into patches (index ranges of its two tangential directions) of other kinds,
// e.g. symmetry ahead of a flat plate and a no-slip wall along it.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/cfd/field.hpp"
#include "core/cfd/grid.hpp"
#include "core/cfd/state.hpp"

namespace beamride::cfd {

enum class BoundaryKind {
  outflow,          // zero-gradient extrapolation
  inflow,           // a fixed (supersonic) state
  slip_wall,        // inviscid wall: normal velocity mirrored
  symmetry,         // mirror plane (for inviscid flow the same ghost states as a slip wall)
  periodic,         // copies from the opposite side; both sides of a direction must be periodic
  no_slip_wall,     // viscous wall moving with WallMotion; adiabatic or isothermal
  far_field,        // characteristic free-stream condition (state in `inflow`)
  pressure_outlet,  // subsonic outflow at the pressure of `inflow` (velocity, density extrapolated)
  axis,        // the axis r = 0 of an axisymmetric block (y-lower): mirror, radial and swirl velocity odd
  polar_axis,  // a direction-1 side on the axis of an O-grid whose direction 2 is the closed azimuth
               // (even cell count): the ghost across the axis is the cell half a turn away
};

// Rigid motion of a wall: V(x) = velocity + omega x (x - axis_point).
struct WallMotion {
  Vec3 velocity{0, 0, 0};
  Vec3 omega{0, 0, 0};  // rad/s
  Vec3 axis_point{0, 0, 0};
  Vec3 at(const Vec3& x) const { return velocity + cross(omega, x - axis_point); }
};

enum class WallThermal { adiabatic, isothermal };

struct BoundaryCondition {
  BoundaryKind kind = BoundaryKind::outflow;
  Primitive inflow{};  // inflow: the fixed state; far_field: the free stream
  // inflow: when set, the state at each boundary face's centre instead of `inflow` (a profile, e.g. the
  // exact supersonic vortex entering a side); the ghost layers beyond a face take its face's state.
  // Honoured where the ghosts are filled (fill_ghost_cells, the forest's patches and windows).
  std::function<Primitive(const Vec3& face_center)> inflow_profile;
  WallMotion wall{};  // no_slip_wall
  WallThermal thermal = WallThermal::adiabatic;
  double wall_temperature_K = 300.0;  // isothermal
  bool is_wall() const { return kind == BoundaryKind::no_slip_wall; }
};

// Cells [a0, a1) x [b0, b1) of a side, a along direction (d+1)%3 and b along (d+2)%3.
struct BoundaryPatch {
  std::array<int, 2> a{0, 0}, b{0, 0};
  BoundaryCondition condition{};
};

struct BoundarySide : BoundaryCondition {
  BoundarySide() = default;
  BoundarySide(BoundaryKind k, const Primitive& state = {}) {
    kind = k;
    inflow = state;
  }
  std::vector<BoundaryPatch> patches;  // override the side's condition on their cells (last one wins)
  // The condition at tangential cell (a, b); ghost indices beyond the side take the nearest cell's.
  const BoundaryCondition& at(int a, int b) const {
    for (auto it = patches.rbegin(); it != patches.rend(); ++it)
      if (a >= it->a[0] && a < it->a[1] && b >= it->b[0] && b < it->b[1]) return it->condition;
    return *this;
  }
  bool has(BoundaryKind k) const {
    if (kind == k) return true;
    for (const auto& p : patches)
      if (p.condition.kind == k) return true;
    return false;
  }
};

// side[dir][0] is the lower side (index -1), side[dir][1] the upper.
struct Boundaries {
  std::array<std::array<BoundarySide, 2>, 3> side{};
  static Boundaries all(BoundaryKind kind) {
    Boundaries b;
    for (auto& d : b.side)
      for (auto& s : d) s.kind = kind;
    return b;
  }
  bool has(BoundaryKind k) const {
    for (const auto& d : side)
      for (const auto& s : d)
        if (s.has(k)) return true;
    return false;
  }
};

// Throws std::invalid_argument for inconsistent boundaries: periodic on one side only, a periodic
// patch, a non-positive inflow/free-stream state or wall temperature, a patch outside its side.
void validate(const Boundaries& b, const Extent& e);

// Fills the ng ghost layers of the primitive field w on all six sides (edges and corners consistently:
// a direction filled later covers the ghost ranges of the ones filled before). dims < 3: only the first
// dims directions (a 2-D lattice whose stencils never read its z ghost layers). sides, if given: only
// the sides it marks (sides[d][s]; a forest's cut-cell window, whose other sides no stencil reads).
using GhostSides = std::array<std::array<bool, 2>, 3>;
void fill_ghost_cells(const Grid& grid, const Boundaries& b, double gamma, Field& w, int threads,
                      int dims = 3, const GhostSides* sides = nullptr);

// Temperature ghosts of isothermal no-slip walls: T_ghost = 2 T_wall - T_image (T holds one value per
// cell, ghosts already filled from the primitive ghosts).
void fill_wall_temperature(const Grid& grid, const Boundaries& b, double* temperature);

// Ghosts of a transported scalar s (e.g. the Spalart-Allmaras variable): odd about no-slip walls
// (zero at the wall), free-stream value where a farfield or inflow boundary flows in (zero gradient
// where it flows out), mirrored at slip walls and symmetry planes, copied across periodic sides, zero
// gradient at outflows. `velocity` are the primitive velocity ghosts (already filled).
void fill_scalar_ghosts(const Grid& grid, const Boundaries& b, const Field& w, double freestream, double* s);

// outflow, inflow, slip-wall, symmetry, periodic, axis, no-slip-wall, far-field, pressure-outlet,
// polar-axis
BoundaryKind parse_boundary_kind(const std::string& name);
std::string to_string(BoundaryKind kind);

}  // namespace beamride::cfd

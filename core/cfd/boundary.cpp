#include "core/cfd/boundary.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace beamride::cfd {

namespace {

// Geometry of one ghost cell of a side: its index, the interior cell it mirrors, the boundary-adjacent
// interior cell, the periodic source, and the column's boundary face.
struct GhostSite {
  int a, b, g;           // tangential cell indices, ghost layer 1..ng
  std::size_t dst;       // the ghost cell
  std::size_t mirror;    // interior layer g - 1 from the face (clamped to the block)
  std::size_t edge;      // interior cell next to the face
  std::size_t periodic;  // the cell g layers in from the opposite side
  std::size_t face;      // index of the boundary face's upper cell (face arrays)
  std::size_t ghost1;    // the first ghost of the column
  std::size_t polar;     // polar_axis: the mirror cell half a turn away along direction 2
};

// Calls fn(site, condition) for every ghost of side (d, side). Directions filled earlier (dd < d)
// are covered over their ghost ranges, later ones over the interior only, so edges and corners end
// up filled consistently when the sides are filled in order d = 0, 1, 2.
template <class Fn>
void for_each_ghost(const Extent& e, const BoundarySide& bs, int d, int side, int threads, Fn&& fn) {
  const int ng = e.ng, n = e.n(d);
  const int d1 = (d + 1) % 3, d2 = (d + 2) % 3;
  auto range = [&](int dd) {
    return dd < d ? std::pair<int, int>{-ng, e.n(dd) + ng} : std::pair<int, int>{0, e.n(dd)};
  };
  // plain ints, not structured bindings: clang 14 (the fuzz build) cannot capture those in OpenMP
  const int a0 = range(d1).first, a1 = range(d1).second;
  const int b0 = range(d2).first, b1 = range(d2).second;
  auto index = [&](int m, int a, int b) {
    int c[3];
    c[d] = m, c[d1] = a, c[d2] = b;
    return e.index(c[0], c[1], c[2]);
  };
  const bool plain = bs.patches.empty();
  const std::ptrdiff_t sd = e.stride(d);
#pragma omp parallel for num_threads(threads) schedule(static) collapse(2) if (threads > 1)
  for (int b = b0; b < b1; ++b)
    for (int a = a0; a < a1; ++a) {
      const BoundaryCondition& bc = plain
                                        ? static_cast<const BoundaryCondition&>(bs)
                                        : bs.at(std::clamp(a, 0, e.n(d1) - 1), std::clamp(b, 0, e.n(d2) - 1));
      // the column's cells are base + m sd (cheap enough for every ghost of every stage)
      const std::ptrdiff_t base = std::ptrdiff_t(index(0, a, b));
      std::ptrdiff_t polar_base = base;
      if (d == 1) {  // azimuth along direction 2 = d1
        const int nk = e.n(2), half = (std::clamp(a, 0, nk - 1) + nk / 2) % nk;
        polar_base = std::ptrdiff_t(index(0, half, b));
      }
      auto at = [&](std::ptrdiff_t o, int m) { return std::size_t(o + std::ptrdiff_t(m) * sd); };
      for (int g = 1; g <= ng; ++g) {
        GhostSite s;
        s.a = a, s.b = b, s.g = g;
        const int mirror = std::clamp(side == 0 ? g - 1 : n - g, 0, n - 1);
        s.dst = at(base, side == 0 ? -g : n - 1 + g);
        s.mirror = at(base, mirror);
        s.edge = at(base, side == 0 ? 0 : n - 1);
        s.periodic = at(base, std::clamp(side == 0 ? n - g : g - 1, 0, n - 1));
        s.face = at(base, side == 0 ? 0 : n);
        s.ghost1 = at(base, side == 0 ? -1 : n);
        s.polar = at(polar_base, mirror);
        fn(s, bc);
      }
    }
}

Vec3 unit_face_normal(const Grid& grid, int d, std::size_t face) {
  Vec3 s{grid.face_component(d, 0)[face], grid.face_component(d, 1)[face], grid.face_component(d, 2)[face]};
  return (1.0 / norm(s)) * s;
}

Vec3 center_of(const Grid& grid, std::size_t cell) {
  const Extent& e = grid.extent();
  const int si = e.si(), sj = e.sj();
  const int i = int(cell % si) - e.ng, j = int((cell / si) % sj) - e.ng,
            k = int(cell / (std::size_t(si) * sj)) - e.ng;
  return grid.center(i, j, k);
}

// x^e, by multiplications when e is a small whole number (5 for gamma = 1.4).
double isentropic_power(double x, double e) {
  const double whole = std::nearbyint(e);
  if (std::fabs(e - whole) > 1e-9 || whole < 1 || whole > 16) return std::pow(x, e);
  double r = x;
  for (int i = 1; i < int(whole); ++i) r *= x;
  return r;
}

// Characteristic free-stream state seen from the interior state q through the outward unit normal n.
Primitive farfield_state(const Primitive& q, const Primitive& inf, const Vec3& n, int axis, double gamma) {
  const double gm1 = gamma - 1.0;
  const double ci = std::sqrt(gamma * q.p / q.rho), cinf = std::sqrt(gamma * inf.p / inf.rho);
  const double uni = dot(q.velocity, n), uninf = dot(inf.velocity, n);
  // the interior's normal velocity decides whether the boundary is supersonic
  if (uni >= ci) return q;     // supersonic outflow
  if (uni <= -ci) return inf;  // supersonic inflow
  const double rp = uni + 2.0 * ci / gm1, rm = uninf - 2.0 * cinf / gm1;
  const double un = 0.5 * (rp + rm), c = 0.25 * gm1 * (rp - rm);
  const bool in = un < 0.0;
  const Primitive& up = in ? inf : q;  // upwind side: tangential velocity and entropy
  // The entropy p/rho^gamma of the upwind side at the sound speed c: rho = rho_u (c/c_u)^(2/(gamma-1)),
  // an integer power for gamma = 1.4 (two std::pow per ghost cell were 10 % of a coupled pulse).
  Primitive b;
  b.rho = up.rho * isentropic_power(c / (in ? cinf : ci), 2.0 / gm1);
  b.p = b.rho * c * c / gamma;
  b.velocity = up.velocity;
  if (axis >= 0) {  // a lattice block: the normal is a grid direction
    b.velocity[axis] = n[axis] * un;
  } else {
    const double unu = dot(up.velocity, n);
    b.velocity = up.velocity + (un - unu) * n;
  }
  return b;
}

}  // namespace

void validate(const Boundaries& b, const Extent& e) {
  const char* names[3][2] = {{"x_lo", "x_hi"}, {"y_lo", "y_hi"}, {"z_lo", "z_hi"}};
  for (int d = 0; d < 3; ++d) {
    const bool lo = b.side[d][0].kind == BoundaryKind::periodic;
    const bool hi = b.side[d][1].kind == BoundaryKind::periodic;
    if (lo != hi)
      throw std::invalid_argument("boundaries: periodic must be set on both sides of a direction");
    for (int s = 0; s < 2; ++s) {
      const BoundarySide& bs = b.side[d][s];
      auto check = [&](const BoundaryCondition& c, const std::string& where) {
        if ((c.kind == BoundaryKind::inflow || c.kind == BoundaryKind::far_field ||
             c.kind == BoundaryKind::pressure_outlet) &&
            !(c.kind == BoundaryKind::inflow && c.inflow_profile) &&
            !(c.inflow.rho > 0.0 && c.inflow.p > 0.0 && std::isfinite(norm(c.inflow.velocity))))
          throw std::invalid_argument("boundaries: " + where + " inflow state needs rho > 0 and p > 0");
        if (c.kind == BoundaryKind::no_slip_wall && c.thermal == WallThermal::isothermal &&
            !(c.wall_temperature_K > 0.0 && std::isfinite(c.wall_temperature_K)))
          throw std::invalid_argument("boundaries: " + where + " wall temperature must be positive");
      };
      check(bs, names[d][s]);
      if (bs.has(BoundaryKind::polar_axis) && (d != 1 || e.nk < 2 || e.nk % 2 != 0))
        throw std::invalid_argument(
            std::string("boundaries: ") + names[d][s] +
            ": polar-axis needs direction 1 (y) on the axis and an even number of cells "
            "along the azimuth (direction 2, z, closed and periodic)");
      const int n1 = e.n((d + 1) % 3), n2 = e.n((d + 2) % 3);
      for (std::size_t p = 0; p < bs.patches.size(); ++p) {
        const BoundaryPatch& pa = bs.patches[p];
        const std::string where = std::string(names[d][s]) + " patch " + std::to_string(p);
        if (pa.condition.kind == BoundaryKind::periodic || lo)
          throw std::invalid_argument("boundaries: " + where + ": periodic sides cannot have patches");
        if (!(pa.a[0] >= 0 && pa.a[0] < pa.a[1] && pa.a[1] <= n1 && pa.b[0] >= 0 && pa.b[0] < pa.b[1] &&
              pa.b[1] <= n2))
          throw std::invalid_argument("boundaries: " + where + ": cell range outside the side");
        check(pa.condition, where);
      }
    }
  }
}

void fill_ghost_cells(const Grid& grid, const Boundaries& bnd, double gamma, Field& w, int threads, int dims,
                      const GhostSides* sides) {
  const Extent& e = grid.extent();
  double* wv[kNumVars] = {w.var(0), w.var(1), w.var(2), w.var(3), w.var(4)};
  for (int d = 0; d < dims; ++d)
    for (int side = 0; side < 2; ++side) {
      if (sides && !(*sides)[std::size_t(d)][std::size_t(side)]) continue;
      const double sign = side == 0 ? -1.0 : 1.0;  // outward normal along +index for the upper side
      for_each_ghost(
          e, bnd.side[d][side], d, side, threads, [&](const GhostSite& s, const BoundaryCondition& bc) {
            auto copy = [&](std::size_t src) {
              for (int v = 0; v < kNumVars; ++v) wv[v][s.dst] = wv[v][src];
            };
            auto set = [&](const Primitive& q) {
              wv[IDN][s.dst] = q.rho;
              for (int v = 0; v < 3; ++v) wv[IVX + v][s.dst] = q.velocity[v];
              wv[IPR][s.dst] = q.p;
            };
            switch (bc.kind) {
              case BoundaryKind::polar_axis:
                copy(s.polar);
                break;
              case BoundaryKind::outflow:
                copy(s.edge);
                break;
              case BoundaryKind::inflow:
                set(bc.inflow_profile
                        ? bc.inflow_profile(0.5 * (center_of(grid, s.edge) + center_of(grid, s.ghost1)))
                        : bc.inflow);
                break;
              case BoundaryKind::periodic:
                copy(s.periodic);
                break;
              case BoundaryKind::axis:  // mirror image across the axis: radial and swirl velocities odd in r
                copy(s.mirror);
                wv[IVY][s.dst] = -wv[IVY][s.dst];
                wv[IVZ][s.dst] = -wv[IVZ][s.dst];
                break;
              case BoundaryKind::slip_wall:
              case BoundaryKind::symmetry:
                copy(s.mirror);
                if (grid.is_uniform()) {
                  wv[IVX + d][s.dst] = -wv[IVX + d][s.dst];
                } else {
                  const Vec3 nn = unit_face_normal(grid, d, s.face);
                  const Vec3 v{wv[IVX][s.dst], wv[IVY][s.dst], wv[IVZ][s.dst]};
                  const double vn = dot(v, nn);
                  for (int c = 0; c < 3; ++c) wv[IVX + c][s.dst] = v[c] - 2.0 * vn * nn[c];
                }
                break;
              case BoundaryKind::no_slip_wall: {
                copy(s.mirror);
                const Vec3 xf = 0.5 * (center_of(grid, s.edge) + center_of(grid, s.ghost1));
                const Vec3 vw = bc.wall.at(xf);
                for (int c = 0; c < 3; ++c) wv[IVX + c][s.dst] = 2.0 * vw[c] - wv[IVX + c][s.mirror];
                break;
              }
              case BoundaryKind::pressure_outlet: {
                copy(s.edge);
                const double c2 = gamma * wv[IPR][s.edge] / wv[IDN][s.edge];
                double vn = wv[IVX + d][s.edge];
                if (!grid.is_uniform()) {
                  const Vec3 nn = unit_face_normal(grid, d, s.face);
                  vn = wv[IVX][s.edge] * nn[0] + wv[IVY][s.edge] * nn[1] + wv[IVZ][s.edge] * nn[2];
                }
                if (sign * vn * std::fabs(vn) < c2) wv[IPR][s.dst] = bc.inflow.p;  // not supersonic outflow
                break;
              }
              case BoundaryKind::far_field: {
                if (s.g > 1) {  // every ghost layer takes the state of the one boundary cell: computed once
                  copy(s.ghost1);
                  break;
                }
                Vec3 nn{0, 0, 0};
                if (grid.is_uniform())
                  nn[d] = sign;
                else
                  nn = sign * unit_face_normal(grid, d, s.face);
                const Primitive q{
                    wv[IDN][s.edge], {wv[IVX][s.edge], wv[IVY][s.edge], wv[IVZ][s.edge]}, wv[IPR][s.edge]};
                set(farfield_state(q, bc.inflow, nn, grid.is_uniform() ? d : -1, gamma));
                break;
              }
            }
          });
    }
}

void fill_wall_temperature(const Grid& grid, const Boundaries& bnd, double* temperature) {
  const Extent& e = grid.extent();
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const BoundarySide& bs = bnd.side[d][side];
      if (!bs.has(BoundaryKind::no_slip_wall)) continue;
      for_each_ghost(e, bs, d, side, 1, [&](const GhostSite& s, const BoundaryCondition& bc) {
        if (bc.kind == BoundaryKind::no_slip_wall && bc.thermal == WallThermal::isothermal)
          temperature[s.dst] = 2.0 * bc.wall_temperature_K - temperature[s.mirror];
      });
    }
}

void fill_scalar_ghosts(const Grid& grid, const Boundaries& bnd, const Field& w, double freestream,
                        double* q) {
  const Extent& e = grid.extent();
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const double sign = side == 0 ? -1.0 : 1.0;
      for_each_ghost(e, bnd.side[d][side], d, side, 1, [&](const GhostSite& s, const BoundaryCondition& bc) {
        switch (bc.kind) {
          case BoundaryKind::polar_axis:
            q[s.dst] = q[s.polar];
            break;
          case BoundaryKind::outflow:
            q[s.dst] = q[s.edge];
            break;
          case BoundaryKind::periodic:
            q[s.dst] = q[s.periodic];
            break;
          case BoundaryKind::slip_wall:
          case BoundaryKind::symmetry:
          case BoundaryKind::axis:
            q[s.dst] = q[s.mirror];
            break;
          case BoundaryKind::no_slip_wall:
            q[s.dst] = -q[s.mirror];
            break;
          case BoundaryKind::pressure_outlet:
            q[s.dst] = q[s.edge];
            break;
          case BoundaryKind::inflow:
          case BoundaryKind::far_field: {
            // inflow where the ghost state (already filled) moves into the block
            Vec3 nn{0, 0, 0};
            if (grid.is_uniform())
              nn[d] = sign;
            else
              nn = sign * unit_face_normal(grid, d, s.face);
            const double un =
                w.var(IVX)[s.dst] * nn[0] + w.var(IVY)[s.dst] * nn[1] + w.var(IVZ)[s.dst] * nn[2];
            q[s.dst] = un < 0.0 ? freestream : q[s.edge];
            break;
          }
        }
      });
    }
}

BoundaryKind parse_boundary_kind(const std::string& name) {
  if (name == "outflow") return BoundaryKind::outflow;
  if (name == "inflow") return BoundaryKind::inflow;
  if (name == "slip-wall") return BoundaryKind::slip_wall;
  if (name == "symmetry") return BoundaryKind::symmetry;
  if (name == "periodic") return BoundaryKind::periodic;
  if (name == "axis") return BoundaryKind::axis;
  if (name == "no-slip-wall") return BoundaryKind::no_slip_wall;
  if (name == "far-field") return BoundaryKind::far_field;
  if (name == "polar-axis") return BoundaryKind::polar_axis;
  if (name == "pressure-outlet") return BoundaryKind::pressure_outlet;
  throw std::invalid_argument("unknown boundary '" + name +
                              "' (expected outflow, inflow, slip-wall, symmetry, periodic, axis, "
                              "no-slip-wall, far-field, pressure-outlet or polar-axis)");
}

std::string to_string(BoundaryKind kind) {
  switch (kind) {
    case BoundaryKind::outflow:
      return "outflow";
    case BoundaryKind::inflow:
      return "inflow";
    case BoundaryKind::slip_wall:
      return "slip-wall";
    case BoundaryKind::symmetry:
      return "symmetry";
    case BoundaryKind::periodic:
      return "periodic";
    case BoundaryKind::axis:
      return "axis";
    case BoundaryKind::no_slip_wall:
      return "no-slip-wall";
    case BoundaryKind::far_field:
      return "far-field";
    case BoundaryKind::polar_axis:
      return "polar-axis";
    case BoundaryKind::pressure_outlet:
      return "pressure-outlet";
  }
  return "?";
}

}  // namespace beamride::cfd

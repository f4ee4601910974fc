#include "core/cfd/energy_deposition.hpp"

#include <cmath>
#include <stdexcept>

namespace beamride::cfd {

namespace {
// Vector from the source to x: from the point, from the line (perpendicular to it) or from the
// nearest point of the ring.
Vec3 away(const DepositionSource& s, const Vec3& x) {
  Vec3 d = x - s.point;
  const double l = norm(s.direction);
  if (l > 0.0) {
    const Vec3 a = (1.0 / l) * s.direction;
    const double along = dot(d, a);
    d = d - along * a;  // radial part
    if (s.ring_radius > 0.0) {
      const double r = norm(d);
      const Vec3 er = r > 0.0 ? (1.0 / r) * d : make_basis(a).t1;
      d = (r - s.ring_radius) * er + along * a;
    }
  }
  return d;
}
}  // namespace

void deposit_in_cell(double* u, std::size_t plane, double q, double volume, const Vec3& x,
                     double internal_fraction, const DepositionSource& source) {
  const double de = q / volume;  // J/m^3
  const double rho = u[IDN * plane];
  Vec3 dir = away(source, x);
  const double l = norm(dir);
  const double kinetic = (1.0 - internal_fraction) * de;
  if (l > 0.0 && kinetic > 0.0) {
    dir = (1.0 / l) * dir;
    // speed increment dv along dir with rho/2 (|v + dv dir|^2 - |v|^2) = kinetic
    const Vec3 v{u[IM1 * plane] / rho, u[IM2 * plane] / rho, u[IM3 * plane] / rho};
    const double vr = dot(v, dir);
    const double dv = -vr + std::sqrt(vr * vr + 2.0 * kinetic / rho);
    for (int m = 0; m < 3; ++m) u[(IM1 + m) * plane] += rho * dv * dir[m];
  }
  u[IEN * plane] += de;  // the whole deposit; the internal share is what the kinetic part leaves
}

double deposit_energy(Solver& solver, const std::vector<double>& energy_J, double internal_fraction,
                      const DepositionSource& source) {
  if (!(internal_fraction >= 0.0 && internal_fraction <= 1.0))
    throw std::invalid_argument("deposit_energy: internal fraction must lie in [0, 1]");
  const Grid& g = solver.grid();
  const Extent& e = g.extent();
  if (energy_J.size() != e.cells_with_ghosts())
    throw std::invalid_argument(
        "deposit_energy: the energy field must have one value per cell (ghosts included)");
  Field& u = solver.conserved();
  // cut-cell walls: the conserved variables are densities per fluid volume kappa V (cut_cell.hpp)
  const CutCellGeometry* cut = solver.body() ? solver.body()->cut_cells() : nullptr;
  double total = 0.0;
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        const double q = energy_J[c];
        if (q == 0.0) continue;
        if (!(q > 0.0) || !std::isfinite(q))
          throw std::invalid_argument("deposit_energy: energies must be positive and finite");
        if (solver.body() && !solver.body()->is_fluid(c)) continue;
        const double vol = cut ? cut->fluid_volume(c) : g.volume(i, j, k);
        deposit_in_cell(&u.var(IDN)[c], e.cells_with_ghosts(), q, vol, g.center(i, j, k), internal_fraction,
                        source);
        total += q;
      }
  return total;
}

std::vector<double> uniform_energy_field(const Grid& grid, double energy_J, double radius,
                                         const DepositionSource& source) {
  const Extent& e = grid.extent();
  std::vector<double> f(e.cells_with_ghosts(), 0.0);
  double vol = 0.0;
  for (int pass = 0; pass < 2; ++pass)
    for (int k = 0; k < e.nk; ++k)
      for (int j = 0; j < e.nj; ++j)
        for (int i = 0; i < e.ni; ++i) {
          if (norm(away(source, grid.center(i, j, k))) >= radius) continue;
          const double v = grid.volume(i, j, k);
          if (pass == 0)
            vol += v;
          else
            f[e.index(i, j, k)] = energy_J * v / vol;
        }
  if (!(vol > 0.0))
    throw std::invalid_argument("uniform_energy_field: no cell centre within the source radius");
  return f;
}

}  // namespace beamride::cfd

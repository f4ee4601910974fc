#include "tests/cfd/viscous_cases.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/cfd/block_grids.hpp"

namespace beamride::cfd {

namespace {

FreeStream freestream(double mach, double reynolds, double length, double T, const SolverOptions& o) {
  GasTransport gas = o.gas;
  const double c = std::sqrt(o.gamma * gas.gas_constant * T);
  const double u = mach * c, mu = gas.viscosity(T);
  const double rho = reynolds * mu / (u * length);
  return {rho, u, rho * gas.gas_constant * T, mu, T};
}

}  // namespace

GasTransport constant_viscosity(double mu) {
  GasTransport g;
  g.law = ViscosityLaw::constant;
  g.viscosity_Pa_s = mu;
  return g;
}

SteadyOptions lusgs(double tol) {
  SteadyOptions o;
  o.method = SteadyMethod::lu_sgs;
  o.cfl = 1e4;
  o.cfl_start = 10.0;
  o.cfl_growth = 1.2;
  o.tolerance = tol;
  o.max_iterations = 20000;
  o.history_every = 100;
  return o;
}

FreeStream flat_plate_freestream(const FlatPlateSetup& s) {
  return freestream(s.mach, s.reynolds_per_m, 1.0, s.temperature_K, s.base);
}

Solver make_flat_plate(const FlatPlateSetup& s) {
  if (s.cells_upstream < 1 || s.cells_plate < 1 || s.cells_normal < 1)
    throw std::invalid_argument("flat plate: cells must be >= 1");
  const FreeStream fs = flat_plate_freestream(s);
  std::vector<double> x;
  const std::vector<double> up =
      geometric_nodes(0.0, s.x_upstream_m, s.cells_upstream, s.leading_edge_spacing_m);
  for (int i = s.cells_upstream; i > 0; --i) x.push_back(-up[i]);
  const std::vector<double> down =
      geometric_nodes(0.0, s.plate_length_m, s.cells_plate, s.leading_edge_spacing_m);
  x.insert(x.end(), down.begin(), down.end());
  const std::vector<double> y = geometric_nodes(0.0, s.height_m, s.cells_normal, s.first_spacing_m);
  const std::vector<double> z{0.0, 0.1};
  Boundaries b = Boundaries::all(BoundaryKind::far_field);
  const Primitive inf{fs.rho, {fs.u, 0.0, 0.0}, fs.p};
  for (auto& d : b.side)
    for (auto& side : d) side.inflow = inf;
  b.side[0][1] = BoundarySide(BoundaryKind::pressure_outlet, inf);  // the boundary layer leaves here
  b.side[2][0] = BoundarySide(BoundaryKind::symmetry);
  b.side[2][1] = BoundarySide(BoundaryKind::symmetry);
  b.side[1][0] = BoundarySide(BoundaryKind::symmetry);
  BoundaryPatch plate;
  plate.a = {0, 1};                                                // z
  plate.b = {s.cells_upstream, s.cells_upstream + s.cells_plate};  // x: the plate's cells
  plate.condition.kind = BoundaryKind::no_slip_wall;
  b.side[1][0].patches.push_back(plate);
  SolverOptions o = s.base;
  o.viscous = true;
  o.threads = s.threads;
  Solver solver(rectilinear(x, y, z), o, b);
  // initial flow: the free stream with a boundary-layer profile of the expected thickness over the plate
  // (turbulent: 1/7 power law, delta = 0.37 x Re_x^-1/5; laminar: delta = 5 x Re_x^-1/2, a sine profile),
  // which only shortens the march
  solver.initialize([&](const Vec3& p) {
    Primitive q = inf;
    if (p[0] > 0.0) {
      const double rex = fs.rho * fs.u * p[0] / fs.mu;
      const double delta = s.turbulent ? 0.37 * p[0] * std::pow(rex, -0.2) : 5.0 * p[0] / std::sqrt(rex);
      const double eta = std::clamp(p[1] / delta, 0.0, 1.0);
      q.velocity[0] =
          fs.u * (s.turbulent ? std::pow(eta, 1.0 / 7.0) : std::sin(0.5 * std::numbers::pi * eta));
    }
    return q;
  });
  if (s.turbulent) solver.set_turbulence(s.variant, 3.0 * fs.nu(), 3.0 * fs.nu());
  return solver;
}

double SkinFriction::at(double xq) const {
  if (x.empty()) throw std::logic_error("SkinFriction::at: no data");
  if (xq <= x.front()) return cf.front();
  for (std::size_t i = 1; i < x.size(); ++i)
    if (xq <= x[i]) return cf[i - 1] + (cf[i] - cf[i - 1]) * (xq - x[i - 1]) / (x[i] - x[i - 1]);
  return cf.back();
}

SkinFriction skin_friction(Solver& solver, const FreeStream& fs) {
  SkinFriction sf;
  const double q = 0.5 * fs.rho * fs.u * fs.u;
  for (const BoundaryFaceFlux& f : solver.boundary_faces(1, 0)) {
    if (f.center[0] <= 0.0) continue;  // the symmetry plane ahead of the plate
    sf.x.push_back(f.center[0]);
    sf.cf.push_back(f.viscous[IM1] / norm(f.area) / q);
  }
  return sf;
}

FreeStream sphere_freestream(const SphereSetup& s) {
  return freestream(s.mach, s.reynolds, s.diameter_m, s.temperature_K, s.base);
}

Solver make_sphere(const SphereSetup& s) {
  const FreeStream fs = sphere_freestream(s);
  const double r = 0.5 * s.diameter_m;
  const std::vector<double> rn = geometric_nodes(r, s.outer_radius_diameters * s.diameter_m, s.cells_radial,
                                                 s.first_spacing_diameters * s.diameter_m);
  Boundaries b;
  b.side[0][0] = BoundarySide(BoundaryKind::no_slip_wall);
  b.side[0][1] = BoundarySide(BoundaryKind::far_field, Primitive{fs.rho, {fs.u, 0.0, 0.0}, fs.p});
  b.side[1][0] = BoundarySide(BoundaryKind::polar_axis);
  b.side[1][1] = BoundarySide(BoundaryKind::polar_axis);
  b.side[2][0] = BoundarySide(BoundaryKind::periodic);
  b.side[2][1] = BoundarySide(BoundaryKind::periodic);
  SolverOptions o = s.base;
  o.viscous = true;
  o.threads = s.threads;
  Solver solver(spherical_shell({0.0, 0.0, 0.0}, rn, s.cells_polar, s.cells_azimuth), o, b);
  const Primitive inf{fs.rho, {fs.u, 0.0, 0.0}, fs.p};
  solver.initialize([&](const Vec3&) { return inf; });
  return solver;
}

DragCoefficient sphere_drag(Solver& solver, const SphereSetup& s) {
  const FreeStream fs = sphere_freestream(s);
  const double qa = 0.5 * fs.rho * fs.u * fs.u * std::numbers::pi * s.diameter_m * s.diameter_m / 4.0;
  double total = 0.0, visc = 0.0;
  // the sphere is the lower i side: the force on it is minus the momentum flux into the fluid
  for (const BoundaryFaceFlux& f : solver.boundary_faces(0, 0)) {
    total -= f.total[IM1];
    visc += f.viscous[IM1];
  }
  return {total / qa, (total - visc) / qa, visc / qa};
}

double sphere_drag_standard(double re) {
  if (!(re >= 20.0 && re <= 260.0))
    throw std::invalid_argument("sphere_drag_standard: the fit holds for 20 <= Re <= 260");
  return 24.0 / re * (1.0 + 0.1935 * std::pow(re, 0.6305));
}

}  // namespace beamride::cfd

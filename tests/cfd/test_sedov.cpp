// Sedov-Taylor point blast (gamma = 1.4, spherical): shock radius against xi0 = 1.033, exact energy
// conservation, and the symmetries of the box.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/cfd/blast.hpp"
#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::cfd {
namespace {

struct SedovRun {
  double radius, exact, energy0, energy1;
};

struct SedovCase {
  double energy = 1.0, rho = 1.0, t = 0.05;
};

// One octant [0, 0.5]^3 of the case (E = 1, rho = 1, p = 1e-5, t = 0.05) with symmetry planes
// through the blast centre: 32^3 cells here are the resolution of the 64^3 full box
// (dx = 1/64, R ~ 20 cells). The octant holds E/8, deposited as heat within 3.5 cells of the centre.
SedovRun run_octant(int n, Flux flux, Reconstruction rec, int threads, SedovCase c = {}) {
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  for (int d = 0; d < 3; ++d) b.side[d][0].kind = BoundaryKind::symmetry;
  SolverOptions o;
  o.flux = flux;
  o.reconstruction = rec;
  o.cfl = 0.4;
  o.threads = threads;
  Solver s(Grid::uniform({n, n, n}, {{{0.0, 0.5}, {0.0, 0.5}, {0.0, 0.5}}}), o, b);
  s.initialize([&](const Vec3&) { return Primitive{c.rho, {0, 0, 0}, 1e-5}; });
  const double h = 0.5 / n;
  const DepositionSource src{{0, 0, 0}, {0, 0, 0}};
  deposit_energy(s, uniform_energy_field(s.grid(), c.energy / 8.0, 3.5 * h, src), 1.0, src);
  const double e0 = s.totals().energy;
  s.advance(c.t, 100000);
  return {measured_shock_radius(s, {0, 0, 0}, c.rho), sedov_radius(c.energy, c.rho, c.t), e0,
          s.totals().energy};
}

// A density field with a known peak radius R0: rho = 1 + 2 exp(-((r - R0) / w)^2).
Solver shell_field(int n, double peak_radius, double width) {
  Solver s(Grid::uniform({n, n, n}, {{{0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}}}), SolverOptions{},
           Boundaries::all(BoundaryKind::outflow));
  s.initialize([&](const Vec3& x) {
    const double r = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    return Primitive{1.0 + 2.0 * std::exp(-std::pow((r - peak_radius) / width, 2)), {0, 0, 0}, 1.0};
  });
  return s;
}

// Radius within 2 % of xi0 (E t^2/rho)^(1/5) (the criterion) at the 64^3 resolution,
// measured at the density peak of the shell-averaged profile (measured: -1.32 % AUSM-DV, -1.16 %
// HLLC; see blast.hpp for why the steepest-fall point, +3.0 % here, is biased outward at this
// resolution).
// Energy: symmetry planes carry no energy flux (mirrored states give a zero mass flux exactly) and the
// outer boundary sees the ambient gas at rest, so the total must be conserved to round-off: 1e-13
// relative allows for the summation of ~1e5 cells over ~250 steps.
TEST(Sedov, ShockRadiusAndEnergy) {
  for (Flux f : {Flux::ausmdv, Flux::hllc}) {
    const SedovRun r = run_octant(32, f, Reconstruction::muscl_characteristic, 1);
    const double err = r.radius / r.exact - 1.0;
    std::printf("sedov 64^3-equivalent %s: R = %.5f, exact %.5f, error %+.2f %%, energy drift %.2e\n",
                to_string(f).c_str(), r.radius, r.exact, 100 * err, r.energy1 / r.energy0 - 1.0);
    EXPECT_LT(std::fabs(err), 0.02) << to_string(f);
    EXPECT_NEAR(r.energy1 / r.energy0, 1.0, 1e-12) << to_string(f);
    // deposit + ambient internal energy; a sum of 32768 cells: N eps E = 4.5e-13 bounds its round-off
    EXPECT_NEAR(r.energy0, 1.0 / 8.0 + (0.125 * 1e-5 / 0.4), 1e-12);
  }
}

// The estimator alone, on shells whose peak radius is known and falls anywhere in a bin (bins are half
// a cell wide): the vertex of the parabola through the densest shell and its neighbours. The formula
// had the signs of its terms mixed and was clamped to the neighbouring bins, so it returned a bin
// edge or a neighbour's radius: 0.52 to 0.62 cells off on these profiles. Sampling a Gaussian of
// width 3 cells in half-cell shells leaves the vertex within 0.006 cells of the peak (measured).
TEST(Sedov, ShockRadiusEstimatorFindsThePeakOfTheShellProfile) {
  const int n = 48;
  const double h = 1.0 / n;
  for (double fraction : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    const double r0 = 0.5 + fraction * 0.5 * h;
    const Solver s = shell_field(n, r0, 3.0 * h);
    const double r = measured_shock_radius(s, {0, 0, 0}, 1.0);
    EXPECT_NEAR(r, r0, 0.02 * h) << "peak at " << fraction << " of a bin: error " << (r - r0) / h << " cells";
  }
}

// A second blast at another energy, density, time and resolution: E = 4, rho = 2, t = 0.03
// (R = 0.292) on a 24^3 octant (h = 1/48, R = 14 cells). The estimator with its terms' signs mixed
// gave -5.46 % here (and +1.44 % on the first case by accident); the vertex gives -1.38 %, in line
// with -1.32 % (32^3) and -1.06 % (40^3): the peak of the smeared shell sits slightly behind the
// front (docs/cfd.md). Same 2 % criterion.
TEST(Sedov, ShockRadiusAtAnotherEnergyDensityTimeAndResolution) {
  const SedovRun r = run_octant(24, Flux::ausmdv, Reconstruction::muscl_characteristic, 1, {4.0, 2.0, 0.03});
  const double err = r.radius / r.exact - 1.0;
  std::printf(
      "sedov E=4 rho=2 t=0.03 48^3-equivalent: R = %.5f, exact %.5f, error %+.2f %%, energy drift %.2e\n",
      r.radius, r.exact, 100 * err, r.energy1 / r.energy0 - 1.0);
  EXPECT_LT(std::fabs(err), 0.02);
  EXPECT_NEAR(r.energy1 / r.energy0, 1.0, 1e-12);
}

// The full box, blast at the centre (a cell corner): the solution must be symmetric under the
// reflections x -> -x, y -> -y, z -> -z and the exchange x <-> y. Mirrored stencils do the same
// arithmetic on mirrored values except for the order of the x, y, z contributions and of sums inside
// the fluxes, so the tolerance is 1e-10 relative to the peak density rather than bitwise.
TEST(Sedov, SymmetricUnderBoxSymmetries) {
  const int n = 24;
  SolverOptions o;
  o.cfl = 0.4;
  o.threads = 2;
  Solver s(Grid::uniform({n, n, n}, {{{-0.5, 0.5}, {-0.5, 0.5}, {-0.5, 0.5}}}), o,
           Boundaries::all(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e-5}; });
  const DepositionSource src{{0, 0, 0}, {0, 0, 0}};
  deposit_energy(s, uniform_energy_field(s.grid(), 1.0, 2.5 / n, src), 1.0, src);
  s.advance(0.03, 100000);
  double peak = 0.0, asym = 0.0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Primitive q = s.primitive(i, j, k);
        peak = std::max(peak, q.rho);
        const Primitive mx = s.primitive(n - 1 - i, j, k), my = s.primitive(i, n - 1 - j, k),
                        mz = s.primitive(i, j, n - 1 - k), sw = s.primitive(j, i, k);
        asym = std::max({asym, std::fabs(q.rho - mx.rho), std::fabs(q.rho - my.rho),
                         std::fabs(q.rho - mz.rho), std::fabs(q.rho - sw.rho),
                         std::fabs(q.velocity[0] + mx.velocity[0]), std::fabs(q.velocity[1] + my.velocity[1]),
                         std::fabs(q.velocity[2] + mz.velocity[2]), std::fabs(q.velocity[0] - sw.velocity[1]),
                         std::fabs(q.p - mx.p), std::fabs(q.p - sw.p)});
      }
  EXPECT_GT(peak, 1.5);  // a shock has formed (smeared over the coarse grid: peak 1.75)
  EXPECT_LT(asym / peak, 1e-10);
}

}  // namespace
}  // namespace beamride::cfd

// Building blocks of the viscous solver, checked against exact values: Sutherland's law, the viscous
// face flux of linear fields (exact on uniform and affine curvilinear blocks), no-slip and farfield
// ghost cells, side patches, wall distance, closed (O-grid) curvilinear directions, and the
// Spalart-Allmaras log-layer balance that fixes c_w1.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "core/cfd/boundary.hpp"
#include "core/cfd/solver.hpp"
#include "core/cfd/turbulence/spalart_allmaras.hpp"
#include "core/cfd/turbulence/wall_distance.hpp"
#include "core/cfd/viscous/viscous.hpp"

namespace beamride::cfd {
namespace {

// A primitive field set at every cell, ghosts included.
Field field_of(const Grid& g, const std::function<Primitive(const Vec3&)>& f) {
  const Extent& e = g.extent();
  Field w(e, kNumVars);
  for (int k = -e.ng; k < e.nk + e.ng; ++k)
    for (int j = -e.ng; j < e.nj + e.ng; ++j)
      for (int i = -e.ng; i < e.ni + e.ng; ++i) {
        const Primitive q = f(g.center(i, j, k));
        w(IDN, i, j, k) = q.rho;
        for (int m = 0; m < 3; ++m) w(IVX + m, i, j, k) = q.velocity[m];
        w(IPR, i, j, k) = q.p;
      }
  return w;
}

// USSA-1976 constants: 1.716e-5 Pa s at 273.15 K (docs/models.md#the-flow-solvers-numerics) and 1.846e-5 Pa s
// at 300 K (the value the NASA TMR flat-plate set-ups quote, e.g. Nalu-Wind's 2DZP input), to the 4 digits
// given.
TEST(Sutherland, ReproducesReferenceViscosities) {
  GasTransport gas;
  EXPECT_NEAR(gas.viscosity(273.15), 1.716e-5, 0.0005e-5);
  EXPECT_NEAR(gas.viscosity(300.0), 1.846e-5, 0.0005e-5);
  EXPECT_NEAR(gas.cp(1.4), 1004.675, 1e-9);
  gas.law = ViscosityLaw::constant;
  gas.viscosity_Pa_s = 2e-5;
  EXPECT_EQ(gas.viscosity(1000.0), 2e-5);
  gas.prandtl = -1.0;
  EXPECT_THROW(gas.validate(), std::invalid_argument);
}

// Linear velocity and temperature fields have constant gradients; Green-Gauss is exact for them on
// parallelepiped cells and the face flux must equal tau S and u_f . tau S + k grad T . S to round-off.
void expect_exact_linear_flux(const Grid& grid) {
  const double G[3][3] = {{0.3, -1.2, 0.7}, {2.1, 0.4, -0.5}, {-0.8, 1.5, -0.2}};  // du_i/dx_j
  const Vec3 gradT{40.0, -25.0, 10.0}, u0{5.0, -3.0, 2.0};
  GasTransport gas;
  gas.law = ViscosityLaw::constant;
  gas.viscosity_Pa_s = 1.5e-3;
  const double gamma = 1.4, rgas = gas.gas_constant;
  const double k = gas.cp(gamma) * gas.viscosity_Pa_s / gas.prandtl;
  auto vel = [&](const Vec3& x) {
    Vec3 v = u0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) v[i] += G[i][j] * x[j];
    return v;
  };
  auto temp = [&](const Vec3& x) { return 300.0 + dot(gradT, x); };
  const Field w = field_of(grid, [&](const Vec3& x) { return Primitive{1.2, vel(x), 1.2 * rgas * temp(x)}; });
  ViscousTerms vt(grid, gas, gamma);
  vt.prepare(grid, w, Boundaries::all(BoundaryKind::outflow), nullptr, 1);
  const Extent& e = grid.extent();
  const double mu = gas.viscosity_Pa_s, div = G[0][0] + G[1][1] + G[2][2];
  for (int d = 0; d < 3; ++d) {
    std::vector<double> buf(5 * e.ni);
    double* out[5];
    for (int v = 0; v < 5; ++v) out[v] = buf.data() + v * e.ni;
    for (int kk = 0; kk < e.nk; ++kk)
      for (int j = 0; j < e.nj; ++j) {
        vt.face_flux(grid, d, e.index(0, j, kk), e.ni, w, out);
        for (int i = 0; i < e.ni; ++i) {
          int lo[3] = {i, j, kk};
          --lo[d];
          Vec3 S = grid.face_area(d, i, j, kk);
          if (grid.is_uniform()) S = (1.0 / norm(S)) * S;  // per unit area
          const Vec3 xf = 0.5 * (grid.center(i, j, kk) + grid.center(lo[0], lo[1], lo[2]));
          const Vec3 uf = vel(xf);
          double F[3];
          for (int m = 0; m < 3; ++m) {
            F[m] = 0.0;
            for (int n = 0; n < 3; ++n) F[m] += mu * (G[m][n] + G[n][m]) * S[n];
            F[m] -= 2.0 / 3.0 * mu * div * S[m];
          }
          const double energy = uf[0] * F[0] + uf[1] * F[1] + uf[2] * F[2] + k * dot(gradT, S);
          const double scale = mu * 3.0 * norm(S);
          EXPECT_NEAR(out[0][i], 0.0, 1e-14);
          for (int m = 0; m < 3; ++m) EXPECT_NEAR(out[1 + m][i], F[m], 1e-11 * scale) << d << " " << m;
          EXPECT_NEAR(out[4][i], energy, 1e-10 * (scale * norm(uf) + k * norm(gradT) * norm(S))) << d;
        }
      }
  }
}

TEST(ViscousFlux, ExactForLinearFieldsOnUniformBlock) {
  expect_exact_linear_flux(Grid::uniform({6, 5, 4}, {{{0.0, 0.6}, {-0.2, 0.3}, {0.0, 0.2}}}));
}

TEST(ViscousFlux, ExactForLinearFieldsOnAffineCurvilinearBlock) {
  // sheared and rotated lattice: every cell a parallelepiped
  const std::array<int, 3> n{6, 5, 4};
  std::vector<Vec3> nodes;
  for (int k = 0; k <= n[2]; ++k)
    for (int j = 0; j <= n[1]; ++j)
      for (int i = 0; i <= n[0]; ++i)
        nodes.push_back(
            {0.1 * i + 0.03 * j - 0.02 * k, 0.02 * i + 0.09 * j + 0.01 * k, -0.01 * i + 0.02 * j + 0.08 * k});
  expect_exact_linear_flux(Grid::curvilinear(n, nodes));
}

// A no-slip wall moving and rotating: the face average of the ghost and interior velocities is the
// wall velocity at the face centre; density and pressure are mirrored.
TEST(NoSlipWall, GhostAverageIsTheWallVelocity) {
  const Grid g = Grid::uniform({4, 5, 3}, {{{0.0, 0.4}, {1.0, 1.5}, {0.0, 0.3}}});
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  BoundarySide& wall = b.side[1][0];
  wall.kind = BoundaryKind::no_slip_wall;
  wall.wall.velocity = {0.5, 0.0, -0.2};
  wall.wall.omega = {0.0, 0.0, 30.0};
  wall.wall.axis_point = {0.1, 0.0, 0.0};
  Field w = field_of(g, [](const Vec3& x) {
    return Primitive{1.0 + x[0], {3.0 * x[1], -x[0], 2.0}, 1e5 + x[2]};
  });
  fill_ghost_cells(g, b, 1.4, w, 1);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 4; ++i)
      for (int gl = 1; gl <= 2; ++gl) {
        const Vec3 xf = 0.5 * (g.center(i, 0, k) + g.center(i, -1, k));
        const Vec3 vw = wall.wall.at(xf);
        for (int m = 0; m < 3; ++m)
          EXPECT_NEAR(0.5 * (w(IVX + m, i, -gl, k) + w(IVX + m, i, gl - 1, k)), vw[m], 1e-14);
        EXPECT_EQ(w(IDN, i, -gl, k), w(IDN, i, gl - 1, k));
        EXPECT_EQ(w(IPR, i, -gl, k), w(IPR, i, gl - 1, k));
      }
  // the rotating wall's velocity is tangential here: omega_z x (x - x0) on the plane y = 1 has a y part
  // only from (x - x0); check one value against the formula directly
  const Vec3 xf = 0.5 * (g.center(2, 0, 1) + g.center(2, -1, 1));
  EXPECT_NEAR(xf[1], 1.0, 1e-15);
  EXPECT_NEAR(wall.wall.at(xf)[0], 0.5 - 30.0 * (xf[1] - 0.0), 1e-12);
}

// Isothermal wall: the temperature ghosts make the face temperature the wall's.
TEST(NoSlipWall, IsothermalTemperatureGhosts) {
  const Grid g = Grid::uniform({3, 4, 1}, {{{0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}}});
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[1][1].kind = BoundaryKind::no_slip_wall;
  b.side[1][1].thermal = WallThermal::isothermal;
  b.side[1][1].wall_temperature_K = 250.0;
  std::vector<double> T(g.extent().cells_with_ghosts(), 0.0);
  for (int j = -2; j < 6; ++j)
    for (int i = -2; i < 5; ++i) T[g.extent().index(i, j, 0)] = 300.0 + 10.0 * j + i;
  fill_wall_temperature(g, b, T.data());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(0.5 * (T[g.extent().index(i, 4, 0)] + T[g.extent().index(i, 3, 0)]), 250.0, 1e-12);
    EXPECT_NEAR(0.5 * (T[g.extent().index(i, 5, 0)] + T[g.extent().index(i, 2, 0)]), 250.0, 1e-12);
  }
}

// Farfield: a free stream is left as it is; a subsonic boundary takes the outgoing Riemann invariant
// from the interior and the incoming one from the free stream; supersonic outflow is extrapolated.
TEST(Farfield, CharacteristicGhostStates) {
  const double gamma = 1.4;
  const Grid g = Grid::uniform({3, 3, 1}, {{{0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}}});
  Boundaries b = Boundaries::all(BoundaryKind::far_field);
  const Primitive inf{1.2, {60.0, 5.0, 0.0}, 1e5};
  for (auto& d : b.side)
    for (auto& s : d) s.inflow = inf;
  Field w = field_of(g, [&](const Vec3&) { return inf; });
  fill_ghost_cells(g, b, gamma, w, 1);
  for (int v = 0; v < kNumVars; ++v) {
    const double ref = v == 0 ? inf.rho : v == 4 ? inf.p : inf.velocity[v - 1];
    EXPECT_NEAR(w(v, -1, 1, 0), ref, 1e-12 * std::max(1.0, std::fabs(ref)));
    EXPECT_NEAR(w(v, 3, 1, 0), ref, 1e-12 * std::max(1.0, std::fabs(ref)));
  }
  // perturbed interior at the x_hi (outflow) side: R+ from inside, R- from the free stream
  Field w2 = field_of(g, [&](const Vec3&) { return Primitive{1.1, {70.0, 3.0, 0.0}, 0.9e5}; });
  fill_ghost_cells(g, b, gamma, w2, 1);
  auto c = [&](double rho, double p) { return std::sqrt(gamma * p / rho); };
  const double rp_in = 70.0 + 2.0 * c(1.1, 0.9e5) / (gamma - 1.0);
  const double rm_inf = 60.0 - 2.0 * c(inf.rho, inf.p) / (gamma - 1.0);
  const double ug = w2(IVX, 3, 1, 0), cg = c(w2(IDN, 3, 1, 0), w2(IPR, 3, 1, 0));
  EXPECT_NEAR(ug + 2.0 * cg / (gamma - 1.0), rp_in, 1e-9);
  EXPECT_NEAR(ug - 2.0 * cg / (gamma - 1.0), rm_inf, 1e-9);
  EXPECT_NEAR(w2(IVY, 3, 1, 0), 3.0, 1e-12);  // outflow: tangential velocity from the interior
  EXPECT_NEAR(w2(IPR, 3, 1, 0) / std::pow(w2(IDN, 3, 1, 0), gamma), 0.9e5 / std::pow(1.1, gamma), 1e-6);
  // supersonic outflow (u = 800 m/s > c) through x_hi: the interior state
  Field w3 = field_of(g, [&](const Vec3&) { return Primitive{1.0, {800.0, 0.0, 0.0}, 1e5}; });
  fill_ghost_cells(g, b, gamma, w3, 1);
  EXPECT_EQ(w3(IVX, 3, 1, 0), 800.0);
  EXPECT_EQ(w3(IPR, 4, 1, 0), 1e5);
}

// The existing kinds give bitwise the same ghosts as the solver's own filling (the function the solver
// will call), on uniform and curvilinear blocks.
TEST(GhostCells, SameAsSolverForInviscidKinds) {
  const std::array<int, 3> n{5, 4, 3};
  std::vector<Vec3> nodes;
  for (int k = 0; k <= n[2]; ++k)
    for (int j = 0; j <= n[1]; ++j)
      for (int i = 0; i <= n[0]; ++i)
        nodes.push_back(
            {0.2 * i + 0.02 * std::sin(j + k), 0.25 * j + 0.03 * std::cos(i), 0.3 * k + 0.01 * i * j});
  for (bool curv : {false, true}) {
    Grid g = curv ? Grid::curvilinear(n, nodes) : Grid::uniform(n, {{{0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}}});
    Boundaries b;
    b.side[0][0].kind = BoundaryKind::inflow;
    b.side[0][0].inflow = {1.3, {2.0, 0.1, 0.0}, 2.0};
    b.side[0][1].kind = BoundaryKind::outflow;
    b.side[1][0].kind = BoundaryKind::slip_wall;
    b.side[1][1].kind = BoundaryKind::symmetry;
    b.side[2][0].kind = b.side[2][1].kind = BoundaryKind::periodic;
    SolverOptions o;
    Solver s(g, o, b);
    s.initialize([](const Vec3& x) {
      return Primitive{1.0 + 0.3 * x[0], {0.5 + x[1], 0.2 - x[2], 0.1 * x[0]}, 1.0 + 0.2 * x[1] * x[2]};
    });
    const Field& ws = s.primitives();
    Field w = ws;
    const Extent& e = g.extent();
    for (int k = -e.ng; k < e.nk + e.ng; ++k)  // scramble the ghosts
      for (int j = -e.ng; j < e.nj + e.ng; ++j)
        for (int i = -e.ng; i < e.ni + e.ng; ++i)
          if (i < 0 || j < 0 || k < 0 || i >= e.ni || j >= e.nj || k >= e.nk)
            for (int v = 0; v < kNumVars; ++v) w(v, i, j, k) = -999.0;
    fill_ghost_cells(g, b, 1.4, w, 1);
    for (std::size_t c = 0; c < e.cells_with_ghosts(); ++c)
      for (int v = 0; v < kNumVars; ++v) EXPECT_EQ(w.var(v)[c], ws.var(v)[c]) << curv << " " << c << " " << v;
  }
}

// Patches: symmetry ahead of a plate and a no-slip wall along it on the same side.
TEST(GhostCells, SidePatches) {
  const Grid g = Grid::uniform({8, 4, 1}, {{{-0.4, 1.2}, {0.0, 0.4}, {0.0, 0.1}}});
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[1][0].kind = BoundaryKind::symmetry;
  BoundaryPatch plate;
  plate.a = {0, 1};  // z: the only cell
  plate.b = {2, 8};  // x: cells from x = 0
  plate.condition.kind = BoundaryKind::no_slip_wall;
  b.side[1][0].patches.push_back(plate);
  validate(b, g.extent());
  Field w = field_of(g, [](const Vec3&) { return Primitive{1.0, {10.0, 2.0, 0.0}, 1e5}; });
  fill_ghost_cells(g, b, 1.4, w, 1);
  EXPECT_EQ(w(IVX, 1, -1, 0), 10.0);   // symmetry: tangential kept
  EXPECT_EQ(w(IVY, 1, -1, 0), -2.0);   // normal reversed
  EXPECT_EQ(w(IVX, 2, -1, 0), -10.0);  // no-slip: all reversed
  EXPECT_EQ(w(IVY, 2, -1, 0), -2.0);
  BoundaryPatch bad = plate;
  bad.b = {4, 9};
  b.side[1][0].patches.push_back(bad);
  EXPECT_THROW(validate(b, g.extent()), std::invalid_argument);
}

// Wall distance of a flat plate starting at x = 0 behind a symmetry plane: y above the plate, the
// distance to the leading edge ahead of it (the TMR's true minimum distance).
TEST(WallDistance, FlatPlateWithLeadingEdge) {
  const Grid g = Grid::uniform({16, 8, 1}, {{{-0.4, 1.2}, {0.0, 0.4}, {0.0, 0.1}}});
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[1][0].kind = BoundaryKind::symmetry;
  BoundaryPatch plate;
  plate.a = {0, 1};
  plate.b = {4, 16};
  plate.condition.kind = BoundaryKind::no_slip_wall;
  b.side[1][0].patches.push_back(plate);
  const std::vector<double> d = wall_distance(g, b);
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 16; ++i) {
      const Vec3 x = g.center(i, j, 0);
      const double exact = x[0] >= 0.0 ? x[1] : std::hypot(x[0], x[1]);
      EXPECT_NEAR(d[g.extent().index(i, j, 0)], exact, 1e-12) << i << " " << j;
    }
  // a body's signed distance is combined by the minimum
  const std::vector<double> d2 = wall_distance(g, b, [](const Vec3& x) { return -(0.05 - x[1]); });
  EXPECT_NEAR(d2[g.extent().index(10, 3, 0)], std::fabs(0.05 - g.center(10, 3, 0)[1]), 1e-12);
}

// An annulus as a curvilinear O-grid: the azimuth is detected as closed, its ghost cells are the
// wrapped interior cells (true geometry), and the cell areas sum to the polygonal annulus.
TEST(Grid, ClosedDirectionWrapsGhostNodes) {
  const int nr = 4, nt = 24;
  const double r1 = 1.0, r2 = 2.0, h = 0.1;
  std::vector<Vec3> nodes;
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= nt; ++j)
      for (int i = 0; i <= nr; ++i) {
        const double r = r1 + (r2 - r1) * i / nr, t = 2.0 * std::numbers::pi * (j % nt) / nt;
        nodes.push_back({r * std::cos(t), r * std::sin(t), h * k});
      }
  const Grid g = Grid::curvilinear({nr, nt, 1}, nodes);
  EXPECT_FALSE(g.is_closed(0));
  EXPECT_TRUE(g.is_closed(1));
  EXPECT_FALSE(g.is_closed(2));
  for (int i = 0; i < nr; ++i) {
    const Vec3 a = g.center(i, -1, 0), b = g.center(i, nt - 1, 0);
    const Vec3 c = g.center(i, nt + 1, 0), d = g.center(i, 1, 0);
    EXPECT_NEAR(norm(a - b), 0.0, 1e-14);
    EXPECT_NEAR(norm(c - d), 0.0, 1e-14);
    EXPECT_NEAR(g.volume(i, -2, 0), g.volume(i, nt - 2, 0), 1e-15);
  }
  double v = 0.0;
  for (int j = 0; j < nt; ++j)
    for (int i = 0; i < nr; ++i) v += g.volume(i, j, 0);
  const double polygon = 0.5 * nt * std::sin(2.0 * std::numbers::pi / nt) * (r2 * r2 - r1 * r1) * h;
  EXPECT_NEAR(v, polygon, 1e-12);
}

// Log layer: nu~ = kappa u_tau y and dU/dy = u_tau/(kappa y) with nu << nu~ balance production,
// destruction and diffusion exactly when c_w1 = c_b1/kappa^2 + (1 + c_b2)/sigma (that is where the
// constant comes from). The discrete SA residual of such a column must vanish to the truncation error
// of the central difference of ln y in the vorticity (dy^2/(3 y^2) <= 1.3e-4), amplified by
// df_w/dr ~ 2.5 at r = 1 in the destruction (3.4e-4 of it measured), plus the f_v2 term (nu/nu~ ~ 5e-6):
// tolerance 1e-3 of the destruction. The journal typo c_w1 = c_b1/kappa + ... (TMR page) would leave
// 15 % of it.
TEST(SpalartAllmaras, LogLayerBalance) {
  const int n = 50;
  const double y0 = 0.05, y1 = 0.1, ut = 1.0, kappa = 0.41, nu = 1e-7;
  const Grid g = Grid::uniform({1, n, 1}, {{{0.0, 0.01}, {y0, y1}, {0.0, 0.01}}});
  GasTransport gas;
  gas.law = ViscosityLaw::constant;
  gas.viscosity_Pa_s = nu;  // rho = 1
  const Field w = field_of(g, [&](const Vec3& x) {
    return Primitive{1.0, {ut / kappa * std::log(x[1]), 0.0, 0.0}, gas.gas_constant * 300.0};
  });
  ViscousTerms vt(g, gas, 1.4);
  vt.prepare(g, w, Boundaries::all(BoundaryKind::outflow), nullptr, 1);
  std::vector<double> d(g.extent().cells_with_ghosts());
  for (int j = -2; j < n + 2; ++j) d[g.extent().index(0, j, 0)] = g.center(0, j, 0)[1];
  for (SaVariant var : {SaVariant::sa_neg, SaVariant::sa_neg_noft2}) {
    SpalartAllmaras sa(g, var, d);
    for (int j = -2; j < n + 2; ++j)
      sa.nu_tilde()[g.extent().index(0, j, 0)] = kappa * ut * g.center(0, j, 0)[1];
    sa.residual(g, w, vt, nullptr, 1);
    const SaConstants k;
    for (int j = 2; j < n - 2; ++j) {
      const std::size_t c = g.extent().index(0, j, 0);
      const double destruction = k.cw1() * kappa * kappa * ut * ut;  // c_w1 f_w (nu~/d)^2, f_w = 1
      EXPECT_LT(std::fabs(sa.residual_values()[c] / g.volume(0, j, 0)), 1e-3 * destruction) << j;
    }
  }
  // and with a wrong c_w1 (here: c_w2 changed does not matter at r = 1, kappa does) it would not vanish:
  const SaSource s = sa_source(SaConstants{}, false, kappa * ut * 0.07, nu, ut / (kappa * 0.07), 0.07);
  EXPECT_NEAR(s.production, 0.1355 * ut * ut, 1e-4);
  EXPECT_NEAR(s.destruction, SaConstants{}.cw1() * kappa * kappa * ut * ut, 1e-4);
  EXPECT_NEAR(SaConstants{}.cw1(), 3.2391, 1e-4);
}

// SA-neg for nu~ < 0: the source pushes nu~ back towards zero (production c_b1 (1 - c_t3) Omega nu~ > 0,
// destruction term + c_w1 (nu~/d)^2 > 0) and the eddy viscosity is zero.
TEST(SpalartAllmaras, NegativeBranch) {
  const SaConstants k;
  const SaSource s = sa_source(k, true, -2e-5, 1.5e-5, 100.0, 0.01);
  EXPECT_GT(s.source, 0.0);
  EXPECT_NEAR(s.production, k.cb1 * (1.0 - k.ct3) * 100.0 * -2e-5, 1e-15);
  EXPECT_NEAR(s.destruction, -k.cw1() * 4e-6, 1e-15);
  EXPECT_GT(s.jacobian_diag, 0.0);
  const Grid g = Grid::uniform({2, 1, 1}, {{{0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0}}});
  SpalartAllmaras sa(g, SaVariant::sa_neg, std::vector<double>(g.extent().cells_with_ghosts(), 1.0));
  const Field w = field_of(g, [](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e5}; });
  std::vector<double> mu(g.extent().cells_with_ghosts(), 1.8e-5), mut(mu.size());
  sa.nu_tilde()[g.extent().index(0, 0, 0)] = -1e-4;
  sa.nu_tilde()[g.extent().index(1, 0, 0)] = 1e-4;
  sa.eddy_viscosity(w, mu, mut.data());
  EXPECT_EQ(mut[g.extent().index(0, 0, 0)], 0.0);
  const double chi = 1e-4 / 1.8e-5;
  EXPECT_NEAR(mut[g.extent().index(1, 0, 0)], 1e-4 * std::pow(chi, 3) / (std::pow(chi, 3) + std::pow(7.1, 3)),
              1e-18);
}

}  // namespace
}  // namespace beamride::cfd

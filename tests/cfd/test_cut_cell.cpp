// Cut-cell walls (docs/cfd.md, "Cut-cell walls"): the sub-cell quadrature against exact volumes and
// areas, the closure of every cut cell (a gas at rest stays at rest), conservation with the body's
// impulse, state redistribution of tiny cells at the full CFL step, thread independence, knife edges
// covered and thin walls refused, and a shock reflected off an inclined wall against the exact solution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "core/cfd/cut_cell.hpp"
#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/immersed.hpp"
#include "core/cfd/solver.hpp"
#include "core/coupling/pulse_grid.hpp"
#include "core/vehicle/scaling.hpp"

namespace beamride::cfd {
namespace {

constexpr double kPi = std::numbers::pi;

SolidShape sphere(const Vec3& c, double r) {
  return {[=](const Vec3& p) { return norm(p - c) - r; },
          [=](const Vec3& p) {
            const Vec3 d = p - c;
            return (1.0 / norm(d)) * d;
          }};
}
// Half-space dot(x - c, n) < 0 is solid.
SolidShape plane(const Vec3& c, const Vec3& n) {
  return {[=](const Vec3& p) { return dot(p - c, n); }, [=](const Vec3&) { return n; }};
}

// Cut-cell walls with the state redistribution rd, one thread.
SolverOptions cut_cell_options(Redistribution rd) {
  SolverOptions o;
  o.redistribution = rd;
  o.walls = WallModel::cut_cell;
  o.threads = 1;
  return o;
}

double fluid_volume(const Grid& g, const CutCellGeometry& cut) {
  const Extent& e = g.extent();
  double v = 0.0;
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) v += cut.fluid_volume(e.index(i, j, k));
  return v;
}
double wall_area(const Grid& g, const CutCellGeometry& cut) {
  double a = 0.0;
  for (const CutCell& c : cut.cells())
    a += norm(c.wall) * g.volume(0, int((c.cell / g.extent().si()) % g.extent().sj()) - g.extent().ng, 0);
  return a;
}

// Volume fractions and wall areas against exact values: a sphere off the lattice in 3-D (fluid volume
// box - 4/3 pi R^3, wall area 4 pi R^2), an inclined plane (exact for the linear-phi estimate up to
// the sub-cells the plane crosses at a corner), and an axisymmetric sphere on the axis (per radian:
// fluid volume box - 2/3 R^3, wall area 2 R^2). The closure: the wall vector is the faces' sum, so
// sum alpha A n + A_w n_w = 0 per cell to round-off.
TEST(CutCell, VolumeFractionsAndWallAreasAgainstExact) {
  double err16 = 0.0;
  for (int n : {16, 32}) {
    const Grid g = Grid::uniform({n, n, n}, {{{-1, 1}, {-1, 1}, {-1, 1}}});
    const double R = 0.61, h = 2.0 / n;
    const CutCellGeometry cut(g, sphere({0.031, -0.017, 0.043}, R));
    const double exact = 8.0 - 4.0 / 3.0 * kPi * R * R * R;
    const double area = 4.0 * kPi * R * R;
    // the volume error, second order in h: measured 3.5e-4 (16) and 9.1e-5 (32) of the sphere's volume
    // (order 1.95); bound 0.1 h^2 of it
    const double err = std::fabs(fluid_volume(g, cut) - exact);
    EXPECT_LT(err, 0.1 * h * h * (4.0 / 3.0 * kPi * R * R * R)) << n;
    if (n == 32) {
      EXPECT_GT(std::log2(err16 / err), 1.8);
    }
    err16 = err;
    // the wall area from the closure: a staircase would give 1.5 x area; the cut cells within 1 %
    EXPECT_NEAR(wall_area(g, cut), area, 1e-2 * area) << n;
    for (const CutCell& c : cut.cells()) {
      const Extent& e = g.extent();
      for (int d = 0; d < 3; ++d) {
        const double net = (cut.aperture(d)[c.cell + e.stride(d)] - cut.aperture(d)[c.cell]) / h;
        EXPECT_EQ(net - c.wall[d], 0.0);
      }
    }
  }
  {
    const Grid g = Grid::uniform({24, 24, 24}, {{{0, 1}, {0, 1}, {0, 1}}});
    const Vec3 nrm = (1.0 / std::sqrt(1.0 + 0.36 + 0.04)) * Vec3{1.0, 0.6, 0.2};
    const Vec3 c{0.4, 0.5, 0.5};
    const CutCellGeometry cut(g, plane(c, nrm));
    // exact fluid volume of the unit cube above the plane, by 400^3 midpoint sampling would be slow:
    // the plane crosses the cube without touching its edges, so the volume is that of the prism
    // integral: V = integral over (y, z) of (1 - x_plane(y, z)) with x_plane = 0.4 - (0.6 (y - 0.5) +
    // 0.2 (z - 0.5)) / 1 in [0, 1] for all y, z: V = 1 - 0.4 = 0.6.
    EXPECT_NEAR(fluid_volume(g, cut), 0.6, 1e-6);
    // the wall: area 1/n_x = 1.183 of the plane within the cube, along nrm
    Vec3 a{0, 0, 0};
    for (const CutCell& cc : cut.cells()) a = a + std::pow(1.0 / 24, 3) * cc.wall;
    // the sum telescopes to the apertures of the cube's faces: their sub-face quadrature (linear phi
    // per sub-face, exact for a plane along a lattice direction) is within 2e-6 here
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(a[d], nrm[d] / nrm[0], 1e-5);
  }
  {
    const double R = 0.5;
    const Grid g = Grid::axisymmetric(48, 24, {-1, 1}, {0, 1});
    const CutCellGeometry cut(g, SolidShape::of(BodyOfRevolution::sphere({0.013, 0, 0}, R, 256)));
    const double exact = 2.0 * 0.5 - 2.0 / 3.0 * R * R * R;  // per radian: (box r^2/2) - sphere / 2 pi
    EXPECT_NEAR(fluid_volume(g, cut), exact, 2e-4 * exact);
    EXPECT_NEAR(wall_area(g, cut), 2.0 * R * R, 1e-2 * 2.0 * R * R);
  }
}

struct Rest {
  double max_speed = 0, max_dp = 0;
};
Rest rest_after(Solver& s, int steps) {
  for (int n = 0; n < steps; ++n) s.step(s.stable_dt());
  const Extent& e = s.grid().extent();
  Rest r;
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        if (!s.body()->is_fluid(e.index(i, j, k))) continue;
        const Primitive q = s.primitive(i, j, k);
        r.max_speed = std::max(r.max_speed, norm(q.velocity));
        r.max_dp = std::max(r.max_dp, std::fabs(q.p - 1.0));
      }
  return r;
}

// A gas at rest around a sphere off the lattice (3-D) and around a body of revolution (axisymmetric)
// stays at rest: 50 steps, velocity below 1e-13 of the sound speed (1.18), pressure within 1e-13; with
// the default redistribution and the weighted one (any average of equal states is that state).
TEST(CutCell, GasAtRestStaysAtRest) {
  for (Redistribution rd : {Redistribution::linear, Redistribution::weighted}) {
    SolverOptions o;
    o.walls = WallModel::cut_cell;
    o.threads = 1;
    o.redistribution = rd;
    {
      Solver s(Grid::uniform({20, 20, 20}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o,
               Boundaries::all(BoundaryKind::slip_wall));
      s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
      s.set_body(sphere({0.037, -0.051, 0.022}, 0.53));
      ASSERT_GT(s.body()->cut_cells()->cells().size(), 100u);
      const Rest r = rest_after(s, 50);
      EXPECT_LT(r.max_speed, 1e-13);
      EXPECT_LT(r.max_dp, 1e-13);
    }
    {
      Boundaries b = Boundaries::all(BoundaryKind::slip_wall);
      b.side[1][0].kind = BoundaryKind::axis;
      Solver s(Grid::axisymmetric(48, 24, {-1, 1}, {0, 1}), o, b);
      s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
      // a cone-cylinder-ish profile from pole to pole
      s.set_body(BodyOfRevolution{
          {{-0.61, 0.0}, {-0.2, 0.33}, {0.43, 0.33}, {0.43, 0.0}}, {0.0, 0.0, 0.0}, {1, 0, 0}});
      ASSERT_GT(s.body()->cut_cells()->cells().size(), 20u);
      const Rest r = rest_after(s, 50);
      EXPECT_LT(r.max_speed, 1e-13);
      EXPECT_LT(r.max_dp, 1e-13);
    }
  }
}

// Weighted SRD (Giuliani et al. 2022; docs/cfd.md, "Cut-cell walls") takes of a small cell's
// neighbours the weight a = (1/2 - kappa) V / (their fluid volume) of the shares they give its
// neighbourhood: it is the unweighted form where they hold exactly what the small cell lacks of half a
// cell. A channel along y that straddles a lattice face makes two columns of cut cells, each the
// other's only neighbour. Half a cell wide (kappa = 1/4 exactly, 2 of the 8 sub-cells across):
// a = (1/2 - 1/4) / (1/4) = 1 for all, and a pressure pulse along the channel evolves bitwise as with
// the unweighted `linear` form. Four fifths of a cell wide (kappa 0.4, a = 1/4) the two differ, so the
// comparison sees the weights.
TEST(CutCell, WeightedRedistributionIsUnweightedWhereTheWeightsAreOne) {
  auto run = [](double width_cells, Redistribution rd) {
    const int n = 8;
    const double h = 1.0 / n;
    SolverOptions o;
    o.walls = WallModel::cut_cell;
    o.threads = 1;
    o.redistribution = rd;
    Boundaries b = Boundaries::all(BoundaryKind::slip_wall);
    b.side[1][0].kind = b.side[1][1].kind = BoundaryKind::periodic;
    Solver s(Grid::uniform({n, 2 * n, 1}, {{{0, 1}, {0, 2}, {0, h}}}), o, b);
    s.initialize([](const Vec3& x) {
      return Primitive{1.0, {0, 0, 0}, 1.0 + 0.5 * std::exp(-std::pow((x[1] - 1.0) / 0.3, 2))};
    });
    const double half = 0.5 * width_cells * h;
    s.set_body({[=](const Vec3& p) { return half - std::fabs(p[0] - 0.5); },
                [](const Vec3& p) {
                  return Vec3{p[0] < 0.5 ? -1.0 : 1.0, 0.0, 0.0};
                }});
    const CutCellGeometry* cut = s.body()->cut_cells();
    EXPECT_EQ(cut->small_cells(), std::size_t(4 * n));
    for (std::size_t c : cut->touched_cells()) EXPECT_NEAR(cut->kappa()[c], 0.5 * width_cells, 1e-15);
    for (int k = 0; k < 40; ++k) s.step(s.stable_dt());
    return s.conserved().raw();
  };
  const std::vector<double> linear = run(0.5, Redistribution::linear),
                            weighted = run(0.5, Redistribution::weighted);
  ASSERT_EQ(linear.size(), weighted.size());
  for (std::size_t q = 0; q < linear.size(); ++q) ASSERT_EQ(linear[q], weighted[q]) << q;
  const std::vector<double> l3 = run(0.8, Redistribution::linear), w3 = run(0.8, Redistribution::weighted);
  double diff = 0.0;
  for (std::size_t q = 0; q < l3.size(); ++q) diff = std::max(diff, std::fabs(l3[q] - w3[q]));
  EXPECT_GT(diff, 1e-4);  // the pulse's amplitude is 0.5: the weights move the states visibly
}

// Residual mode (steady marching) at rest: R = V dU/dt vanishes to round-off in every cell, cut cells
// included, and the current load on a sphere in uniform pressure is zero to round-off of p times its
// area (the wall vectors sum to the block's open faces, which cancel).
TEST(CutCell, ResidualAndLoadAtRest) {
  SolverOptions o;
  o.walls = WallModel::cut_cell;
  o.threads = 1;
  Solver s(Grid::uniform({16, 16, 16}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o,
           Boundaries::all(BoundaryKind::slip_wall));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
  s.set_body(sphere({0.037, -0.051, 0.022}, 0.53));
  Field r;
  s.residual(r);
  double rmax = 0.0;
  for (double x : r.raw()) rmax = std::max(rmax, std::fabs(x));
  const double h = 2.0 / 16;
  EXPECT_LT(rmax, 1e-14 * h * h);  // momentum fluxes p h^2 = 1.6e-2 cancel to round-off
  const ForceMoment fm = s.current_wall_load();
  EXPECT_LT(norm(fm.force), 1e-13 * 4.0 * kPi * 0.53 * 0.53);
}

// A triangle's sharp tip inside one cell (docs/cfd.md, "Cut-cell walls"; docs/coupling.md, "Why the
// lattice scatter"): the tip cell's wall is split in its two facets (EdgeWall), whose axial areas have
// opposite signs and which sum to the cell's wall vector. In a gas at rest with p = 1 + G x, the load on
// a closed solid is -G (its area) e_x exactly (the divergence theorem), and the least-squares wall
// pressure is exact for a linear field, at the wall point of each cut cell. Measured: 7.4 % short, as
// with the tip cell's single wall vector (the facets' centroids are a sixth of a cell apart here); the
// error is the cut cells' wall points (the surface point closest to the cell centre, not the facet's
// centroid). The 3.2 % once measured per facet came from facet areas 1/h_z too large on planar blocks
// (EdgeWallsOfAPlanarBlockAreThoseOfItsExtrusion). At rest (G = 0) the load is zero to round-off.
TEST(CutCell, SharpTipLoadsEachFacetWithItsOwnPressure) {
  const int n = 32;
  const Grid g = Grid::uniform({n, n, 1}, {{{0, 1}, {0, 1}, {0, 1.0 / n}}});
  // the triangle (0.3, 0.2), (0.7, 0.2), (0.5 + 0.1 / n, 0.62): its tip in the cell (16, 19)
  const Vec3 a{0.3, 0.2, 0}, b{0.7, 0.2, 0}, c{0.5 + 0.1 / n, 0.62, 0};
  auto edge_plane = [](const Vec3& p, const Vec3& q) {  // outward unit normal of edge p -> q (ccw)
    const Vec3 d = q - p;
    return (1.0 / norm(d)) * Vec3{d[1], -d[0], 0};
  };
  const Vec3 n0 = edge_plane(a, b), n1 = edge_plane(b, c), n2 = edge_plane(c, a);
  const SolidShape tri{[=](const Vec3& x) {
                         return std::max({dot(x - a, n0), dot(x - b, n1), dot(x - c, n2)});
                       },
                       [=](const Vec3& x) {
                         const double d0 = dot(x - a, n0), d1 = dot(x - b, n1), d2 = dot(x - c, n2);
                         return d0 >= d1 && d0 >= d2 ? n0 : (d1 >= d2 ? n1 : n2);
                       }};
  const double area = 0.5 * 0.4 * 0.42;
  SolverOptions o;
  o.walls = WallModel::cut_cell;
  o.threads = 1;
  for (const double grad : {0.0, 0.5}) {
    Solver s(g, o, Boundaries::all(BoundaryKind::slip_wall));
    s.initialize([&](const Vec3& x) { return Primitive{1.0, {0, 0, 0}, 1.0 + grad * x[0]}; });
    s.set_body(tri);
    const CutCellGeometry& cut = *s.body()->cut_cells();
    ASSERT_EQ(cut.edge_walls().size(), 1u);
    const EdgeWall& ew = cut.edge_walls()[0];
    const CutCell& cc = cut.cells()[ew.cut];
    EXPECT_EQ(int(cc.cell % g.extent().si()) - g.extent().ng, 16);
    EXPECT_LT(ew.wall[0][0] * ew.wall[1][0], 0.0);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(ew.wall[0][d] + ew.wall[1][d], cc.wall[d], 1e-12 * n);
    const double depth = 1.0 / n, fx = s.current_wall_load().force[0] / depth;
    if (grad == 0.0)
      EXPECT_LT(std::fabs(fx), 1e-13);
    else
      EXPECT_NEAR(fx, -grad * area, 0.08 * grad * area);
  }
}

// A periodic box (no boundary carries momentum or energy) with a sphere off the lattice, hit by an
// off-centre blast: mass and energy of the fluid (sum kappa V U) conserved to round-off, and the fluid's
// momentum change plus the impulse on the sphere zero to round-off (SSP-RK2 and SSP-RK3, the load's
// stage weights; every state redistribution).
TEST(CutCell, ConservationWithBodyImpulse) {
  for (TimeScheme ts : {TimeScheme::ssp_rk2, TimeScheme::ssp_rk3})
    for (Redistribution rd : {Redistribution::linear, Redistribution::linear_wall_bounds,
                              Redistribution::piecewise_constant, Redistribution::weighted}) {
      SolverOptions o = cut_cell_options(rd);
      o.time = ts;
      const int n = 20;
      Solver s(Grid::uniform({n, n, n}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o,
               Boundaries::all(BoundaryKind::periodic));
      s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
      s.set_body(sphere({0.1, 0.05, 0.013}, 0.37));
      ASSERT_GT(s.body()->cut_cells()->small_cells(), 5u);
      const DepositionSource src{{-0.4, -0.3, 0.2}, {0, 0, 0}};
      deposit_energy(s, uniform_energy_field(s.grid(), 5.0, 0.25, src), 5.0 / 7.0, src);
      Vec3 impulse{0, 0, 0};
      const Totals t0 = s.totals();
      s.advance(1.0, 60, [&] { impulse = impulse + s.last_dt() * s.wall_load().force; });
      const Totals t1 = s.totals();
      ASSERT_GT(norm(impulse), 1e-3);
      // the same box without the body drifts by 1.4e-13 (mass) and 1.5e-13 (energy) over these 60 steps
      // (measured: the round-off of the blast's near-vacuum core); with cut cells 1.2e-13 and 1.5e-13
      EXPECT_NEAR(t1.mass, t0.mass, 5e-13 * t0.mass);
      EXPECT_NEAR(t1.energy, t0.energy, 5e-13 * t0.energy);
      const Vec3 dp = t1.momentum - t0.momentum;
      for (int m = 0; m < 3; ++m) EXPECT_NEAR(dp[m] + impulse[m], 0.0, 1e-12 * norm(impulse)) << m;
    }
}

// Redistribution of a part of the touched cells (CutCellGeometry::redistribution_part, what a forest's
// window does for its own patch) gives those cells the whole redistribution's values bit for bit and
// leaves every other cell as it was, for a part and for its complement, each from the same state; a
// cell that redistribution does not touch is refused. Every form, on a sphere off the lattice with a state
// that varies from cell to cell (slopes, limiters and the positivity check all in play).
TEST(CutCell, RedistributionOfAPartIsTheWholesOnItsCells) {
  for (Redistribution rd : {Redistribution::linear, Redistribution::linear_wall_bounds,
                            Redistribution::piecewise_constant, Redistribution::weighted}) {
    const int n = 20;
    Solver s(Grid::uniform({n, n, n}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), cut_cell_options(rd),
             Boundaries::all(BoundaryKind::periodic));
    s.initialize([](const Vec3& x) {
      return Primitive{1.0 + 0.3 * std::sin(4.0 * x[0] + x[2]),
                       {0.4 * std::cos(3.0 * x[1]), 0.2 * x[0], -0.3 * x[2]},
                       1.0 + 0.5 * std::cos(2.0 * x[0] * x[1] + x[2])};
    });
    s.set_body(sphere({0.1, 0.05, 0.013}, 0.37));
    const CutCellGeometry& cut = *s.body()->cut_cells();
    ASSERT_GT(cut.small_cells(), 5u);
    const Field before = s.conserved();
    Field whole = before;
    cut.redistribute(whole);
    std::vector<std::size_t> part, rest;
    const Extent& e = s.grid().extent();
    for (const std::size_t c : cut.touched_cells())
      (std::size_t((c % std::size_t(e.si())) - std::size_t(e.ng)) < std::size_t(n / 2) ? part : rest)
          .push_back(c);
    ASSERT_GT(part.size(), 10u);
    ASSERT_GT(rest.size(), 10u);
    // each part from the same state (as each window gathers the state before any takes its cells back)
    for (const std::vector<std::size_t>* cells : {&part, &rest}) {
      Field some = before;
      cut.redistribute(some, cut.redistribution_part(*cells));
      std::vector<std::uint8_t> in(before.raw().size() / kNumVars, 0);
      for (const std::size_t c : *cells) in[c] = 1;
      std::size_t changed = 0;
      for (std::size_t c = 0; c < in.size(); ++c)
        for (int v = 0; v < kNumVars; ++v) {
          ASSERT_EQ(some.var(v)[c], in[c] ? whole.var(v)[c] : before.var(v)[c])
              << to_string(rd) << " cell " << c;
          changed += in[c] && whole.var(v)[c] != before.var(v)[c];
        }
      EXPECT_GT(changed, cells->size()) << to_string(rd);  // its cells did change
    }
    std::size_t untouched = 0;
    while (cut.touched()[untouched] != 0) ++untouched;
    EXPECT_THROW(cut.redistribution_part({untouched}), std::invalid_argument);
  }
}

// The same balance on an axisymmetric block (per radian), periodic in x, the axis below and a slip wall
// at r = 1: mass conserved to round-off, and the axial momentum change plus the axial impulse on a body
// of revolution (a sphere off the lattice) zero to round-off, after a pressure jump of 10 beside it.
TEST(CutCell, AxisymmetricConservationWithBodyImpulse) {
  SolverOptions o;
  o.walls = WallModel::cut_cell;
  o.threads = 1;
  Boundaries b = Boundaries::all(BoundaryKind::slip_wall);
  b.side[0][0].kind = b.side[0][1].kind = BoundaryKind::periodic;
  b.side[1][0].kind = BoundaryKind::axis;
  Solver s(Grid::axisymmetric(48, 24, {-1, 1}, {0, 1}), o, b);
  s.initialize([](const Vec3& x) {
    return Primitive{1.0, {0, 0, 0}, x[0] < -0.3 && x[0] > -0.7 ? 10.0 : 1.0};
  });
  s.set_body(BodyOfRevolution::sphere({0.013, 0, 0}, 0.41, 256));
  ASSERT_GT(s.body()->cut_cells()->small_cells(), 2u);
  const Totals t0 = s.totals();
  double impulse = 0.0;
  for (int n = 0; n < 80; ++n) {
    s.step(s.stable_dt());
    impulse += s.last_dt() * s.wall_load().force[0];
  }
  const Totals t1 = s.totals();
  ASSERT_GT(std::fabs(impulse), 1e-3);
  EXPECT_NEAR(t1.mass, t0.mass, 1e-13 * t0.mass);
  EXPECT_NEAR(t1.momentum[0] - t0.momentum[0] + impulse, 0.0, 1e-12 * std::fabs(impulse));
}

// A plane placed so that cells of kappa ~ 1e-3 and below exist; a pressure jump of 20 next to it at
// the full CFL step (0.5, SSP-RK2) runs 120 steps without a non-physical state (without
// redistribution the update of a kappa = 1e-3 cell is 1000 times the stable one), mass conserved to
// round-off in the closed box, and the step is the one of the same flow without the body.
TEST(CutCell, TinyCellsAtFullCfl) {
  // nearly along y: the column of cells left of x = 0.5 has kappa = 1e-3 (j + 1/2), 5e-4 ... 3.2e-2
  const Vec3 nrm = (1.0 / std::sqrt(1.0 + 1e-6)) * Vec3{1.0, 1e-3, 0.0};
  const int n = 32;
  const double h = 1.0 / n;
  const Vec3 c{0.5, 0.0, 0.0};
  auto flow = [&](bool body) {
    SolverOptions o;
    o.walls = WallModel::cut_cell;
    o.threads = 1;
    Solver s(Grid::uniform({n, n, 1}, {{{0, 1}, {0, 1}, {0, h}}}), o,
             Boundaries::all(BoundaryKind::slip_wall));
    s.initialize([&](const Vec3& x) {
      const double sn = dot(x - c, nrm);
      return Primitive{1.0, {0, 0, 0}, sn > 0.05 && sn < 0.25 ? 20.0 : 1.0};
    });
    if (body) s.set_body(plane(c, nrm));
    return s;
  };
  Solver ref = flow(false);
  Solver s = flow(true);
  const CutCellGeometry& cut = *s.body()->cut_cells();
  EXPECT_LT(cut.min_kappa(), 1e-3);
  EXPECT_GT(cut.small_cells(), 30u);
  EXPECT_EQ(s.stable_dt(), ref.stable_dt());
  const double m0 = s.totals().mass;
  for (int step = 0; step < 120; ++step) s.step(s.stable_dt());
  EXPECT_NEAR(s.totals().mass, m0, 1e-13 * m0);
}

// Mach 2 past a sphere at the centre of a 24^3 box, 150 steps at CFL 0.5 through the bow shock's
// formation (the case where the linear redistribution's slopes must keep the states physical): the drag
// is positive and the lateral force below 1e-3 of it (the lattice is symmetric about the sphere).
TEST(CutCell, SupersonicSphere) {
  SolverOptions o;
  o.walls = WallModel::cut_cell;
  o.threads = 1;
  const Primitive inf{1.0, {2.0 * std::sqrt(1.4), 0.0, 0.0}, 1.0};
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[0][0] = BoundarySide(BoundaryKind::inflow);
  b.side[0][0].inflow = inf;
  Solver s(Grid::uniform({24, 24, 24}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o, b);
  s.initialize([&](const Vec3&) { return inf; });
  s.set_body(sphere({0.0, 0.0, 0.0}, 0.37));
  for (int n = 0; n < 150; ++n) s.step(s.stable_dt());
  const Vec3 f = s.wall_load().force;
  EXPECT_GT(f[0], 0.0);
  EXPECT_LT(std::hypot(f[1], f[2]), 1e-3 * f[0]);
}

// Steady marching (LU-SGS) with cut cells: Mach 0.3 past a cylinder (a 2-D block, one cell in z, 32 cells
// per diameter), 3000 iterations. Neither wall model converges to 1e-6 here (the inviscid wake behind
// the cylinder stays unsteady: drops of 2.0e-3 with cut cells, 1.8e-3 with the staircase); the cut
// cells march as far (drop below 1e-2) and their drag, zero for the exact inviscid flow
// (d'Alembert), is 0.39 q d against the staircase's 2.08 q d.
TEST(CutCell, SteadyMarchingPastACylinder) {
  double drag[2], drop[2];
  for (int m = 0; m < 2; ++m) {
    SolverOptions o;
    o.walls = m == 0 ? WallModel::staircase : WallModel::cut_cell;
    o.threads = 1;
    const double c = std::sqrt(1.4), u = 0.3 * c;
    const Primitive inf{1.0, {u, 0.0, 0.0}, 1.0};
    Boundaries b = Boundaries::all(BoundaryKind::far_field);
    for (auto& d : b.side)
      for (auto& sd : d) sd.inflow = inf;
    const double h = 4.0 / 64;
    Solver s(Grid::uniform({64, 64, 1}, {{{-2, 2}, {-2, 2}, {0, h}}}), o, b);
    s.initialize([&](const Vec3&) { return inf; });
    s.set_body({[](const Vec3& p) { return std::hypot(p[0] - 0.013, p[1] + 0.007) - 0.5; }, {}});
    const SteadyResult r = s.solve_steady(lusgs_ramp(50.0, 1e-6, 3000, 100));
    drop[m] = r.drop;
    drag[m] = s.current_wall_load().force[0] / (0.5 * u * u * 1.0 * h);
    std::printf("LU-SGS, %s: drop %.2e after %ld iterations, drag %.3f q d\n", m ? "cut cells" : "staircase",
                r.drop, r.iterations, drag[m]);
  }
  EXPECT_LT(drop[1], 1e-2);
  EXPECT_LT(std::fabs(drag[1]), 0.5 * std::fabs(drag[0]));
}

// The same cut-cell run on 1 and 2 threads is bitwise identical (state and wall loads).
TEST(CutCell, ThreadsGiveIdenticalResults) {
  auto run = [](int threads) {
    SolverOptions o;
    o.walls = WallModel::cut_cell;
    o.threads = threads;
    Solver s(Grid::uniform({16, 16, 16}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o,
             Boundaries::all(BoundaryKind::slip_wall));
    s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
    s.set_body(sphere({0.1, 0.05, 0.013}, 0.41));
    RigidMotion m;
    m.velocity = {0.2, 0.0, 0.1};
    m.omega = {0.0, 0.3, 0.0};
    m.center = {0.1, 0.05, 0.013};
    s.set_wall_motion(m);
    const DepositionSource src{{-0.5, -0.3, 0.2}, {0, 0, 0}};
    deposit_energy(s, uniform_energy_field(s.grid(), 3.0, 0.3, src), 5.0 / 7.0, src);
    Vec3 f{0, 0, 0};
    for (int n = 0; n < 10; ++n) {
      s.step(s.stable_dt());
      f = f + s.wall_load().force;
    }
    return std::make_pair(s.conserved().raw(), f);
  };
  const auto a = run(1), b = run(2);
  EXPECT_TRUE(a.first == b.first);
  for (int m = 0; m < 3; ++m) EXPECT_EQ(a.second[m], b.second[m]);
}

// A slab 0.3 cells thick inside a cell row, inclined to the lattice: 13 cells hold fluid on both of its
// sides; in the 4 it crosses near their middle each side holds about a third of the cell, too much to
// cover (the 9 it crosses nearer a corner or side are covered, 0.03 to 0.20 of the cell), and the
// solver refuses the body naming a cell. At 4x the resolution (slab 1.2 cells thick) none is thin.
TEST(CutCell, ThinWallsRefused) {
  const Vec3 nrm = (1.0 / std::sqrt(1.0 + 0.09)) * Vec3{1.0, 0.3, 0.0};
  const Vec3 c{0.5 + 0.013, 0.5, 0.0};
  const SolidShape slab{[=](const Vec3& p) { return std::fabs(dot(p - c, nrm)) - 0.5 * 0.3 / 16; }, {}};
  for (int n : {16, 64}) {
    const Grid g = Grid::uniform({n, n, 1}, {{{0, 1}, {0, 1}, {0, 1.0 / n}}});
    const ImmersedBoundary ib(g, slab, WallModel::cut_cell);
    if (n == 16) {
      EXPECT_GT(ib.thin_cells(), 4u);
      EXPECT_GE(ib.refused_cells(), 4u);
      EXPECT_EQ(ib.covered_cells() + ib.refused_cells(), ib.thin_cells());
      SolverOptions o;
      o.walls = WallModel::cut_cell;
      Solver s(g, o, Boundaries::all(BoundaryKind::slip_wall));
      s.initialize([](const Vec3&) { return Primitive{}; });
      try {
        s.set_body(slab);
        ADD_FAILURE() << "a thin wall was accepted";
      } catch (const std::invalid_argument& ex) {
        EXPECT_NE(std::string(ex.what()).find("thinner than the cell"), std::string::npos) << ex.what();
      }
    } else {
      EXPECT_EQ(ib.thin_cells(), 0u);
    }
  }
}

// A solid wedge: tip at `tip`, axis (into the solid) at axis_deg to x in the (x, y) plane, half-angle
// half_deg, cut off `length` behind the tip; its plane of symmetry turned about the axis by tilt_deg out
// of the (x, y) plane (0: a 2-D wedge whose edge is along z). phi = the largest of the three faces'
// plane distances: exact inside and beside the faces, a lower bound past the tip (the sub-cells' signs
// are exact).
SolidShape wedge(const Vec3& tip, double axis_deg, double half_deg, double length, double tilt_deg = 0.0) {
  const double a = axis_deg * kPi / 180.0, b = half_deg * kPi / 180.0, t = tilt_deg * kPi / 180.0;
  const Vec3 u{std::cos(a), std::sin(a), 0.0};
  const Vec3 v = std::cos(t) * Vec3{-std::sin(a), std::cos(a), 0.0} + std::sin(t) * Vec3{0.0, 0.0, 1.0};
  return {[=](const Vec3& p) {
            const Vec3 q = p - tip;
            const double xi = dot(q, u), eta = dot(q, v);
            return std::max(
                {eta * std::cos(b) - xi * std::sin(b), -eta * std::cos(b) - xi * std::sin(b), xi - length});
          },
          {}};
}
// The knife edge of the tests below: 30 deg included angle, its tip off the lattice in the unit square.
// Mass and energy totals before and after `steps` steps of a blast of energy `energy` and radius
// `radius` deposited at `at` (5/7 of it as heat) in the solver's gas.
std::pair<Totals, Totals> blast_totals(Solver& s, const Vec3& at, double energy, double radius, int steps) {
  const DepositionSource src{at, {0, 0, 0}};
  deposit_energy(s, uniform_energy_field(s.grid(), energy, radius, src), 5.0 / 7.0, src);
  const Totals t0 = s.totals();
  for (int k = 0; k < steps; ++k) s.step(s.stable_dt());
  return {t0, s.totals()};
}

SolidShape knife_edge() {
  return wedge({0.531, 0.517, 0.0}, 200.0, 15.0, 0.35);
}

// A knife edge splits the cells it crosses where it is thinner than a cell (within about
// h / (2 tan 15 deg) = 1.9 h of its tip); on the 48 x 48 block two such cells, their minor parts
// covered. The covering closes sub-faces on both sides of the cells' faces, and every cut cell's wall
// is still the closure of its faces: a gas at rest stays at rest (50 steps; measured speed 3.7e-16 and
// pressure change 4.4e-16, bound 1e-13 as for the sphere: round-off of O(1) states), and in a
// periodic box a blast beside the edge conserves mass and energy (60 steps).
TEST(CutCell, KnifeEdgeCoveredAtRestAndConservative) {
  const int n = 48;
  const Grid g = Grid::uniform({n, n, 1}, {{{0, 1}, {0, 1}, {0, 1.0 / n}}});
  SolverOptions o;
  o.walls = WallModel::cut_cell;
  o.threads = 1;
  {
    Solver s(g, o, Boundaries::all(BoundaryKind::slip_wall));
    s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
    s.set_body(knife_edge());
    ASSERT_EQ(s.body()->covered_cells(), 2u);
    EXPECT_EQ(s.body()->refused_cells(), 0u);
    EXPECT_GT(s.body()->max_covered_fraction(), 0.05);  // measured 0.161: a real part of the cell
    const Rest r = rest_after(s, 50);
    EXPECT_LT(r.max_speed, 1e-13);
    EXPECT_LT(r.max_dp, 1e-13);
  }
  {
    // weighted SRD at the default CFL 0.5 (it stopped on a negative pressure at step 19 while the
    // edge walls' facets of planar blocks were 1/h_z too large:
    // EdgeWallsOfAPlanarBlockAreThoseOfItsExtrusion)
    SolverOptions ow = o;
    ow.redistribution = Redistribution::weighted;
    Solver s(g, ow, Boundaries::all(BoundaryKind::slip_wall));
    s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
    s.set_body(knife_edge());
    const Rest r = rest_after(s, 50);
    EXPECT_LT(r.max_speed, 1e-13);
    EXPECT_LT(r.max_dp, 1e-13);
  }
  {
    Solver s(g, o, Boundaries::all(BoundaryKind::periodic));
    s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
    s.set_body(knife_edge());
    ASSERT_EQ(s.body()->covered_cells(), 2u);
    const auto [t0, t1] = blast_totals(s, {0.62, 0.47, 0.5 / n}, 0.05, 0.08, 60);
    // measured drifts 1.5e-14 (mass) and 2.6e-14 (energy) of the totals: round-off of 2304 cells'
    // sums over 60 steps with a near-vacuum blast core; the bound is the sphere's of
    // AxisymmetricConservationWithBodyImpulse
    EXPECT_NEAR(t1.mass, t0.mass, 1e-13 * t0.mass);
    EXPECT_NEAR(t1.energy, t0.energy, 1e-13 * t0.energy);
  }
}

// The edge walls (EdgeWall: a cut cell's wall split in two facets) of a planar block (one cell of
// thickness h_z) are those of the same z-invariant body in a 3-D block two cells thick, per unit volume:
// the knife edge's base corners give each one. Before, a planar block's facet areas left out h_z from
// the sub-cells' volume and came out 1/h_z = 48 times too large (8.8 h against 0.23 h at the corner
// cell (11, 14)), opposed, with a closure term making up their sum; the corner cell then amplified any
// pressure difference (CutCell.KnifeEdgeStableUnderAPerturbation). Round-off bound: the 3-D block
// samples the same sub-cell columns eight times in z.
TEST(CutCell, EdgeWallsOfAPlanarBlockAreThoseOfItsExtrusion) {
  const int n = 48;
  const double h = 1.0 / n;
  const CutCellGeometry planar(Grid::uniform({n, n, 1}, {{{0, 1}, {0, 1}, {0, h}}}), knife_edge());
  const CutCellGeometry solid(Grid::uniform({n, n, 2}, {{{0, 1}, {0, 1}, {0, 2 * h}}}), knife_edge());
  ASSERT_GT(planar.edge_walls().size(), 0u);
  ASSERT_EQ(solid.edge_walls().size(), 2 * planar.edge_walls().size());  // both z layers
  const Extent ep = Grid::uniform({n, n, 1}, {{{0, 1}, {0, 1}, {0, h}}}).extent();
  const Extent es = Grid::uniform({n, n, 2}, {{{0, 1}, {0, 1}, {0, 2 * h}}}).extent();
  for (const EdgeWall& ew : planar.edge_walls()) {
    const std::size_t c = planar.cells()[ew.cut].cell;
    const int i = int(c % ep.si()) - ep.ng, j = int((c / ep.si()) % ep.sj()) - ep.ng;
    const std::size_t c3 = es.index(i, j, 0);
    const auto it = std::find_if(solid.edge_walls().begin(), solid.edge_walls().end(),
                                 [&](const EdgeWall& w) { return solid.cells()[w.cut].cell == c3; });
    ASSERT_NE(it, solid.edge_walls().end()) << i << " " << j;
    for (int f = 0; f < 2; ++f) {
      EXPECT_LT(norm(ew.wall[f]) * h, 1.5) << "a facet longer than the cell's diagonal at " << i << " " << j;
      for (int d = 0; d < 2; ++d) {
        EXPECT_NEAR(ew.wall[f][d], it->wall[f][d], 1e-9 / h) << i << " " << j << " facet " << f;
        EXPECT_NEAR(ew.point[f][d], it->point[f][d], 1e-12) << i << " " << j << " facet " << f;
      }
    }
  }
}

// A gas at rest beside the knife edge with a pressure perturbation of 1e-8 (a short wave) stays a small
// perturbation on a 48 x 48 block at the default CFL 0.5, with every redistribution form: after 200
// steps the largest speed is 6.9e-11 with each (measured; the wave's own initial speeds are ~4e-9,
// the bound 1e-9). Before the edge walls' fix, the base corner's cell (11, 14) amplified it about 2.6
// times a step and stopped on a negative pressure at step 19 (linear), 20 (piecewise constant).
TEST(CutCell, KnifeEdgeStableUnderAPerturbation) {
  const int n = 48;
  for (Redistribution rd :
       {Redistribution::linear, Redistribution::piecewise_constant, Redistribution::weighted}) {
    SolverOptions o;
    o.walls = WallModel::cut_cell;
    o.threads = 1;
    o.redistribution = rd;
    Solver s(Grid::uniform({n, n, 1}, {{{0, 1}, {0, 1}, {0, 1.0 / n}}}), o,
             Boundaries::all(BoundaryKind::slip_wall));
    s.initialize([](const Vec3& x) {
      return Primitive{1.0, {0, 0, 0}, 1.0 + 1e-8 * std::sin(37.0 * x[0] + 91.0 * x[1])};
    });
    s.set_body(knife_edge());
    for (int step = 0; step < 200; ++step)
      ASSERT_NO_THROW(s.step(s.stable_dt())) << to_string(rd) << " step " << step;
    const Extent& e = s.grid().extent();
    double speed = 0.0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (s.body()->is_fluid(e.index(i, j, 0)))
          speed = std::max(speed, norm(s.primitive(i, j, 0).velocity));
    EXPECT_LT(speed, 1e-9) << to_string(rd);
  }
}

// A plate 0.8 cells thick between two gases at rest at different pressures (10 and 1), its faces 0.4 of
// a cell either side of a lattice face: the cells beside it are cut (kappa 0.6) and the face between
// them is closed. Each side's wall pressure must come from its own gas, so both stay at rest to
// round-off. Before, the wall pressure's least-squares stencil took in the gas behind the plate: after
// 20 steps the gas beside the plate moved at up to 0.79 of its sound speed and its pressure was 68 %
// off (measured).
TEST(CutCell, WallPressureStaysOnItsSideOfAThinPlate) {
  const int n = 16;
  const double h = 1.0 / n, xc = 8 * h;
  SolverOptions o;
  o.walls = WallModel::cut_cell;
  o.threads = 1;
  Solver s(Grid::uniform({n, n, 1}, {{{0, 1}, {0, 1}, {0, h}}}), o, Boundaries::all(BoundaryKind::slip_wall));
  auto p_of = [&](double x) { return x < xc ? 10.0 : 1.0; };
  s.initialize([&](const Vec3& x) { return Primitive{1.0, {0, 0, 0}, p_of(x[0])}; });
  s.set_body(SolidShape{[=](const Vec3& p) { return std::fabs(p[0] - xc) - 0.4 * h; },
                        [=](const Vec3& p) {
                          return Vec3{p[0] < xc ? -1.0 : 1.0, 0, 0};
                        }});
  ASSERT_EQ(s.body()->cut_cells()->cells().size(), std::size_t(2 * n));
  EXPECT_EQ(s.body()->covered_cells(), 0u);
  for (int step = 0; step < 20; ++step) s.step(s.stable_dt());
  double speed = 0.0, dp = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (s.body()->cut_cells()->kappa()[s.grid().extent().index(i, j, 0)] == 0.0) continue;
      const Primitive w = s.primitive(i, j, 0);
      const double x = (i + 0.5) * h;
      speed = std::max(speed, norm(w.velocity) / std::sqrt(1.4 * p_of(x)));
      dp = std::max(dp, std::fabs(w.p / p_of(x) - 1.0));
    }
  std::printf("thin plate at rest: max speed %.3g of the sound speed, max |dp/p| %.3g\n", speed, dp);
  EXPECT_LT(speed, 1e-12);
  EXPECT_LT(dp, 1e-12);
}

// The same knife edge in 3-D (20^3), its edge tilted 25 deg out of z: a band of 34 covered cells
// along the edge, 15 pairs of them face to face (a face between two covered cells, closed from either
// side's covered sub-cells). A gas at rest stays at rest (40 steps; measured speed 4.7e-16, pressure
// change 6.7e-16; bound 1e-13), and a blast beside the edge in the closed box conserves mass and energy:
// measured 1.07e-13 and 1.39e-13, as the same box drifts with the untilted edge, which splits no cell
// (1.05e-13, 1.33e-13: the blast's round-off); bound 5e-13 as in ConservationWithBodyImpulse.
TEST(CutCell, KnifeEdge3DWithNeighbouringCoveredCells) {
  const int n = 20;
  const Grid g = Grid::uniform({n, n, n}, {{{0, 1}, {0, 1}, {0, 1}}});
  const SolidShape edge = wedge({0.531, 0.517, 0.5}, 200.0, 15.0, 0.35, 25.0);
  SolverOptions o;
  o.walls = WallModel::cut_cell;
  o.threads = 1;
  for (bool blast : {false, true}) {
    Solver s(g, o, Boundaries::all(BoundaryKind::slip_wall));
    s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; });
    s.set_body(edge);
    const CutCellGeometry& cut = *s.body()->cut_cells();
    ASSERT_EQ(cut.covered_cells(), 34u);
    EXPECT_EQ(cut.refused_cells(), 0u);
    const Extent& e = g.extent();
    std::vector<char> covered(e.cells_with_ghosts(), 0);
    for (std::size_t c : cut.covered()) covered[c] = 1;
    int pairs = 0;
    for (std::size_t c : cut.covered())
      for (int d = 0; d < 3; ++d) pairs += covered[c + e.stride(d)];
    EXPECT_EQ(pairs, 15);
    if (!blast) {
      const Rest r = rest_after(s, 40);
      EXPECT_LT(r.max_speed, 1e-13);
      EXPECT_LT(r.max_dp, 1e-13);
      continue;
    }
    const auto [t0, t1] = blast_totals(s, {0.65, 0.45, 0.5}, 0.5, 0.12, 40);
    EXPECT_NEAR(t1.mass, t0.mass, 5e-13 * t0.mass);
    EXPECT_NEAR(t1.energy, t0.energy, 5e-13 * t0.energy);
  }
}

// The geometric error of covering vanishes like h^2 (2-D): the covered area is the sum of the covered
// cells' fractions times h^2, each fraction at most kMaxCoveredFraction, and a knife edge splits a
// bounded number of cells near its tip whatever h. The same wedge at 16, 32 and 64 cells: one covered
// cell each (measured fractions 0.0092, 0.044, 0.025), covered area below h^2 / 4 at every h.
TEST(CutCell, KnifeEdgeCoveredAreaFallsLikeHSquared) {
  double area16 = 0.0;
  for (int n : {16, 32, 64}) {
    const Grid g = Grid::uniform({n, n, 1}, {{{0, 1}, {0, 1}, {0, 1.0 / n}}});
    const CutCellGeometry cut(g, knife_edge());
    const double h = 1.0 / n, area = cut.covered_volume() / h;  // per unit depth: the block is h deep
    EXPECT_GE(cut.covered_cells(), 1u) << n;
    EXPECT_LE(cut.covered_cells(), 2u) << n;
    EXPECT_EQ(cut.refused_cells(), 0u) << n;
    EXPECT_GT(area, 0.0) << n;
    EXPECT_LT(area, 0.25 * h * h) << n;
    if (n == 16) area16 = area;
    if (n == 64) {
      EXPECT_LT(area, area16) << "the covered area at 64 cells is not below the one at 16";
    }
  }
}

// The type-200 vehicle on the pulse's axisymmetric block (core/coupling/pulse_grid.cpp; the vehicle
// of the pulse tests, at its reference size): the knife edge where the mirror meets the forebody
// (station 10 mm, r = 53 mm, included angle about 29.5 deg) splits one cell at 16, 48 and 64 cells per radius
// (docs/cfd.md, "Cut-cell walls", thin walls). Its minor part is covered (measured fractions 0.0222, 0.0159,
// 0.0928 of the cell) and set_body accepts the body with cut-cell walls (it refused it before covering). The
// fractions are fixed by the geometry's arithmetic: to 1e-6 (a different FMA contraction moves them by
// round-off only).
TEST(CutCell, Type200LipCoveredOnThePulseBlock) {
  coupling::PulseSetup s;
  const vehicle::Vehicle ref;
  vehicle::ScalingExponents ex = ref.scaling;
  ex.inertia = 4.0 / 3.0;
  s.vehicle = vehicle::scaled_vehicle(ref, 0.0325, ex);
  s.geometry = vehicle::LightcraftGeometry{}.scaled(s.vehicle.reference_radius_m / ref.reference_radius_m);
  s.mode = coupling::PulseMode::axisymmetric;
  const std::pair<int, double> cases[] = {{16, 0.022166}, {48, 0.015858}, {64, 0.092813}};
  for (const auto& [cpr, fraction] : cases) {
    s.cells_per_radius = cpr;
    const coupling::PulseEstimate p = coupling::detail::plan(s);
    SolverOptions o;
    o.walls = WallModel::cut_cell;
    o.threads = 1;
    Solver solver(coupling::detail::make_grid(p), o,
                  coupling::detail::make_boundaries(p, Primitive{1.2, {0, 0, 0}, 1e5}));
    solver.initialize([](const Vec3&) { return Primitive{1.2, {0, 0, 0}, 1e5}; });
    ASSERT_NO_THROW(solver.set_body(coupling::detail::vehicle_shape(s.geometry, true))) << cpr;
    const ImmersedBoundary& ib = *solver.body();
    EXPECT_EQ(ib.thin_cells(), 1u) << cpr;
    EXPECT_EQ(ib.covered_cells(), 1u) << cpr;
    EXPECT_EQ(ib.refused_cells(), 0u) << cpr;
    EXPECT_NEAR(ib.max_covered_fraction(), fraction, 1e-6) << cpr;
    const std::size_t c = ib.cut_cells()->covered().front();
    const Extent& e = solver.grid().extent();
    const Vec3 x = solver.grid().center(int(c % e.si()) - e.ng, int((c / e.si()) % e.sj()) - e.ng, 0);
    const vehicle::LightcraftGeometry& v = s.geometry;  // at the lip: within 2 h of the rim
    EXPECT_LT(std::hypot(v.station(x[0]) - v.mirror_rim_station_m(), x[1] - v.focal_ring_radius_m),
              2.0 * p.spacing_m)
        << cpr;
  }
  // 3-D (the symmetric half block) at 16 cells per radius: the lip is a ring across the lattice and
  // splits 56 cells, and the 3-mm shroud (0.78 h thick), off the lattice's faces in 3-D, 76: all
  // covered, the largest fraction 0.1635 (at the lip; the shroud's up to 0.090)
  s.mode = coupling::PulseMode::three_d;
  s.cells_per_radius = 16;
  const coupling::PulseEstimate p = coupling::detail::plan(s);
  const Grid g = coupling::detail::make_grid(p);
  const CutCellGeometry cut(g, coupling::detail::vehicle_shape(s.geometry, false));
  EXPECT_EQ(cut.covered_cells(), 132u);
  EXPECT_EQ(cut.refused_cells(), 0u);
  EXPECT_NEAR(cut.max_covered_fraction(), 0.163513, 1e-6);
  // lip cells: centres within 2 h of the rim (station f, radius r_f); shroud cells: centres within a
  // cell of the shroud's radii
  int lip = 0, shroud = 0;
  const Extent& e = g.extent();
  const vehicle::LightcraftGeometry& v = s.geometry;
  for (std::size_t c : cut.covered()) {
    const Vec3 x = g.center(int(c % e.si()) - e.ng, int((c / e.si()) % e.sj()) - e.ng,
                            int(c / (std::size_t(e.si()) * e.sj())) - e.ng);
    const double r = std::hypot(x[1], x[2]), h = p.spacing_m;
    if (std::hypot(v.station(x[0]) - v.mirror_rim_station_m(), r - v.focal_ring_radius_m) < 2.0 * h)
      ++lip;
    else if (r > v.shroud_inner_radius_m - h && r < v.shroud_outer_radius_m + h)
      ++shroud;
  }
  EXPECT_EQ(lip, 56);
  EXPECT_EQ(shroud, 76);
}

// Viscous flow with cut cells is refused (not supported yet).
TEST(CutCell, ViscousRefused) {
  SolverOptions o;
  o.viscous = true;
  Solver s(Grid::uniform({8, 8, 8}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o,
           Boundaries::all(BoundaryKind::slip_wall));
  s.initialize([](const Vec3&) { return Primitive{}; });
  EXPECT_THROW(s.set_body(sphere({0, 0, 0}, 0.4), WallModel::cut_cell), std::invalid_argument);
}

// Gas at Mach u0 (rho 1, p 1/gamma, c 1) running into a plane wall inclined at 30 degrees to the
// lattice: a shock reflects off the wall, behind it the gas is at rest at the exact reflection pressure
// p* (Rankine-Hugoniot: A (p* - p0)^2 = u0^2 (p* + B), Toro ch. 4) and density rho* = rho0 (p*/p0 +
// mu2)/(mu2 p*/p0 + 1), mu2 = (g-1)/(g+1); the shock leaves the wall at W = rho0 u0/(rho* - rho0).
// Measured in a ribbon along the wall normal, away from the box's corners (which the reflected waves do
// not reach by t = 0.3): the shock's displacement from W t (the mass excess over the window s in
// [0.1, 0.45] against the exact profile's, in cells), and the plateau's pressure and density errors
// relative to the jumps, between the wall and 3 cells before the shock.
struct Reflection {
  double shift_cells, plateau_p, plateau_rho;
};
Reflection reflection(WallModel walls, int n, double u0) {
  const double g = 1.4, rho0 = 1.0, p0 = 1.0 / g;
  const Vec3 nrm{std::cos(kPi / 6), std::sin(kPi / 6), 0.0}, tan{-nrm[1], nrm[0], 0.0};
  const Vec3 P{0.3 + 0.0071, 0.5 + 0.0043, 0.0};
  const double a = 2.0 / ((g + 1) * rho0), b = (g - 1) / (g + 1) * p0;
  const double ps = p0 + u0 * u0 / (2 * a) + u0 * std::sqrt(4 * a * (p0 + b) + u0 * u0) / (2 * a);
  const double mu2 = (g - 1) / (g + 1), pr = ps / p0;
  const double rhos = rho0 * (pr + mu2) / (mu2 * pr + 1);
  const double W = rho0 * u0 / (rhos - rho0), t_end = 0.3;
  const Primitive in{rho0, (-u0) * nrm, p0};
  SolverOptions o;
  o.threads = 1;
  o.walls = walls;
  Boundaries bc = Boundaries::all(BoundaryKind::inflow);
  for (auto& d : bc.side)
    for (auto& sd : d) sd.inflow = in;
  const double h = 1.0 / n;
  Solver s(Grid::uniform({n, n, 1}, {{{0, 1}, {0, 1}, {0, h}}}), o, bc);
  s.initialize([&](const Vec3&) { return in; });
  s.set_body(plane(P, nrm));
  s.advance(t_end, 100000);
  const Extent& e = s.grid().extent();
  const CutCellGeometry* cut = s.body()->cut_cells();
  double excess = 0, count = 0, pe = 0, re = 0, pw = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::size_t c = e.index(i, j, 0);
      if (!s.body()->is_fluid(c)) continue;
      const Vec3 x = s.grid().center(i, j, 0) - P;
      const double sn = dot(x, nrm);
      if (std::fabs(dot(x, tan)) > 0.1 || sn > 0.45) continue;
      const Primitive q = s.primitive(i, j, 0);
      if (sn >= 0.1) {
        excess += (q.rho - (sn < W * t_end ? rhos : rho0)) / (rhos - rho0);
        count += 1;
      }
      if (sn < W * t_end - 3 * h) {
        const double w = cut ? cut->kappa()[c] : 1.0;
        pe += w * std::fabs(q.p - ps) / (ps - p0);
        re += w * std::fabs(q.rho - rhos) / (rhos - rho0);
        pw += w;
      }
    }
  return {excess / count * 0.35 / h, pe / pw, re / pw};
}

// The reflected shock's speed and plateau with cut cells and with the staircase at 64^2: cut cells
// give the plateau pressure closer to the exact p*.
TEST(CutCell, ShockReflectionOffInclinedWall) {
  for (double u0 : {0.3, 1.0}) {
    const Reflection st = reflection(WallModel::staircase, 64, u0);
    const Reflection cc = reflection(WallModel::cut_cell, 64, u0);
    std::printf(
        "u0 = %.1f: shock shift (cells) staircase %+.3f, cut cells %+.3f; plateau |dp|/dp* %.2e / %.2e, "
        "|drho|/drho* %.2e / %.2e\n",
        u0, st.shift_cells, cc.shift_cells, st.plateau_p, cc.plateau_p, st.plateau_rho, cc.plateau_rho);
    EXPECT_LT(std::fabs(cc.shift_cells), 0.5);  // the reflected shock within half a cell of W t
    EXPECT_LT(cc.plateau_p, 0.01);              // and the plateau pressure within 1 % of the jump
    // measured: 1.25e-3 vs 2.67e-3 (u0 = 0.3), 4.4e-4 vs 8.42e-4 (u0 = 1); the shift is not better
    // (+0.05 vs +0.03, +0.07 vs +0.06 cells: a plane's staircase has the plane's mean position)
    EXPECT_LT(cc.plateau_p, st.plateau_p);
  }
}

// The supersonic vortex between two concentric arcs (Aftosmis, Gaitonde & Tavares, AIAA J. 33, 1995):
// isentropic, r_i = 1, r_o = 1.384, M_i = 2.25, rho_i = 1, p_i = 1/gamma; rho(r) = rho_i (1 + (g-1)/2
// M_i^2 (1 - (r_i/r)^2))^(1/(g-1)), p = rho^g / g, speed c_i M_i r_i / r counter-clockwise. A 2-D block
// (one cell in z) over the quadrant; the exact state is imposed below y = 0 (three rows of the block
// reset after every step: the inflow), supersonic outflow at x = 0. L1 density error of the fluid
// (kappa-weighted) after the flow has settled, and the observed order between resolutions.
double vortex_density(double r) {
  const double g = 1.4, mi = 2.25;
  return std::pow(1.0 + 0.5 * (g - 1) * mi * mi * (1.0 - 1.0 / (r * r)), 1.0 / (g - 1));
}
Primitive vortex_state(const Vec3& x) {
  const double g = 1.4, r = std::max(std::hypot(x[0], x[1]), 1e-3);
  const double rho = vortex_density(std::clamp(r, 1.0, 1.384));
  const double speed = 2.25 / r;
  return {rho, {-speed * x[1] / r, speed * x[0] / r, 0.0}, std::pow(rho, g) / g};
}
// (and in *linf, if given, the largest density error of a fluid cell)
double vortex_error(WallModel walls, int n,
                    Redistribution redistribution = Redistribution::linear_wall_bounds,
                    double* linf = nullptr) {
  if (linf) *linf = 0.0;
  const double h = 1.4 / n;
  const int below = 3;
  SolverOptions o;
  o.threads = 1;
  o.walls = walls;
  o.redistribution = redistribution;
  Solver s(Grid::uniform({n, n + below, 1}, {{{0, 1.4}, {-below * h, 1.4}, {0, h}}}), o,
           Boundaries::all(BoundaryKind::outflow));
  s.initialize(vortex_state);
  s.set_body({[](const Vec3& p) {
                const double r = std::hypot(p[0], p[1]);
                return std::min(r - 1.0, 1.384 - r);
              },
              [](const Vec3& p) {
                const double r = std::hypot(p[0], p[1]);
                const Vec3 er{p[0] / r, p[1] / r, 0.0};
                return r < 1.192 ? er : (-1.0) * er;  // the gradient of the distance
              }});
  const Extent& e = s.grid().extent();
  const Field exact = s.conserved();
  s.advance(2.5, 1000000, [&] {
    for (int j = 0; j < below; ++j)
      for (int i = 0; i < n; ++i)
        for (int v = 0; v < kNumVars; ++v) s.conserved()(v, i, j, 0) = exact(v, i, j, 0);
  });
  const CutCellGeometry* cut = s.body()->cut_cells();
  double err = 0, vol = 0;
  for (int j = below; j < n + below; ++j)
    for (int i = 0; i < n; ++i) {
      const std::size_t c = e.index(i, j, 0);
      if (!s.body()->is_fluid(c)) continue;
      const Vec3 x = s.grid().center(i, j, 0);
      const double w = cut ? cut->kappa()[c] : 1.0;
      const double d = std::fabs(s.primitive(i, j, 0).rho -
                                 vortex_density(std::clamp(std::hypot(x[0], x[1]), 1.0, 1.384)));
      err += w * d;
      vol += w;
      if (linf) *linf = std::max(*linf, d);
    }
  return err / vol;
}

TEST(CutCell, SupersonicVortexConvergesAtSecondOrder) {
  double el[3], eb[3], ec[3], es[3];
  const int ns[3] = {28, 56, 112};
  for (int r = 0; r < 3; ++r) {
    el[r] = vortex_error(WallModel::cut_cell, ns[r]);
    eb[r] = vortex_error(WallModel::cut_cell, ns[r], Redistribution::linear);
    ec[r] = vortex_error(WallModel::cut_cell, ns[r], Redistribution::piecewise_constant);
    es[r] = vortex_error(WallModel::staircase, ns[r]);
    std::printf(
        "vortex %d cells (%.1f across the gap): L1 rho cut cells %.3e (slopes limited to the stencil's range "
        "%.3e, piecewise-constant SRD %.3e), staircase %.3e\n",
        ns[r], 0.384 / (1.4 / ns[r]), el[r], eb[r], ec[r], es[r]);
  }
  auto order = [](const double* x, int r) { return std::log2(x[r] / x[r + 1]); };
  std::printf(
      "observed orders 28->56, 56->112: cut cells %.2f %.2f, stencil-bounded slopes %.2f %.2f, "
      "piecewise-constant %.2f %.2f, staircase %.2f %.2f\n",
      order(el, 0), order(el, 1), order(eb, 0), order(eb, 1), order(ec, 0), order(ec, 1), order(es, 0),
      order(es, 1));
  // measured: 2.25e-2, 6.34e-3, 2.13e-3, orders 1.83, 1.57 (slopes limited to the stencil's range:
  // 4.47e-2, 1.40e-2, 5.55e-3, orders 1.68, 1.33; piecewise-constant 1.81, 1.63; staircase 0.88,
  // 0.43). The 1.8 aimed at is reached on the coarse pair only (docs/cfd.md, "Cut-cell walls").
  EXPECT_GE(order(el, 0), 1.8);
  EXPECT_GE(order(el, 1), 1.5);
  EXPECT_GE(order(ec, 1), 1.5);
  for (int r = 0; r < 3; ++r) {
    // the slopes widened to the wall lower the error by 2.0-2.6 x at every resolution (measured 0.50,
    // 0.45, 0.38 of the stencil-bounded one's)
    EXPECT_LT(el[r], 0.6 * eb[r]) << ns[r];
    EXPECT_LT(eb[r], ec[r]) << ns[r];         // any slopes lower the error at every resolution
    EXPECT_LT(10.0 * el[r], es[r]) << ns[r];  // and the cut cells are > 10 x better than the staircase
  }
}

// The supersonic vortex above with weighted SRD (Giuliani et al. 2022): its L1 density error and
// observed orders at 28, 56, 112 cells, against the default `linear` form's on the same blocks.
TEST(CutCell, WeightedSupersonicVortexConvergesAtSecondOrder) {
  double ew[3], el[3];
  const int ns[3] = {28, 56, 112};
  for (int r = 0; r < 3; ++r) {
    ew[r] = vortex_error(WallModel::cut_cell, ns[r], Redistribution::weighted);
    el[r] = vortex_error(WallModel::cut_cell, ns[r], Redistribution::linear);
    std::printf("vortex %d cells: L1 rho weighted SRD %.3e, linear %.3e\n", ns[r], ew[r], el[r]);
  }
  auto order = [](const double* x, int r) { return std::log2(x[r] / x[r + 1]); };
  std::printf("observed orders weighted %.2f %.2f, linear %.2f %.2f\n", order(ew, 0), order(ew, 1),
              order(el, 0), order(el, 1));
  // measured: 2.97e-2, 1.04e-2, 3.05e-3, orders 1.51, 1.77 (linear 4.47e-2, 1.40e-2, 5.55e-3, orders
  // 1.68, 1.33). The margins (0.07 below each order, the error ratios' 0.66, 0.75, 0.55 under 0.8)
  // leave room for a compiler's round-off and a small change of the scheme, not for losing the gain.
  EXPECT_GE(order(ew, 0), 1.44);
  EXPECT_GE(order(ew, 1), 1.7);
  for (int r = 0; r < 3; ++r) EXPECT_LT(ew[r], 0.8 * el[r]) << ns[r];
}

}  // namespace
}  // namespace beamride::cfd

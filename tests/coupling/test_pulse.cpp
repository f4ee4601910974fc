// The coupled pulse on the lightcraft (core/coupling/pulse): on the axis the lateral loads vanish and
// ΔU is the impulse over the mass exactly; the axisymmetric and 3-D modes agree within the
// discretisation error; the inviscid pulse is self-similar, so a 10-kg vehicle scaled by Eqs. 14 and
// 22 gets the 32.5-g vehicle's ΔU and ΔΩ at the same t* (Fig. 1); the shroud's walls are found on
// both faces even where the shroud is thinner than a cell. Small grids (8 cells per radius, a few t*):
// the properties tested hold at any resolution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/immersed.hpp"
#include "core/coupling/pulse.hpp"
#include "core/coupling/pulse_grid.hpp"
#include "core/optics/ray_tracer.hpp"
#include "core/vehicle/scaling.hpp"
#include "tests/coupling/small_pulse.hpp"

namespace beamride::coupling {
namespace {

// The horizons (docs/convergence.md, "Horizons"): ΔU and ΔΩ at 1 and 2 t* of a pulse to 2 t* (a fixed
// end: end_force_fraction 1e-12 never ends it earlier) are its history's, linear between the two
// steps around each time; the last horizon, the end itself, is the final ΔU bit for bit; a pulse to
// 1.5 t* has the first horizon only.
TEST(Pulse, HorizonsAreTheHistoryAtEachTimeReached) {
  PulseSetup s = small_case();
  s.mode = PulseMode::axisymmetric;
  s.end_force_fraction = 1e-12;
  s.max_tstar = 2.0;
  const PulseResult r = run_pulse(s);
  EXPECT_EQ(r.end_reason, "time_limit");
  ASSERT_EQ(r.horizons.size(), 2u);
  EXPECT_EQ(r.horizons[0].tstar, 1.0);
  EXPECT_EQ(r.horizons[1].tstar, 2.0);
  EXPECT_EQ(r.horizons[1].dU_mps, r.dU_mps);
  EXPECT_EQ(r.horizons[1].dOmega_radps, r.dOmega_radps);
  const double t = r.tstar_s;
  std::size_t i = 0;
  while (r.history[i + 1].t_s < t) ++i;
  const PulseSample &a = r.history[i], &b = r.history[i + 1];
  ASSERT_LE(a.t_s, t);
  ASSERT_GE(b.t_s, t);
  const double w = (t - a.t_s) / (b.t_s - a.t_s);
  const double u = (1.0 - w) * a.velocity_mps.x() + w * b.velocity_mps.x();
  EXPECT_NEAR(r.horizons[0].dU_mps.x(), u, 1e-14 * std::abs(u));
  EXPECT_GT(r.horizons[0].dU_mps.x(), 0.0);
  EXPECT_NE(r.horizons[0].dU_mps.x(), r.dU_mps.x());
  s.max_tstar = 1.5;
  const PulseResult shorter = run_pulse(s);
  ASSERT_EQ(shorter.horizons.size(), 1u);
  EXPECT_EQ(shorter.horizons[0].dU_mps, r.horizons[0].dU_mps);  // the same pulse up to 1.5 t*
}

// The pre-flight count of the cut cells the solver would refuse (refused_cut_cells) builds the
// geometry of the block's cells about the vehicle only (before: the whole plane, 11 s for a study's
// twelve pulses at 128-384 cells per radius): its count is the whole block's, at resolutions where
// a wall is refused and where it is not (the type 200's 3-mm shroud is covered at every one; a 0.6-mm
// shroud is refused at 6 and 12 cells per radius), in the default and a wide box, on two lattices.
TEST(Pulse, RefusedCutCellsAboutTheVehicleAreTheWholeBlocks) {
  int with = 0, without = 0;
  for (const double shroud_m : {0.003, 0.0006})
    for (const int cpr : {4, 6, 8, 12, 24})
      for (const double lateral : {1.0, 3.0})
        for (const double shift : {0.0, 1.0 / 3.0}) {
          PulseSetup s = small_case();
          s.mode = PulseMode::axisymmetric;
          s.solver.walls = cfd::WallModel::cut_cell;
          s.cells_per_radius = cpr;
          s.margins.lateral = lateral;
          s.margins.aft += shift / cpr;  // a third of a cell along the axis
          s.geometry.shroud_outer_radius_m = s.geometry.shroud_inner_radius_m + shroud_m;
          const PulseEstimate e = estimate(s);
          const cfd::ImmersedBoundary whole(detail::make_grid(e), detail::vehicle_shape(s.geometry, true),
                                            cfd::WallModel::cut_cell);
          EXPECT_EQ(refused_cut_cells(s, e), whole.refused_cells()) << cpr << " " << lateral << " " << shift;
          ++(whole.refused_cells() > 0 ? with : without);
        }
  EXPECT_GT(with, 0) << "no resolution refuses the shroud: the comparison tests nothing refused";
  EXPECT_GT(without, 0);
}

TEST(Pulse, OnAxisNoLateralLoadAndDeltaUIsImpulseOverMass) {
  PulseSetup s = small_case();
  s.mode = PulseMode::three_d;
  s.symmetry_plane = false;
  for (bool gravity : {false, true}) {
    s.gravity = gravity;
    const PulseResult r = run_pulse(s);
    ASSERT_GT(r.impulse_Ns.x(), 0.0);
    const double fx = r.peak_force_N;
    ASSERT_FALSE(r.history.empty());
    for (const PulseSample& h : r.history) {
      EXPECT_LT(std::fabs(h.force_N.y()) + std::fabs(h.force_N.z()), 1e-9 * fx);
      EXPECT_LT(h.moment_Nm.norm(), 1e-9 * fx * s.vehicle.reference_radius_m);
    }
    const double g = gravity ? 9.80665 : 0.0;
    EXPECT_NEAR(r.dU_mps.x(), r.impulse_Ns.x() / s.vehicle.mass_kg - g * r.end_time_s, 1e-12 * r.dU_mps.x());
    EXPECT_LT(std::fabs(r.dU_mps.y()) + std::fabs(r.dU_mps.z()), 1e-9 * r.dU_mps.x());
    EXPECT_NEAR(r.deposited_J, r.absorbed_J, 1e-9 * r.absorbed_J);  // all the absorbed energy reached the gas
  }
}

// The 3-D block (the revolved profile as a staircase of cubes) and the axisymmetric one (the profile
// as a staircase of rings) compute the same pulse up to their staircases, with the same physical
// source kernel at both resolutions (one cell of the 8-cell lattice wide). Measured: the gap between
// their axial impulses over the first 3 t* is 12.8 % at 8 cells per radius and 12.1 % at 16 (with the
// per-cell source it was 30 % and 17 %: most of that gap was the source's grid dependence). The test
// holds the gap under 14 % at both and not growing with the resolution; docs/coupling.md has the
// resolution study.
TEST(Pulse, AxisymmetricAndThreeDConvergeTogether) {
  double gap[2];
  for (int level = 0; level < 2; ++level) {
    PulseSetup s = small_case();
    s.cells_per_radius = 8 << level;
    s.source_width_m = s.vehicle.reference_radius_m / 8;
    s.gravity = false;
    s.mode = PulseMode::axisymmetric;
    const double axi = run_pulse(s).impulse_Ns.x();
    s.mode = PulseMode::three_d;
    const double d3 = run_pulse(s).impulse_Ns.x();
    gap[level] = std::fabs(d3 - axi) / axi;
    std::printf("%d cells per radius: axial impulse axisymmetric %.5g, 3-D %.5g N s (gap %.3g)\n",
                s.cells_per_radius, axi, d3, gap[level]);
  }
  EXPECT_LT(gap[0], 0.14);
  EXPECT_LT(gap[1], 0.14);
  EXPECT_LE(gap[1], gap[0]);
}

// Max difference of b's ΔU and of b's ΔΩ times omega_factor from a's, at a's sample times in t*
// (linear interpolation).
std::pair<double, double> history_gap(const PulseResult& ra, const PulseResult& rb, double omega_factor = 1) {
  double du = 0, dw = 0;
  std::size_t k = 1;
  for (std::size_t n = 1; n < ra.history.size(); ++n) {
    const double tau = ra.history[n].t_s / ra.tstar_s;
    if (tau > rb.end_time_s / rb.tstar_s) break;
    while (k + 1 < rb.history.size() && rb.history[k].t_s / rb.tstar_s < tau) ++k;
    const auto &h0 = rb.history[k - 1], &h1 = rb.history[k];
    const double f = (tau - h0.t_s / rb.tstar_s) / ((h1.t_s - h0.t_s) / rb.tstar_s);
    du = std::max(
        du,
        (ra.history[n].velocity_mps - (h0.velocity_mps + f * (h1.velocity_mps - h0.velocity_mps))).norm());
    dw = std::max(dw, (ra.history[n].rates_radps -
                       omega_factor * (h0.rates_radps + f * (h1.rates_radps - h0.rates_radps)))
                          .tail<2>()
                          .norm());
  }
  return {du, dw};
}

// Inviscid flow, E ∝ m, r ∝ m^(1/3), the grid in cells per radius: the discrete problem of the 10-kg
// vehicle is the 32.5-g one scaled (lengths and times by r/r0, velocities and pressures unchanged),
// so ΔU(t/t*) agrees to round-off once gravity (g t*/ΔU ∝ k^(1/3)) is left out. With the paper's
// I ∝ m^(4/3) (Eq. 22) ΔΩ is the same for both, so the walls' rotation breaks the similarity: they move
// at ΔΩ r ∝ k^(1/3); with it the ΔU histories still agree within the paper's 1 % (Fig. 1), and the
// ΔΩ gap is reported (docs/coupling.md). With geometric similarity, I ∝ m r² ∝ m^(5/3), ΔΩ falls as
// r0/r, the walls' velocity ΔΩ r is the same, and the rotating pulses are similar again: ΔU and
// ΔΩ r/r0 agree to round-off (docs/models.md#scaling-theory).
TEST(Pulse, ScaledVehiclesAreDynamicallyEquivalent) {
  struct Case {
    bool rotation;
    double xi;
  };
  const double k_r = std::cbrt(10.0 / 0.0325);  // r/r0 of the 10-kg vehicle
  for (const Case c : {Case{false, 4.0 / 3.0}, Case{true, 4.0 / 3.0}, Case{true, 5.0 / 3.0}}) {
    PulseSetup a = small_case(0.0325), b = small_case(10.0, c.xi);
    for (PulseSetup* s : {&a, &b}) {
      s->gravity = false;
      s->placement.tilt_rad = 2.0 * M_PI / 180.0;
      s->rotation_feedback = c.rotation;
    }
    const PulseResult ra = run_pulse(a), rb = run_pulse(b);
    EXPECT_NEAR(ra.tstar_s * k_r, rb.tstar_s, 1e-12 * rb.tstar_s);
    ASSERT_GT(std::fabs(ra.dOmega_radps.z()), 1e-3);
    const bool similar = !c.rotation || c.xi > 1.5;
    const auto [du, dw] = history_gap(ra, rb, c.xi > 1.5 ? k_r : 1.0);
    const double u = ra.dU_mps.norm(), w = ra.dOmega_radps.tail<2>().norm();
    std::printf(
        "rotation feedback %d, xi %.4g: max |dU| gap %.3g of %.3g m/s, max |dOmega| gap %.3g of "
        "%.3g rad/s\n",
        c.rotation, c.xi, du, u, dw, w);
    EXPECT_LT(du, (similar ? 1e-10 : 1e-2) * u);
    if (similar) {
      EXPECT_LT(dw, 1e-10 * w);
    } else {
      EXPECT_GT(dw, 1e-3 * w);  // the paper's law with the walls turning: not similar
    }
  }
}

// Every face whose centre-to-centre segment crosses a solid (by dense sampling, independent of the
// sphere tracing of the classifier) is a wall face, on the coarse 3-D block where the 3-mm shroud is
// 0.4 cells thick; and faces that cross nothing are not walls.
TEST(Pulse, ShroudWallsFoundOnBothFaces) {
  PulseSetup s = small_case();
  s.mode = PulseMode::three_d;
  const PulseEstimate plan = detail::plan(s);
  const cfd::Grid grid = detail::make_grid(plan);
  const cfd::SolidShape shape = detail::vehicle_shape(s.geometry, false);
  const cfd::ImmersedBoundary ib(grid, shape);
  ASSERT_GT(ib.thin_wall_faces(), 0u);
  const cfd::Extent& e = grid.extent();
  std::size_t checked = 0;
  for (int d = 0; d < 3; ++d)
    for (int k = 1; k < e.nk; ++k)
      for (int j = 1; j < e.nj; ++j)
        for (int i = 1; i < e.ni; ++i) {
          int q[3] = {i, j, k};
          --q[d];
          const cfd::Vec3 a = grid.center(q[0], q[1], q[2]), b = grid.center(i, j, k);
          bool crosses = false;
          for (int t = 0; t <= 200 && !crosses; ++t) {
            const double f = t / 200.0;
            crosses = shape.distance(
                          {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])}) < 0;
          }
          const bool wall = ib.wall_flags()[e.index(i, j, k)] & (1u << d);
          const bool both_solid = !ib.is_fluid(e.index(i, j, k)) && !ib.is_fluid(e.index(q[0], q[1], q[2]));
          if (both_solid) continue;
          EXPECT_EQ(wall, crosses) << "face " << d << " at " << i << " " << j << " " << k;
          checked += crosses;
        }
  EXPECT_GT(checked, 100u);
}

// Cut-cell walls on the pulse's axisymmetric block of the type-200 vehicle (docs/cfd.md, "Cut-cell
// walls", thin walls): the block's spacing is r/N, so the 3-mm shroud's outer surface (r = 61 mm) lies on
// a face of the lattice at every N and no cell holds fluid on both of its sides, from 8 cells per radius
// (7.6 mm, 2.5 times the shroud's thickness) up. The sharp lip where the mirror meets the forebody
// (station 10 mm, r ~ 50 mm) gives one cell with fluid on both sides of it at some resolutions (16, 48,
// 64 of those below): a zero-thickness edge does that at any resolution, depending on where the lattice
// cuts it (the cut cells cover its minor part; CutCell.Type200LipCoveredOnThePulseBlock in test_cfd).
TEST(Pulse, CutCellThinCellsOfTheType200Shroud) {
  PulseSetup s = small_case();
  for (int cpr : {8, 12, 16, 20, 24, 32, 48, 64}) {
    s.cells_per_radius = cpr;
    s.mode = PulseMode::axisymmetric;
    const PulseEstimate p = detail::plan(s);
    const cfd::Grid g = detail::make_grid(p);
    const cfd::ImmersedBoundary ib(g, detail::vehicle_shape(s.geometry, true), cfd::WallModel::cut_cell);
    std::printf("%d cells per radius: %zu thin cells, %zu cut cells, min kappa %.2e\n", cpr, ib.thin_cells(),
                ib.cut_cells()->cells().size(), ib.cut_cells()->min_kappa());
    const double h = p.spacing_m;
    int in_shroud = 0, at_lip = 0;
    for (std::size_t c : ib.cut_cells()->thin()) {
      const cfd::Extent& e = g.extent();
      const cfd::Vec3 x = g.center(int(c % e.si()) - e.ng, int((c / e.si()) % e.sj()) - e.ng, 0);
      const double station = s.geometry.station(x[0]);
      std::printf("  thin cell at station %.4f m, r = %.4f m\n", station, x[1]);
      if (x[1] > s.geometry.shroud_inner_radius_m - h && x[1] < s.geometry.shroud_outer_radius_m + h)
        ++in_shroud;
      if (std::fabs(station - 0.010) < 2 * h + 1e-3) ++at_lip;
    }
    EXPECT_EQ(in_shroud, 0) << cpr;
    EXPECT_EQ(at_lip, int(ib.thin_cells())) << cpr;
    EXPECT_LE(ib.thin_cells(), 1u) << cpr;
  }
}

// Cut-cell walls (docs/coupling.md, "Cut-cell walls"): the conserved variables of a cut cell are
// densities per fluid volume kappa V. The traced beam's energy spread by the source kernel over the
// axisymmetric block and deposited: the gas receives exactly the kernels' energy, sum of
// dE_c kappa_c V_c = E to round-off (with the energy density raised by E_c / V, the cut cells would
// keep only kappa_c of theirs), none on a covered cell, and cut cells do receive energy.
TEST(Pulse, CutCellDepositGivesTheGasExactlyTheKernelsEnergy) {
  PulseSetup s = small_case();
  s.mode = PulseMode::axisymmetric;
  s.solver.walls = cfd::WallModel::cut_cell;
  for (int cpr : {8, 12}) {
    s.cells_per_radius = cpr;
    const PulseEstimate plan = detail::plan(s);
    const cfd::Primitive ambient{1.225, {0, 0, 0}, 101325.0};
    cfd::Solver solver(detail::make_grid(plan), s.solver, detail::make_boundaries(plan, ambient));
    solver.initialize([&](const cfd::Vec3&) { return ambient; });
    solver.set_body(detail::vehicle_shape(s.geometry, true));
    const cfd::CutCellGeometry* cut = solver.body()->cut_cells();
    ASSERT_NE(cut, nullptr);
    optics::TraceOptions topt;
    topt.absorption = s.vehicle.pulse.absorption;
    topt.pattern = {s.rays_rings, s.rays_azimuths};
    const optics::TraceResult trace =
        optics::trace(s.geometry, optics::BeamSpec::from_vehicle(s.vehicle), s.placement, topt);
    const double width = detail::source_width(s, plan.spacing_m);
    const KernelDeposit k = detail::energy_on_cells(solver, plan, trace, s.source, width);
    const cfd::Field before = solver.conserved();
    const double q =
        cfd::deposit_energy(solver, k.energy_J, 5.0 / 7.0, detail::focal_ring_source(s.geometry));
    EXPECT_NEAR(q, k.deposited_J, 1e-12 * k.deposited_J);
    EXPECT_NEAR(2.0 * M_PI * k.deposited_J, trace.deposited_J, 1e-12 * trace.deposited_J) << cpr;
    const cfd::Extent& e = solver.grid().extent();
    double gained = 0.0, in_cut = 0.0;
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, 0);
        const double de = solver.conserved().var(cfd::IEN)[c] - before.var(cfd::IEN)[c];
        const double kappa = cut->kappa()[c];
        if (kappa == 0.0) {
          EXPECT_EQ(k.energy_J[c], 0.0) << i << " " << j;
          EXPECT_EQ(de, 0.0) << i << " " << j;
        }
        gained += de * cut->fluid_volume(c);
        if (kappa > 0.0 && kappa < 1.0) in_cut += k.energy_J[c];
      }
    EXPECT_NEAR(gained, k.deposited_J, 1e-12 * k.deposited_J) << cpr;
    EXPECT_GT(in_cut, 1e-3 * k.deposited_J) << cpr;  // the cut cells are part of the test
  }
}

// The kernel's gas weights with cut-cell walls: each cut cell's nodes weigh its fluid volume kappa V,
// so the energy density a cut cell receives, E_c / (kappa_c V_c), is the kernel's mean over its gas
// nodes. Against the same kernel on the block without solids (E_c / V_c, the kernel's mean over the
// whole cell), every full fluid cell has the same ratio (the kernel's normalisation over the gas) and
// a cut cell differs from it only by how much the kernel varies across the cell; with the gas nodes
// weighing what they count (the staircase's weights) a cut cell's density is off by its node count's
// fluid fraction over kappa instead. One ring in the focal cavity, a kernel 8 cells wide. Measured at
// 12 cells per radius: full cells 1.1243 to 1.1301 (kappa = 1 cells with nodes inside by the signed
// distance), cut cells within 10 % of them, the node count up to 100 % off (a cut cell with no gas node).
TEST(Pulse, CutCellKernelPutsTheKernelsDensityOnTheCutCells) {
  PulseSetup s = small_case();
  s.mode = PulseMode::axisymmetric;
  s.cells_per_radius = 12;
  const PulseEstimate plan = detail::plan(s);
  const cfd::Grid grid = detail::make_grid(plan);
  const cfd::ImmersedBoundary ib(grid, detail::vehicle_shape(s.geometry, true), cfd::WallModel::cut_cell);
  const double width = 8.0 * plan.spacing_m;
  const KernelPoint p{{s.geometry.body_x(0.0),
                       0.5 * (s.geometry.focal_ring_radius_m + s.geometry.shroud_inner_radius_m), 0.0},
                      1.0};
  KernelBlock free_block;
  free_block.grid = &grid;
  const KernelDeposit free = deposit_with_kernel(free_block, {p}, width);
  KernelBlock block = free_block;
  block.fluid = ib.fluid_mask();
  block.distance = ib.shape().distance;
  const KernelDeposit counted = deposit_with_kernel(block, {p}, width);
  block.kappa = ib.cut_cells()->kappa();
  const KernelDeposit d = deposit_with_kernel(block, {p}, width);
  EXPECT_NEAR(d.deposited_J, 1.0, 1e-12);
  const cfd::Extent& e = grid.extent();
  const std::vector<double>& kappa = ib.cut_cells()->kappa();
  double full_lo = 1e300, full_hi = 0.0, cut_worst = 0.0, counted_worst = 0.0;
  int checked = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, 0);
        if (kappa[c] == 0.0 || free.energy_J[c] < 1e-3 * free.deposited_J / 64.0) continue;
        const double ratio = d.energy_J[c] / (kappa[c] * free.energy_J[c]);
        if (pass == 0 && kappa[c] == 1.0)
          full_lo = std::min(full_lo, ratio), full_hi = std::max(full_hi, ratio);
        if (pass == 1 && kappa[c] < 1.0) {
          const double full = 0.5 * (full_lo + full_hi);
          cut_worst = std::max(cut_worst, std::fabs(ratio / full - 1.0));
          counted_worst = std::max(
              counted_worst, std::fabs(counted.energy_J[c] / (kappa[c] * free.energy_J[c]) / full - 1.0));
          ++checked;
        }
      }
  std::printf(
      "full cells' ratio %.6f to %.6f; %d cut cells: largest gap %.3f (kappa weights), %.3f (node count)\n",
      full_lo, full_hi, checked, cut_worst, counted_worst);
  EXPECT_NEAR(full_hi, full_lo, 1e-2 * full_lo);  // kappa = 1 cells with nodes inside by the distance
  EXPECT_GT(checked, 10);
  EXPECT_LT(cut_worst, 0.2);
  EXPECT_GT(counted_worst, 0.5);
}

// A cut-cell pulse on the axisymmetric block: the walls take out of the gas exactly the momentum the
// body gets (dU = impulse / m - g t to round-off), all the absorbed energy reaches the gas, and the
// walls are cut cells, not wall faces. Cut-cell walls with viscous flow are refused naming walls.
TEST(Pulse, CutCellAxisymmetricPulseBalancesImpulseAndVelocity) {
  PulseSetup s = small_case();
  s.mode = PulseMode::axisymmetric;
  s.solver.walls = cfd::WallModel::cut_cell;
  const PulseResult r = run_pulse(s);
  ASSERT_GT(r.impulse_Ns.x(), 0.0);
  EXPECT_NEAR(r.dU_mps.x(), r.impulse_Ns.x() / s.vehicle.mass_kg - 9.80665 * r.end_time_s,
              1e-12 * r.dU_mps.x());
  EXPECT_NEAR(r.deposited_J, r.absorbed_J, 1e-9 * r.absorbed_J);
  EXPECT_EQ(r.wall_faces, 0u);
  EXPECT_GT(r.cut_cells, 20u);
  EXPECT_GT(r.min_kappa, 0.0);
  EXPECT_LT(r.min_kappa, 0.5);
  s.viscous = true;
  try {
    run_pulse(s);
    ADD_FAILURE() << "viscous cut-cell pulse accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("walls:", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace beamride::coupling

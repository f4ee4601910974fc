// The blast impulse by part of the surface (docs/coupling.md, "Impulse by part"): the solver's wall
// loads per part sum to its total to round-off, step by step and over a pulse (staircase and cut-cell
// walls, axisymmetric and 3-D); in a gas at rest every part's load is the ambient pressure's integral
// over that part alone. The impulse along the wall (docs/coupling.md, "The impulse along the wall"):
// the bins tile each part with its area, and a pulse's bins sum to its parts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "core/coupling/pulse.hpp"
#include "core/coupling/pulse_grid.hpp"
#include "core/coupling/wall_profile.hpp"
#include "core/vehicle/scaling.hpp"
#include "tests/coupling/small_pulse.hpp"

namespace beamride::coupling {
namespace {

using cfd::operator+;
using vehicle::SurfacePart;

double part_axial(const std::vector<cfd::ForceMoment>& l, SurfacePart p) {
  return l[std::size_t(p)].force[0];
}

// The axisymmetric block of s (one thread, walls) holding the vehicle's solids in the air at rest,
// p = 101325 Pa.
std::unique_ptr<cfd::Solver> vehicle_at_rest(const PulseSetup& s, cfd::WallModel walls) {
  const PulseEstimate plan = detail::plan(s);
  const cfd::Primitive ambient{1.225, {0, 0, 0}, 101325.0};
  cfd::SolverOptions o;
  o.threads = 1;
  o.walls = walls;
  auto solver =
      std::make_unique<cfd::Solver>(detail::make_grid(plan), o, detail::make_boundaries(plan, ambient));
  solver->initialize([&](const cfd::Vec3&) { return ambient; });
  solver->set_body(detail::vehicle_shape(s.geometry, true));
  return solver;
}

// Over a pulse (a few t* on the axisymmetric block; the first 40 steps, which take the blast onto the
// mirror and the shroud, in 3-D): the parts' impulses sum to the total to round-off in every
// component, the mirror takes most of the blast, and the base (absent on the type 200) nothing.
TEST(PulseParts, SumToTheTotalImpulse) {
  for (bool axisym : {true, false})
    for (cfd::WallModel walls : {cfd::WallModel::staircase, cfd::WallModel::cut_cell}) {
      PulseSetup s = small_case();
      s.mode = axisym ? PulseMode::axisymmetric : PulseMode::three_d;
      s.solver.walls = walls;
      if (!axisym) s.max_steps = 40;
      if (!axisym && walls == cfd::WallModel::cut_cell)
        s.cells_per_radius = 12;  // the 3-D shroud's cut cells
      const PulseResult r = run_pulse(s);
      const char* name = walls == cfd::WallModel::cut_cell ? "cut_cell" : "staircase";
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const Eigen::Vector3d& p : r.part_impulse_Ns) sum += p;
      std::printf("%s %s: impulse %.6e N s, parts:", axisym ? "axisymmetric" : "3d", name, r.impulse_Ns.x());
      for (int q = 0; q < vehicle::kSurfaceParts; ++q)
        std::printf(" %s %.4e", vehicle::to_string(SurfacePart(q)), r.part_impulse_Ns[q].x());
      std::printf("\n");
      ASSERT_GT(std::fabs(r.impulse_Ns.x()), 0.0) << name;
      double scale = 0.0;
      for (const Eigen::Vector3d& p : r.part_impulse_Ns) scale = std::max(scale, p.norm());
      for (int m = 0; m < 3; ++m)
        EXPECT_NEAR(sum[m], r.impulse_Ns[m], 1e-12 * scale) << name << " axis " << m;
      EXPECT_GT(r.part_impulse_Ns[std::size_t(SurfacePart::mirror)].x(), 0.0) << name;
      EXPECT_EQ(r.part_impulse_Ns[std::size_t(SurfacePart::base)].norm(), 0.0) << name;
    }
}

// Step by step in the solver, with moments: a blast on the block of the pulse at 12 cells per
// radius (the 3-D one with its symmetry plane), each step's parts sum to wall_load().
TEST(PulseParts, SolverPartsSumToTheWallLoadEveryStep) {
  for (bool axisym : {true, false})
    for (cfd::WallModel walls : {cfd::WallModel::staircase, cfd::WallModel::cut_cell}) {
      PulseSetup s = small_case();
      s.cells_per_radius = 12;
      s.mode = axisym ? PulseMode::axisymmetric : PulseMode::three_d;
      const PulseEstimate plan = detail::plan(s);
      const cfd::Primitive ambient{1.225, {0, 0, 0}, 101325.0};
      cfd::SolverOptions o;
      o.threads = 1;
      o.walls = walls;
      cfd::Solver solver(detail::make_grid(plan), o, detail::make_boundaries(plan, ambient));
      const cfd::Vec3 ring{s.geometry.body_x(0.0), s.geometry.focal_ring_radius_m, 0.0};
      solver.initialize([&](const cfd::Vec3& x) {
        const double d = axisym ? std::hypot(x[0] - ring[0], x[1] - ring[1])
                                : std::hypot(x[0] - ring[0], std::hypot(x[1], x[2]) - ring[1]);
        return cfd::Primitive{1.225, {0, 0, 0}, d < 0.008 ? 50.0 * 101325.0 : 101325.0};
      });
      solver.set_body(detail::vehicle_shape(s.geometry, axisym));
      EXPECT_TRUE(solver.wall_load_by_part().empty());
      solver.set_wall_parts(vehicle::kSurfaceParts, detail::wall_part_of(s.geometry, axisym));
      ASSERT_EQ(solver.wall_load_by_part().size(), std::size_t(vehicle::kSurfaceParts));
      for (int n = 0; n < 15; ++n) {
        solver.step(solver.stable_dt());
        cfd::ForceMoment sum;
        double scale = 0.0, mscale = 0.0;
        for (const cfd::ForceMoment& p : solver.wall_load_by_part()) {
          sum.force = sum.force + p.force, sum.moment = sum.moment + p.moment;
          scale = std::max(scale, cfd::norm(p.force)), mscale = std::max(mscale, cfd::norm(p.moment));
        }
        const cfd::ForceMoment& total = solver.wall_load();
        for (int m = 0; m < 3; ++m) {
          EXPECT_NEAR(sum.force[m], total.force[m], 1e-12 * scale)
              << axisym << " " << int(walls) << " step " << n;
          EXPECT_NEAR(sum.moment[m], total.moment[m], 1e-12 * mscale + 1e-300)
              << axisym << " " << int(walls) << " step " << n;
        }
      }
      EXPECT_GT(cfd::norm(solver.wall_load_by_part()[std::size_t(SurfacePart::shroud_inner)].force), 0.0);
      // a new body takes its tags away
      solver.set_body(detail::vehicle_shape(s.geometry, axisym));
      EXPECT_TRUE(solver.wall_load_by_part().empty());
      EXPECT_THROW(solver.set_wall_parts(2,
                                         [](const cfd::Vec3&) {
                                           return cfd::WallPart{0, 2};
                                         }),
                   std::invalid_argument);
      EXPECT_THROW(solver.set_wall_parts(0, [](const cfd::Vec3&) { return cfd::WallPart{}; }),
                   std::invalid_argument);
    }
}

// A gas at rest around the vehicle on the pulse's axisymmetric block (per radian): one step's load on
// each part is the ambient pressure's integral over it, axially p (r_out^2 - r_in^2)/2 over its
// projection: the mirror +p r_f^2/2 (its gas side faces aft), the cone -p r_b^2/2, the shroud's aft
// face +p (r_o^2 - r_i^2)/2 and its fore face the opposite, its inner and outer walls 0 (radial
// normals). Asserted:
//   staircase: the inner and outer walls' axial loads are exactly 0 (their faces are r-faces, whose
//     flux at rest is radial), each solid's axial loads sum to 0 to round-off (every column of solid
//     cells has a face below and one above), and the aft, fore, mirror and cone loads are the exact
//     integral within the lattice's rounding of the radii where the solid's columns end, half a cell:
//     p r h (r the part's outer radius, h the spacing).
//   cut cells: the faces and walls of every cell close exactly, so each solid's axial loads sum to 0
//     to round-off; the inner and outer walls' axial loads are 0 to round-off (their cut cells' two
//     x-faces have equal apertures, and a cell at a corner of the rectangle gives its wall's axial
//     component to the end face, the rest to the cylinder: pulse_grid.hpp, wall_part_of); the aft and
//     fore faces are the exact annulus within 10^-3 (measured 1.6e-4 at 8 cells per radius, 2e-5 at
//     16: the r-weighted apertures of the x-faces the inner radius cuts are sub-cell estimates); the
//     mirror and cone as the staircase (the lip's cut cells).
TEST(PulseParts, GasAtRestLoadsAreTheAmbientPressureOnEachPart) {
  for (cfd::WallModel walls : {cfd::WallModel::staircase, cfd::WallModel::cut_cell})
    for (int cpr : {8, 16}) {
      PulseSetup s = small_case();
      s.cells_per_radius = cpr;
      s.mode = PulseMode::axisymmetric;
      const double p = 101325.0, h = detail::plan(s).spacing_m;
      const std::unique_ptr<cfd::Solver> at_rest = vehicle_at_rest(s, walls);
      cfd::Solver& solver = *at_rest;
      solver.set_wall_parts(vehicle::kSurfaceParts, detail::wall_part_of(s.geometry, true));
      solver.step(solver.stable_dt());
      const std::vector<cfd::ForceMoment>& l = solver.wall_load_by_part();
      const vehicle::LightcraftGeometry& g = s.geometry;
      const double ri = g.shroud_inner_radius_m, ro = g.shroud_outer_radius_m, rf = g.focal_ring_radius_m,
                   rb = g.forebody_base_radius_m;
      const double ring = 0.5 * p * (ro * ro - ri * ri);
      const char* name = walls == cfd::WallModel::cut_cell ? "cut_cell" : "staircase";
      std::printf(
          "%s, %d cells per radius (per radian, N): mirror %.6g (exact %.6g), forebody %.6g (%.6g), "
          "shroud aft %.6g fore %.6g (exact +-%.6g), inner %.3g outer %.3g; p r_o h %.4g\n",
          name, cpr, part_axial(l, SurfacePart::mirror), 0.5 * p * rf * rf,
          part_axial(l, SurfacePart::forebody), -0.5 * p * rb * rb, part_axial(l, SurfacePart::shroud_aft),
          part_axial(l, SurfacePart::shroud_fore), ring, part_axial(l, SurfacePart::shroud_inner),
          part_axial(l, SurfacePart::shroud_outer), p * ro * h);
      const double shroud = part_axial(l, SurfacePart::shroud_aft) + part_axial(l, SurfacePart::shroud_fore) +
                            part_axial(l, SurfacePart::shroud_inner) +
                            part_axial(l, SurfacePart::shroud_outer);
      const double centre = part_axial(l, SurfacePart::mirror) + part_axial(l, SurfacePart::forebody) +
                            part_axial(l, SurfacePart::base);
      EXPECT_NEAR(shroud, 0.0, 1e-12 * p * ro * ro) << name << " " << cpr;
      EXPECT_NEAR(centre, 0.0, 1e-12 * p * ro * ro) << name << " " << cpr;
      EXPECT_EQ(part_axial(l, SurfacePart::base), 0.0);
      if (walls == cfd::WallModel::staircase) {
        EXPECT_EQ(part_axial(l, SurfacePart::shroud_inner), 0.0) << cpr;
        EXPECT_EQ(part_axial(l, SurfacePart::shroud_outer), 0.0) << cpr;
        EXPECT_NEAR(part_axial(l, SurfacePart::shroud_aft), ring, p * ro * h) << cpr;
        EXPECT_NEAR(part_axial(l, SurfacePart::shroud_fore), -ring, p * ro * h) << cpr;
        EXPECT_NEAR(part_axial(l, SurfacePart::mirror), 0.5 * p * rf * rf, p * rf * h) << cpr;
        EXPECT_NEAR(part_axial(l, SurfacePart::forebody), -0.5 * p * rb * rb, p * rb * h) << cpr;
      } else {
        EXPECT_NEAR(part_axial(l, SurfacePart::shroud_aft), ring, 1e-3 * ring) << cpr;
        EXPECT_NEAR(part_axial(l, SurfacePart::shroud_fore), -ring, 1e-3 * ring) << cpr;
        EXPECT_NEAR(part_axial(l, SurfacePart::shroud_inner), 0.0, 1e-12 * ring) << cpr;
        EXPECT_NEAR(part_axial(l, SurfacePart::shroud_outer), 0.0, 1e-12 * ring) << cpr;
        EXPECT_NEAR(part_axial(l, SurfacePart::mirror), 0.5 * p * rf * rf, p * rf * h) << cpr;
        EXPECT_NEAR(part_axial(l, SurfacePart::forebody), -0.5 * p * rb * rb, p * rb * h) << cpr;
      }
    }
}

// The same in 3-D (the half block behind the symmetry plane, 16 cells per radius, cut cells; whole
// vehicle by pulse_grid's whole_vehicle_load): the shroud's cylinders' axial loads are 0 to round-off
// (a cylinder along x cuts a cell's two x-faces alike), each solid's axial loads sum to 0 to
// round-off, the symmetry leaves no lateral load on any part, and the end faces take +-p pi (r_o^2 -
// r_i^2) within 5 %: at 3.8-mm cells the 3-mm ring's inner and outer edges fall in one cell in places
// (split cells, their minor part covered: solid), which widens the annulus (measured +3.5 %, printed;
// at 12 cells +7 %, and a cut cell there holds both the lip and the shroud, so the two solids' sums
// trade 0.1 N: not asserted).
TEST(PulseParts, GasAtRestLoadsOnEachPartIn3D) {
  PulseSetup s = small_case();
  s.cells_per_radius = 16;
  s.mode = PulseMode::three_d;
  const PulseEstimate plan = detail::plan(s);
  ASSERT_TRUE(plan.symmetric);
  const double p = 101325.0;
  const cfd::Primitive ambient{1.225, {0, 0, 0}, p};
  cfd::SolverOptions o;
  o.threads = 1;
  o.walls = cfd::WallModel::cut_cell;
  cfd::Solver solver(detail::make_grid(plan), o, detail::make_boundaries(plan, ambient));
  solver.initialize([&](const cfd::Vec3&) { return ambient; });
  solver.set_body(detail::vehicle_shape(s.geometry, false));
  solver.set_wall_parts(vehicle::kSurfaceParts, detail::wall_part_of(s.geometry, false));
  std::vector<cfd::ForceMoment> l;
  for (const cfd::ForceMoment& b : solver.current_wall_load_by_part())
    l.push_back(detail::whole_vehicle_load(b, plan));
  const vehicle::LightcraftGeometry& g = s.geometry;
  const double ri = g.shroud_inner_radius_m, ro = g.shroud_outer_radius_m;
  const double ring = p * M_PI * (ro * ro - ri * ri), scale = p * M_PI * ro * ro;
  std::printf(
      "3-D cut cells, 16 cells per radius (N): shroud aft %.6g fore %.6g (exact +-%.6g), inner %.3g outer "
      "%.3g, mirror %.6g forebody %.6g (exact +-%.6g)\n",
      part_axial(l, SurfacePart::shroud_aft), part_axial(l, SurfacePart::shroud_fore), ring,
      part_axial(l, SurfacePart::shroud_inner), part_axial(l, SurfacePart::shroud_outer),
      part_axial(l, SurfacePart::mirror), part_axial(l, SurfacePart::forebody),
      p * M_PI * g.focal_ring_radius_m * g.focal_ring_radius_m);
  EXPECT_NEAR(part_axial(l, SurfacePart::shroud_aft), ring, 5e-2 * ring);
  EXPECT_NEAR(part_axial(l, SurfacePart::shroud_fore), -ring, 5e-2 * ring);
  EXPECT_NEAR(part_axial(l, SurfacePart::shroud_inner), 0.0, 1e-12 * scale);
  EXPECT_NEAR(part_axial(l, SurfacePart::shroud_outer), 0.0, 1e-12 * scale);
  const double shroud = part_axial(l, SurfacePart::shroud_aft) + part_axial(l, SurfacePart::shroud_fore) +
                        part_axial(l, SurfacePart::shroud_inner) + part_axial(l, SurfacePart::shroud_outer);
  EXPECT_NEAR(shroud, 0.0, 1e-12 * scale);
  EXPECT_NEAR(part_axial(l, SurfacePart::mirror) + part_axial(l, SurfacePart::forebody), 0.0, 1e-12 * scale);
  for (const cfd::ForceMoment& b : l) EXPECT_NEAR(b.force[1], 0.0, 1e-9 * scale);
}

// The bins tile each part's coordinate range, and their areas are the part's revolved area: against
// the triangulated surface (512 azimuths, 0.1-mm edges: its chords lose (2π/512)²/6 = 2.5e-5 of the
// area) to 1e-4, and additive (the areas of 36 bins sum to the one bin's to 1e-12). wall_bin_of gives
// each bin's midpoint its bin and clamps outside the range.
TEST(WallProfile, BinsTileEachPartWithItsArea) {
  const vehicle::LightcraftGeometry g;
  vehicle::MeshResolution fine;
  fine.azimuthal_segments = 512;
  fine.max_meridional_edge_m = 1e-4;
  const vehicle::SurfaceMesh mesh = vehicle::triangulate(g, fine);
  std::vector<double> mesh_area(vehicle::kSurfaceParts, 0.0);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    mesh_area[std::size_t(mesh.parts[t])] += mesh.area(t);
  const std::vector<WallBin> one = wall_bins(g, 1);
  for (int bins : {1, 5, kMaxWallBins}) {
    const std::vector<WallBin> w = wall_bins(g, bins);
    ASSERT_EQ(w.size(), std::size_t(vehicle::kSurfaceParts * bins));
    for (int q = 0; q < vehicle::kSurfaceParts; ++q) {
      const auto part = SurfacePart(q);
      double area = 0.0;
      for (int b = 0; b < bins; ++b) {
        const WallBin& x = w[std::size_t(q * bins + b)];
        EXPECT_EQ(x.part, part);
        EXPECT_EQ(x.bin, b);
        EXPECT_LT(x.lo_m, x.hi_m + (vehicle::has_part(g, part) ? 0.0 : 1.0));
        if (b > 0) {
          EXPECT_EQ(x.lo_m, w[std::size_t(q * bins + b - 1)].hi_m);
        }
        area += x.area_m2;
        if (vehicle::has_part(g, part)) {
          EXPECT_EQ(wall_bin_of(g, part, 0.5 * (x.lo_m + x.hi_m), 0.5 * (x.lo_m + x.hi_m), bins), b)
              << vehicle::to_string(part);
        }
      }
      EXPECT_NEAR(area, one[std::size_t(q)].area_m2, 1e-12 * one[std::size_t(q)].area_m2);
      EXPECT_NEAR(area, mesh_area[std::size_t(q)], 1e-4 * mesh_area[std::size_t(q)])
          << vehicle::to_string(part);
    }
  }
  EXPECT_EQ(wall_bin_of(g, SurfacePart::mirror, -1.0, 0.0, 8), 0);
  EXPECT_EQ(wall_bin_of(g, SurfacePart::mirror, 1.0, 0.0, 8), 7);
  EXPECT_EQ(wall_bin_of(g, SurfacePart::shroud_inner, 0.0, 1.0, 8), 7);
  EXPECT_THROW(wall_bins(g, 0), std::invalid_argument);
  EXPECT_THROW(wall_bins(g, kMaxWallBins + 1), std::invalid_argument);
}

// In a gas at rest on the axisymmetric cut-cell block (16 cells per radius), each mirror bin carries
// the ambient pressure on its projected annulus, p (r_hi² - r_lo²) / 2 per radian: within a strip of
// one cell at each of its two edges (p r_f h), where a cell's wall is counted whole in the bin its
// point falls in; the bins sum to the part's load to round-off.
TEST(WallProfile, GasAtRestLoadsEachBinWithItsAnnulus) {
  PulseSetup s = small_case();
  s.cells_per_radius = 16;
  s.mode = PulseMode::axisymmetric;
  const double p = 101325.0, h = detail::plan(s).spacing_m;
  const int bins = 4;
  const std::unique_ptr<cfd::Solver> at_rest = vehicle_at_rest(s, cfd::WallModel::cut_cell);
  cfd::Solver& solver = *at_rest;
  solver.set_wall_parts(vehicle::kSurfaceParts, detail::wall_part_of(s.geometry, true));
  const std::vector<cfd::ForceMoment> parts = solver.current_wall_load_by_part();
  solver.set_wall_parts(vehicle::kSurfaceParts * bins, detail::wall_part_of(s.geometry, true, bins));
  const std::vector<cfd::ForceMoment> binned = solver.current_wall_load_by_part();
  const std::vector<WallBin> w = wall_bins(s.geometry, bins);
  const double rf = s.geometry.focal_ring_radius_m;
  for (int q = 0; q < vehicle::kSurfaceParts; ++q) {
    double sum = 0.0;
    for (int b = 0; b < bins; ++b) sum += binned[std::size_t(q * bins + b)].force[0];
    EXPECT_NEAR(sum, parts[std::size_t(q)].force[0], 1e-12 * p * rf * rf)
        << vehicle::to_string(SurfacePart(q));
  }
  for (int b = 0; b < bins; ++b) {
    const WallBin& x = w[std::size_t(int(SurfacePart::mirror) * bins + b)];
    const double exact = 0.5 * p * (x.hi_m * x.hi_m - x.lo_m * x.lo_m),
                 load = binned[std::size_t(b)].force[0];
    std::printf("mirror bin %d, r %.4f-%.4f m: %.6g N per radian (annulus %.6g), p r_f h %.3g\n", b, x.lo_m,
                x.hi_m, load, exact, p * rf * h);
    EXPECT_NEAR(load, exact, p * rf * h) << b;
  }
}

// Over a pulse (axisymmetric, cut cells, 8 cells per radius): with wall_bins each part's bins sum to its
// impulse to round-off, and the bins change nothing else (the velocity, bit for bit).
TEST(WallProfile, PulseBinsSumToTheParts) {
  PulseSetup s = small_case();
  s.mode = PulseMode::axisymmetric;
  s.solver.walls = cfd::WallModel::cut_cell;
  const PulseResult plain = run_pulse(s);
  EXPECT_TRUE(plain.wall_impulse_Ns.empty());
  const int bins = 6;
  s.wall_bins = bins;
  const PulseResult r = run_pulse(s);
  ASSERT_EQ(r.wall_impulse_Ns.size(), std::size_t(vehicle::kSurfaceParts * bins));
  EXPECT_EQ(r.dU_mps, plain.dU_mps);
  EXPECT_EQ(r.impulse_Ns, plain.impulse_Ns);
  const double scale = r.impulse_Ns.norm();
  for (int q = 0; q < vehicle::kSurfaceParts; ++q) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int b = 0; b < bins; ++b) sum += r.wall_impulse_Ns[std::size_t(q * bins + b)];
    for (int m = 0; m < 3; ++m) {
      EXPECT_NEAR(sum[m], r.part_impulse_Ns[std::size_t(q)][m], 1e-12 * scale) << q << " " << m;
      EXPECT_NEAR(r.part_impulse_Ns[std::size_t(q)][m], plain.part_impulse_Ns[std::size_t(q)][m],
                  1e-12 * scale);
    }
  }
  // the mirror's bins are not all alike: the blast pushes its outer part, nearest the focal ring, most
  const auto bin = [&](int b) {
    return r.wall_impulse_Ns[std::size_t(int(SurfacePart::mirror) * bins + b)].x();
  };
  EXPECT_GT(bin(bins - 1), bin(0));
  s.wall_bins = kMaxWallBins + 1;
  EXPECT_THROW(run_pulse(s), std::invalid_argument);
}

}  // namespace
}  // namespace beamride::coupling

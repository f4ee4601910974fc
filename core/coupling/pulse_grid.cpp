#include "core/coupling/pulse_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "core/cfd/energy_deposition.hpp"
#include "core/optics/deposition.hpp"

namespace beamride::coupling::detail {

using cfd::operator-;

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Flow-block memory per cell including ghosts: three 5-variable fields (120 B), shock flags and sound
// speed (9 B), fluid mask and wall flags (9 B), the signed distance while classifying and the energy
// field while depositing (16 B); measured totals are reported by the run (docs/coupling.md).
constexpr double kBytesPerCell = 160.0;
}  // namespace

bool on_axis(const optics::BeamPlacement& p) {
  return p.offset_y_m == 0.0 && p.offset_z_m == 0.0 && p.tilt_rad == 0.0;
}

PulseEstimate plan(const PulseSetup& s) {
  const bool axis = on_axis(s.placement);
  if (s.mode == PulseMode::axisymmetric && !axis)
    throw std::invalid_argument("mode: axisymmetric needs an on-axis beam (offsets and tilt 0)");
  const PulseMode mode =
      s.mode == PulseMode::automatic ? (axis ? PulseMode::axisymmetric : PulseMode::three_d) : s.mode;
  const vehicle::LightcraftGeometry& g = s.geometry;
  const double r = s.vehicle.reference_radius_m;
  // Walls spinning about the axis break the z -> -z symmetry (the mirror image of a spin is the
  // opposite spin): a viscous 3-D pulse of a spinning vehicle takes the whole box.
  const bool spinning_walls = s.viscous && s.vehicle.spin_rpm != 0.0;
  return block_layout(
      mode,
      mode == PulseMode::three_d && s.symmetry_plane && s.placement.offset_z_m == 0.0 && !spinning_walls,
      g.body_x(g.spike_tip_station_m()) - s.margins.aft * r, g.body_x(g.nose_station_m) + s.margins.fore * r,
      g.shroud_outer_radius_m + s.margins.lateral * r, r / s.cells_per_radius);
}

PulseEstimate block_layout(PulseMode mode, bool symmetric, double x_lo, double x_hi, double half_width,
                           double h) {
  PulseEstimate p;
  p.mode = mode;
  p.spacing_m = h;
  const int nx = int(std::ceil((x_hi - x_lo) / h));
  const int half = int(std::ceil(half_width / h));
  p.box[0] = {x_lo, x_lo + nx * h};
  if (p.mode == PulseMode::axisymmetric) {
    p.cells = {nx, half, 1};
    p.box[1] = {0.0, half * h};
    p.box[2] = {-0.5, 0.5};  // one radian
  } else {
    p.symmetric = symmetric;
    p.cells = {nx, 2 * half, p.symmetric ? half : 2 * half};
    p.box[1] = {-half * h, half * h};
    p.box[2] = {p.symmetric ? 0.0 : -half * h, half * h};
  }
  p.cell_count = std::size_t(p.cells[0]) * p.cells[1] * p.cells[2];
  const cfd::Extent e{p.cells[0], p.cells[1], p.cells[2], 2};
  p.memory_bytes = kBytesPerCell * double(e.cells_with_ghosts());
  return p;
}

void check_memory(const PulseEstimate& p, double max_bytes) {
  if (p.memory_bytes <= max_bytes) return;
  std::ostringstream os;
  os << "resolution: the flow block of " << p.cells[0] << " x " << p.cells[1] << " x " << p.cells[2]
     << " cells needs about " << p.memory_bytes / 1e9 << " GB, over the limit of " << max_bytes / 1e9
     << " GB";
  throw std::invalid_argument(os.str());
}

cfd::Grid make_grid(const PulseEstimate& p) {
  if (p.mode == PulseMode::axisymmetric)
    return cfd::Grid::axisymmetric(p.cells[0], p.cells[1], p.box[0], p.box[1]);
  return cfd::Grid::uniform(p.cells, p.box);
}

cfd::Boundaries make_boundaries(const PulseEstimate& p, const cfd::Primitive& ambient) {
  cfd::Boundaries b = cfd::Boundaries::all(cfd::BoundaryKind::far_field);
  for (auto& d : b.side)
    for (auto& s : d) s.inflow = ambient;
  if (p.mode == PulseMode::axisymmetric) b.side[1][0].kind = cfd::BoundaryKind::axis;
  if (p.symmetric) b.side[2][0].kind = cfd::BoundaryKind::symmetry;
  return b;
}

cfd::SolidShape vehicle_shape(const vehicle::LightcraftGeometry& g, bool axisymmetric) {
  if (axisymmetric)  // the meridional half-plane: y is the radius
    return {[g](const cfd::Vec3& p) { return vehicle::profile_signed_distance(g, p[1], g.station(p[0])); },
            {}};
  return {[g](const cfd::Vec3& p) { return vehicle::signed_distance(g, Eigen::Vector3d(p[0], p[1], p[2])); },
          {}};
}

cfd::DepositionSource focal_ring_source(const vehicle::LightcraftGeometry& g) {
  return {{g.body_x(0.0), 0.0, 0.0}, {1.0, 0.0, 0.0}, g.focal_ring_radius_m};
}

namespace {

// rays, 3-D: the focal grid's cells split into sub-cells, each on the flow cell holding its centre
std::vector<double> rays_on_box(const cfd::Grid& grid, const PulseEstimate& p, const optics::TraceResult& t) {
  const cfd::Extent& e = grid.extent();
  const Eigen::Vector3d origin(p.box[0][0], p.box[1][0], p.box[2][0]);
  const optics::CartesianEnergy c =
      optics::resample_to_cartesian(t.deposition, origin, p.spacing_m, p.cells, 2);
  std::vector<double> f(e.cells_with_ghosts(), 0.0);
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) f[e.index(i, j, k)] = c.energy_J[(std::size_t(k) * e.nj + j) * e.ni + i];
  return f;
}

// rays, axisymmetric: the focal grid summed over azimuth, its (r, x) cells split into sub-cells
// weighted by their volume (∝ r), per radian
std::vector<double> rays_on_meridian(const cfd::Grid& grid, const PulseEstimate& p,
                                     const optics::TraceResult& t) {
  const cfd::Extent& e = grid.extent();
  const optics::DepositionGrid& d = t.deposition;
  std::vector<double> f(e.cells_with_ghosts(), 0.0);
  constexpr int sub = 4;
  const double h = p.spacing_m;
  for (int ix = 0; ix < d.nx; ++ix)
    for (int ir = 0; ir < d.nr; ++ir) {
      double energy = 0.0;
      for (int iphi = 0; iphi < d.nphi; ++iphi) energy += d.energy_J[d.index(ir, iphi, ix)];
      if (energy == 0.0) continue;
      const double r0 = d.r_min_m + ir * d.dr(), x0 = d.x_min_m + ix * d.dx();
      double wsum = 0.0;
      for (int a = 0; a < sub; ++a) wsum += r0 + (a + 0.5) * d.dr() / sub;
      for (int a = 0; a < sub; ++a)
        for (int b = 0; b < sub; ++b) {
          const double r = r0 + (a + 0.5) * d.dr() / sub, x = x0 + (b + 0.5) * d.dx() / sub;
          const int i = int(std::floor((x - p.box[0][0]) / h)), j = int(std::floor((r - p.box[1][0]) / h));
          if (i < 0 || i >= e.ni || j < 0 || j >= e.nj)
            continue;  // outside the block: lost (none in practice)
          f[e.index(i, j, 0)] += energy / kTwoPi * (r / wsum) / sub;
        }
    }
  return f;
}

// max_point: each azimuth bin's energy at its densest cell, spread evenly over the flow cells within
// 1.5 cells of it. With the symmetry plane, the cells a source would have below z = 0 are counted
// (they belong to its mirror image), so that the half block holds exactly half the energy.
std::vector<double> points_on_cells(const cfd::Grid& grid, const PulseEstimate& p,
                                    const optics::TraceResult& t) {
  const cfd::Extent& e = grid.extent();
  std::vector<double> f(e.cells_with_ghosts(), 0.0);
  const double radius = 1.5 * p.spacing_m;
  const bool axisym = p.mode == PulseMode::axisymmetric;
  std::vector<optics::SourcePoint> sources = t.ring_sources;
  if (axisym) {  // one point in the meridian plane: the energy-weighted mean of the bins' points
    optics::SourcePoint m;
    double wx = 0, wr = 0;
    for (const auto& s : sources) {
      m.energy_J += s.energy_J;
      wx += s.energy_J * s.position.x();
      wr += s.energy_J * std::hypot(s.position.y(), s.position.z());
    }
    if (!(m.energy_J > 0.0)) return f;
    m.position = {wx / m.energy_J, wr / m.energy_J, 0.0};
    m.energy_J /= kTwoPi;
    sources = {m};
  }
  for (const auto& s : sources) {
    const cfd::Vec3 c{s.position.x(), s.position.y(), s.position.z()};
    const cfd::Vec3 mirror{c[0], c[1], -c[2]};
    std::vector<std::pair<std::size_t, double>> cells;  // cell, volume
    double weight = 0.0, outside = 0.0;
    for (int k = 0; k < e.nk; ++k)
      for (int j = 0; j < e.nj; ++j)
        for (int i = 0; i < e.ni; ++i) {
          const cfd::Vec3 x = grid.center(i, j, k);
          const double v = grid.volume(i, j, k);
          if (cfd::norm(x - c) < radius) cells.push_back({e.index(i, j, k), v}), weight += v;
          if (p.symmetric && cfd::norm(x - mirror) < radius) outside += v;
        }
    if (cells.empty()) continue;  // a point outside the half block: its mirror image deposits it
    for (const auto& [cell, v] : cells) f[cell] += s.energy_J * v / (weight + outside);
  }
  return f;
}

}  // namespace

std::vector<double> energy_on_cells(const cfd::Grid& grid, const PulseEstimate& p,
                                    const optics::TraceResult& t, SourceModel source) {
  if (source == SourceModel::max_point) return points_on_cells(grid, p, t);
  return p.mode == PulseMode::axisymmetric ? rays_on_meridian(grid, p, t) : rays_on_box(grid, p, t);
}

double move_energy_off_solids(const cfd::Solver& solver, const cfd::SolidShape& shape,
                              std::vector<double>& energy) {
  const cfd::Grid& g = solver.grid();
  const cfd::Extent& e = g.extent();
  const cfd::ImmersedBoundary& body = *solver.body();
  double moved = 0.0;
  const int reach[3] = {e.ni > 1 ? 2 : 0, e.nj > 1 ? 2 : 0, e.nk > 1 ? 2 : 0};
  std::vector<std::pair<std::size_t, double>> targets;
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (energy[c] == 0.0 || body.is_fluid(c)) continue;
        // the fluid cells within two cells, weighted by their clearance from the walls over their
        // squared distance: a rule that mirror-image cells apply alike (no tie broken by loop order)
        targets.clear();
        double wsum = 0.0;
        for (int dk = -reach[2]; dk <= reach[2]; ++dk)
          for (int dj = -reach[1]; dj <= reach[1]; ++dj)
            for (int di = -reach[0]; di <= reach[0]; ++di) {
              const int a = i + di, b = j + dj, q = k + dk;
              if (a < 0 || a >= e.ni || b < 0 || b >= e.nj || q < 0 || q >= e.nk) continue;
              const std::size_t n = e.index(a, b, q);
              if (!body.is_fluid(n)) continue;
              const double w = std::max(shape.distance(g.center(a, b, q)), 1e-3 * g.spacing(0)) /
                               double(di * di + dj * dj + dk * dk);
              targets.push_back({n, w});
              wsum += w;
            }
        if (targets.empty())
          throw std::invalid_argument(
              "the deposited energy lies in the solid, with no fluid cell within two cells");
        for (const auto& [n, w] : targets) energy[n] += energy[c] * w / wsum;
        moved += energy[c];
        energy[c] = 0.0;
      }
  return moved;
}

double block_share(const PulseEstimate& p) {
  return p.mode == PulseMode::axisymmetric ? kTwoPi : p.symmetric ? 2.0 : 1.0;
}

cfd::ForceMoment whole_vehicle_load(const cfd::ForceMoment& l, const PulseEstimate& p) {
  cfd::ForceMoment w;
  const double share = block_share(p);
  if (p.mode == PulseMode::axisymmetric) {
    w.force = {share * l.force[0], 0.0, 0.0};
    w.moment = {share * l.moment[0], 0.0, 0.0};  // the axial torque of the swirl's wall stress (viscous)
  } else if (p.symmetric) {
    w.force = {share * l.force[0], share * l.force[1], 0.0};
    w.moment = {0.0, 0.0, share * l.moment[2]};
  } else {
    w = l;
  }
  return w;
}

}  // namespace beamride::coupling::detail

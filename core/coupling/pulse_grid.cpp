#include "core/coupling/pulse_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "core/cfd/energy_deposition.hpp"
#include "core/coupling/wall_profile.hpp"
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
  if (p.mode == PulseMode::axisymmetric) {
    b.side[1][0].kind = cfd::BoundaryKind::axis;
    // the (x, r) plane's inactive z: no flux or wall stencil reads its ghost layers, so they take the
    // cheapest condition (the far field's characteristic state cost the forest's many small patches and
    // cut-cell windows 60 % of a pulse's time, filled each stage over their whole z planes)
    b.side[2][0].kind = b.side[2][1].kind = cfd::BoundaryKind::outflow;
  }
  if (p.symmetric) b.side[2][0].kind = cfd::BoundaryKind::symmetry;
  return b;
}

cfd::SolidShape vehicle_shape(const vehicle::LightcraftGeometry& g, bool axisymmetric) {
  // The normals are the distance's exact gradient (vehicle::profile_distance_gradient), one evaluation
  // where central differences take six: they were 45 % of building a 3-D forest's cut-cell windows.
  // On the centre body's surface itself, where the distance has no gradient, central differences
  // over a step far below any cell.
  auto distance = [g, axisymmetric](const cfd::Vec3& p) {
    return axisymmetric ? vehicle::profile_signed_distance(g, p[1], g.station(p[0]))
                        : vehicle::signed_distance(g, Eigen::Vector3d(p[0], p[1], p[2]));
  };
  auto normal = [g, axisymmetric, distance](const cfd::Vec3& p) {
    const double r = axisymmetric ? p[1] : std::hypot(p[1], p[2]);
    const Eigen::Vector2d d = vehicle::profile_distance_gradient(g, r, g.station(p[0]));
    if (std::isfinite(d.x()) && std::isfinite(d.y())) {
      if (axisymmetric) return cfd::Vec3{d.y(), d.x(), 0.0};
      if (r > 0.0) return cfd::Vec3{d.y(), d.x() * p[1] / r, d.x() * p[2] / r};
      return cfd::Vec3{d.y() < 0.0 ? -1.0 : 1.0, 0.0, 0.0};  // on the axis: along it
    }
    return cfd::central_difference_normal(distance, p, 1e-9 * g.shroud_outer_radius_m);
  };
  return {distance, normal};
}

std::function<cfd::WallPart(const cfd::Vec3&)> wall_part_of(const vehicle::LightcraftGeometry& g,
                                                            bool axisymmetric, int bins) {
  using vehicle::part_bit;
  using vehicle::SurfacePart;
  return [g, axisymmetric, bins](const cfd::Vec3& x) {
    const double r = axisymmetric ? x[1] : std::hypot(x[1], x[2]), s = g.station(x[0]);
    const auto index = [&](SurfacePart p) {
      return bins == 1 ? int(p) : int(p) * bins + wall_bin_of(g, p, r, s, bins);
    };
    const SurfacePart p = vehicle::nearest_part(g, r, s);
    if (p < SurfacePart::shroud_inner) return cfd::WallPart{index(p), index(p)};
    const auto ends = part_bit(SurfacePart::shroud_aft) | part_bit(SurfacePart::shroud_fore);
    const auto sides = part_bit(SurfacePart::shroud_inner) | part_bit(SurfacePart::shroud_outer);
    return cfd::WallPart{index(vehicle::nearest_part(g, r, s, ends)),
                         index(vehicle::nearest_part(g, r, s, sides))};
  };
}

cfd::DepositionSource focal_ring_source(const vehicle::LightcraftGeometry& g) {
  return {{g.body_x(0.0), 0.0, 0.0}, {1.0, 0.0, 0.0}, g.focal_ring_radius_m};
}

namespace {
constexpr double kSubPointsPerSigma = 4.0;  // azimuthal sub-points of a focal cell, per kernel σ of arc
}  // namespace

double source_width(const PulseSetup& s, double spacing_m) {
  if (s.source_width_m > 0.0) return s.source_width_m;
  return std::max(s.geometry.shroud_inner_radius_m - s.geometry.focal_ring_radius_m, spacing_m);
}

std::vector<KernelPoint> source_points(const PulseEstimate& p, const optics::TraceResult& t,
                                       SourceModel source, double width_m) {
  std::vector<KernelPoint> points;
  const bool axisym = p.mode == PulseMode::axisymmetric;
  if (source == SourceModel::max_point) {
    if (!axisym) {  // one point per azimuth bin: the bin's densest cell with the bin's energy
      for (const auto& s : t.ring_sources)
        points.push_back({{s.position.x(), s.position.y(), s.position.z()}, s.energy_J});
      return points;
    }
    // one ring in the meridian plane: the energy-weighted mean of the bins' points, per radian
    double e = 0, wx = 0, wr = 0;
    for (const auto& s : t.ring_sources) {
      e += s.energy_J;
      wx += s.energy_J * s.position.x();
      wr += s.energy_J * std::hypot(s.position.y(), s.position.z());
    }
    if (e > 0.0) points.push_back({{wx / e, wr / e, 0.0}, e / kTwoPi});
    return points;
  }
  // rays: each focal cell's energy at its centroid (the cell's volume centroid radius); in 3-D split
  // into equal sub-points along its arc, at most a quarter of the kernel's σ apart
  const optics::DepositionGrid& d = t.deposition;
  const double sigma = kernel_sigma(width_m);
  for (int ix = 0; ix < d.nx; ++ix)
    for (int ir = 0; ir < d.nr; ++ir) {
      const double r0 = d.r_min_m + ir * d.dr(), r1 = r0 + d.dr();
      const double rc = 2.0 / 3.0 * (r1 * r1 * r1 - r0 * r0 * r0) / (r1 * r1 - r0 * r0);
      const double x = d.x_min_m + (ix + 0.5) * d.dx();
      if (axisym) {
        double energy = 0.0;
        for (int iphi = 0; iphi < d.nphi; ++iphi) energy += d.energy_J[d.index(ir, iphi, ix)];
        if (energy > 0.0) points.push_back({{x, rc, 0.0}, energy / kTwoPi});
        continue;
      }
      const int m = std::max(1, int(std::ceil(kSubPointsPerSigma * rc * d.dphi() / sigma)));
      for (int iphi = 0; iphi < d.nphi; ++iphi) {
        const double energy = d.energy_J[d.index(ir, iphi, ix)];
        if (energy == 0.0) continue;
        for (int b = 0; b < m; ++b) {
          const double phi = (iphi + (b + 0.5) / m) * d.dphi();
          points.push_back({{x, rc * std::cos(phi), rc * std::sin(phi)}, energy / m});
        }
      }
    }
  return points;
}

KernelDeposit energy_on_cells(const cfd::Solver& solver, const PulseEstimate& p, const optics::TraceResult& t,
                              SourceModel source, double width_m) {
  KernelBlock block;
  block.grid = &solver.grid();
  if (solver.body()) {
    block.fluid = solver.body()->fluid_mask();
    block.distance = solver.body()->shape().distance;
    if (const cfd::CutCellGeometry* cut = solver.body()->cut_cells()) block.kappa = cut->kappa();
  }
  block.mirror_z = p.symmetric;
  return deposit_with_kernel(block, source_points(p, t, source, width_m), width_m);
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

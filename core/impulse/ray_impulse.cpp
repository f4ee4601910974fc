#include "core/impulse/ray_impulse.hpp"

#include <cmath>
#include <exception>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/impulse/map_builder.hpp"
#include "core/optics/intersect.hpp"

namespace beamride::impulse {

namespace {

std::vector<double> evenly_spaced(double lo, double hi, std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
  v.back() = hi;
  return v;
}

}  // namespace

RayImpulseModel::RayImpulseModel(const vehicle::Vehicle& v, const vehicle::LightcraftGeometry& g,
                                 RayImpulseOptions options)
    : vehicle_(v), geometry_(g), options_(std::move(options)), beam_(optics::BeamSpec::from_vehicle(v)) {
  geometry_.validate();
  if (!(v.mass_kg > 0) || !(v.inertia_kgm2[1] > 0) || !(v.inertia_kgm2[2] > 0))
    throw std::invalid_argument("ray-impulse: vehicle mass and transverse inertias must be > 0");
  if (!(v.pulse.impulse_coupling_Ns_per_J > 0))
    throw std::invalid_argument("ray-impulse: impulse coupling k_b must be > 0");
  if (!(options_.distance_exponent >= 0 && options_.distance_exponent <= 3))
    throw std::invalid_argument("ray-impulse: distance_exponent must lie in [0, 3]");
  options_.trace.absorption = v.pulse.absorption;
  options_.trace.record_paths = false;
  if (options_.surface_azimuths < 4 || !(options_.surface_edge_per_radius > 0))
    throw std::invalid_argument("ray-impulse: surface panels need >= 4 azimuths and an edge fraction > 0");
  const vehicle::MeshResolution surface{options_.surface_azimuths,
                                        options_.surface_edge_per_radius * geometry_.shroud_outer_radius_m};
  mesh_ = vehicle::triangulate(geometry_, surface);
  centroid_.reserve(mesh_.triangles.size());
  area_normal_.reserve(mesh_.triangles.size());
  for (std::size_t t = 0; t < mesh_.triangles.size(); ++t) {
    centroid_.push_back(mesh_.centroid(t));
    area_normal_.push_back(mesh_.area_normal(t));
  }
  // A facet centroid sits inside a convex wall by up to the facet's sagitta; a blocking hit closer
  // than this to the target is the target's own wall.
  const double az = std::numbers::pi / surface.azimuthal_segments;
  visibility_slack_m_ =
      geometry_.shroud_outer_radius_m * (1.0 - std::cos(az)) +
      surface.max_meridional_edge_m * surface.max_meridional_edge_m / (8.0 * geometry_.focal_length_m) +
      1e-9 * geometry_.shroud_outer_radius_m;

  const BlastImpulse on_axis = uncalibrated(optics::trace(geometry_, beam_, {}, options_.trace));
  if (!(on_axis.impulse_Ns.x() > 0))
    throw std::invalid_argument("ray-impulse: the on-axis beam gives no axial impulse; cannot calibrate");
  calibration_ = v.pulse.impulse_coupling_Ns_per_J * v.pulse.energy_J / on_axis.impulse_Ns.x();  // Eq. 30
}

BlastImpulse RayImpulseModel::uncalibrated(const optics::TraceResult& tr) const {
  BlastImpulse out;
  const double n = options_.distance_exponent;
  for (const optics::SourcePoint& s : tr.ring_sources) {
    for (std::size_t k = 0; k < centroid_.size(); ++k) {
      const Eigen::Vector3d v = s.position - centroid_[k];  // panel -> source
      const double R = v.norm();
      const double facing = v.dot(area_normal_[k]);  // R A cos θ
      if (!(facing > 0) || R <= 0) continue;
      const Eigen::Vector3d dir = -v / R;  // source -> panel
      if (optics::first_hit(geometry_, s.position, dir, 1e-9 * geometry_.shroud_outer_radius_m,
                            R - visibility_slack_m_))
        continue;
      // i A cos θ-weighted: E R^{-n} cos θ, times the vector area.
      const double weight = s.energy_J * std::pow(R, -n) * facing / (R * area_normal_[k].norm());
      const Eigen::Vector3d dJ = -weight * area_normal_[k];
      out.impulse_Ns += dJ;
      out.angular_impulse_Nms += centroid_[k].cross(dJ);
    }
  }
  return out;
}

BlastImpulse RayImpulseModel::impulse(const optics::TraceResult& tr) const {
  BlastImpulse b = uncalibrated(tr);
  b.impulse_Ns *= calibration_;
  b.angular_impulse_Nms *= calibration_;
  return b;
}

BlastImpulse RayImpulseModel::impulse(const optics::BeamPlacement& p) const {
  return impulse(optics::trace(geometry_, beam_, p, options_.trace));
}

Increment RayImpulseModel::increment(double y_m, double z_m, double tilt_rad) const {
  const BlastImpulse b = impulse(optics::BeamPlacement{y_m, z_m, tilt_rad});
  Increment inc;
  for (int i = 0; i < 3; ++i) inc.dU_mps[i] = b.impulse_Ns[i] / vehicle_.mass_kg;
  inc.dOmega_radps = {0.0, b.angular_impulse_Nms.y() / vehicle_.inertia_kgm2[1],
                      b.angular_impulse_Nms.z() / vehicle_.inertia_kgm2[2]};
  return inc;
}

Axes ray_impulse_axes(const vehicle::Vehicle& v, const vehicle::LightcraftGeometry& g) {
  const double reach = v.beam.radius_m + g.focal_ring_radius_m - 0.005;
  Axes a;
  a.y_m = evenly_spaced(-reach, reach, 25);
  a.z_m = a.y_m;
  a.tilt_rad = evenly_spaced(0.0, 10.0 * std::numbers::pi / 180.0, 6);
  return a;
}

DataMap build_ray_impulse_map(const vehicle::Vehicle& v, const vehicle::LightcraftGeometry& g,
                              const Axes& axes, const RayImpulseOptions& options) {
  const RayImpulseModel model(v, g, options);
  DataMap m = blank_map(v, axes, "ray-impulse", Outside::beam_lost);
  const long nodes = static_cast<long>(m.values.size());
  const std::size_t nz = m.nz(), nt = m.nt();
  // An exception must not leave the parallel region: the first one is kept and rethrown.
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic)
  for (long idx = 0; idx < nodes; ++idx) {
    const std::size_t it = static_cast<std::size_t>(idx) % nt;
    const std::size_t iz = (static_cast<std::size_t>(idx) / nt) % nz;
    const std::size_t iy = static_cast<std::size_t>(idx) / (nt * nz);
    try {
      m.values[static_cast<std::size_t>(idx)] =
          model.increment(axes.y_m[iy], axes.z_m[iz], axes.tilt_rad[it]);
    } catch (...) {
#pragma omp critical(ray_impulse_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  const auto& to = model.options().trace;
  m.resolution = {{"rays", static_cast<double>(to.pattern.ray_count())},
                  {"focal_grid_cells", static_cast<double>(to.grid_nr) * to.azimuth_bins() * to.grid_nx},
                  {"surface_panels", static_cast<double>(model.surface().triangles.size())},
                  {"y_nodes", static_cast<double>(m.ny())},
                  {"z_nodes", static_cast<double>(m.nz())},
                  {"tilt_nodes", static_cast<double>(m.nt())}};
  m.provenance = {
      {"model", "ray-traced deposition, Sedov-scaled blast impulse on visible panels (docs/optics.md)"},
      {"calibration_K", provenance_number(model.calibration())},
      {"impulse_coupling_Ns_per_J", provenance_number(v.pulse.impulse_coupling_Ns_per_J)},
      {"distance_exponent", provenance_number(model.options().distance_exponent)},
      {"absorption", provenance_number(v.pulse.absorption)},
      {"beam_profile", v.beam.profile == vehicle::BeamProfile::gaussian ? "gaussian" : "uniform"},
      {"beam_radius_m", provenance_number(v.beam.radius_m)},
      {"rays",
       std::to_string(to.pattern.rings) + " rings x " + std::to_string(to.pattern.azimuths) + " azimuths"},
      {"geometry",
       "r_f=" + provenance_number(g.focal_ring_radius_m) + " f=" + provenance_number(g.focal_length_m) +
           " shroud_r=" + provenance_number(g.shroud_inner_radius_m) + ".." +
           provenance_number(g.shroud_outer_radius_m) + " shroud_s=" +
           provenance_number(g.shroud_aft_station_m) + ".." + provenance_number(g.shroud_fore_station_m) +
           " forebody_base_r=" + provenance_number(g.forebody_base_radius_m) +
           " nose_s=" + provenance_number(g.nose_station_m) + " cg_s=" + provenance_number(g.cg_station_m)}};
  m.validate();
  return m;
}

}  // namespace beamride::impulse

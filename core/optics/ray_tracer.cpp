#include "core/optics/ray_tracer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/optics/intersect.hpp"

namespace beamride::optics {

namespace {

struct Interval {
  double a, b;
};

// Parts of origin + t·d, t in [0, t_end], inside the grid's annular box.
int clip_to_grid(const DepositionGrid& grid, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_end,
                 Interval out[2]) {
  double lo = 0.0, hi = t_end;
  if (d.x() != 0.0) {
    const double ta = (grid.x_min_m - o.x()) / d.x(), tb = (grid.x_max_m - o.x()) / d.x();
    lo = std::max(lo, std::min(ta, tb));
    hi = std::min(hi, std::max(ta, tb));
  } else if (o.x() < grid.x_min_m || o.x() >= grid.x_max_m) {
    return 0;
  }
  if (!(lo < hi)) return 0;
  const double A = d.y() * d.y() + d.z() * d.z(), B = 2.0 * (o.y() * d.y() + o.z() * d.z()),
               C = o.y() * o.y() + o.z() * o.z();
  auto roots = [&](double R, double& t1, double& t2) {  // A t² + B t + C = R², A > 0
    const double disc = B * B - 4.0 * A * (C - R * R);
    if (disc <= 0) return false;
    const double sq = std::sqrt(disc), q = -0.5 * (B + std::copysign(sq, B));
    t1 = q / A;
    t2 = (C - R * R) / q;
    if (t1 > t2) std::swap(t1, t2);
    return true;
  };
  if (A == 0.0) {  // constant radius
    return (C >= grid.r_min_m * grid.r_min_m && C < grid.r_max_m * grid.r_max_m) ? (out[0] = {lo, hi}, 1) : 0;
  }
  double o1, o2;
  if (!roots(grid.r_max_m, o1, o2)) return 0;
  lo = std::max(lo, o1);
  hi = std::min(hi, o2);
  if (!(lo < hi)) return 0;
  double i1, i2;
  if (grid.r_min_m <= 0 || !roots(grid.r_min_m, i1, i2)) {
    out[0] = {lo, hi};
    return 1;
  }
  int n = 0;
  if (std::min(hi, i1) > lo) out[n++] = {lo, std::min(hi, i1)};
  if (hi > std::max(lo, i2)) out[n++] = {std::max(lo, i2), hi};
  return n;
}

void cell_of(const DepositionGrid& grid, const Eigen::Vector3d& p, int& ir, int& iphi, int& ix) {
  const double r = std::hypot(p.y(), p.z());
  double phi = std::atan2(p.z(), p.y());
  if (phi < 0) phi += 2.0 * std::numbers::pi;
  ir = std::clamp(static_cast<int>((r - grid.r_min_m) / grid.dr()), 0, grid.nr - 1);
  iphi = std::clamp(static_cast<int>(phi / grid.dphi()), 0, grid.nphi - 1);
  ix = std::clamp(static_cast<int>((p.x() - grid.x_min_m) / grid.dx()), 0, grid.nx - 1);
}

double azimuth_of(const Eigen::Vector3d& p) {
  double phi = std::atan2(p.z(), p.y());
  return phi < 0 ? phi + 2.0 * std::numbers::pi : phi;
}

}  // namespace

const char* to_string(RayFate fate) {
  switch (fate) {
    case RayFate::absorbed:
      return "absorbed";
    case RayFate::missed:
      return "missed";
    case RayFate::shadowed:
      return "shadowed";
    case RayFate::escaped:
      return "escaped";
  }
  return "?";
}

TraceResult trace(const vehicle::LightcraftGeometry& g, const BeamSpec& beam, const BeamPlacement& placement,
                  const TraceOptions& opt) {
  g.validate();
  if (!(opt.absorption >= 0 && opt.absorption <= 1))
    throw std::invalid_argument("absorption must lie in [0, 1]");
  if (opt.max_reflections < 1) throw std::invalid_argument("max_reflections must be >= 1");
  if (!(opt.samples_per_cell >= 1)) throw std::invalid_argument("samples_per_cell must be >= 1");

  TraceResult res;
  res.deposition = DepositionGrid::around_focal_ring(g, opt.grid_nr, opt.azimuth_bins(), opt.grid_nx);
  DepositionGrid& grid = res.deposition;
  const double scale = g.shroud_outer_radius_m;
  const double start_x = g.body_x(std::min(g.spike_tip_station_m(), g.shroud_aft_station_m)) - 0.5 * scale;
  const double far = 100.0 * scale, eps = 1e-9 * scale;
  const double step = std::min({grid.dr(), grid.dx(), std::max(grid.r_min_m, grid.dr()) * grid.dphi()}) /
                      opt.samples_per_cell;

  // The aperture covers the vehicle's silhouette seen along the beam: every point of the bounding
  // cylinder (radius R_out, body x in [x_lo, x_hi]) is within R_out + max|x| sin(tilt) of the line
  // through the centre of mass.
  const double x_lo = g.body_x(std::min(g.spike_tip_station_m(), g.shroud_aft_station_m));
  const double x_hi = g.body_x(std::max(g.nose_station_m, g.shroud_fore_station_m));
  const double aperture =
      1.01 * (scale + std::max(std::abs(x_lo), std::abs(x_hi)) * std::sin(placement.tilt_rad));
  const std::vector<Ray> rays = make_rays(beam, placement, opt.pattern, aperture, start_x);
  res.rays = static_cast<int>(rays.size());
  res.beam_energy_J = beam.energy_J;
  double traced = 0;
  for (const Ray& ray : rays) traced += ray.energy_J;
  res.outside_aperture_J = std::max(0.0, beam.energy_J - traced);
  res.missed_J = res.outside_aperture_J;
  if (opt.record_paths) res.paths.reserve(rays.size());
  for (const Ray& ray : rays) {
    const double w = ray.energy_J;
    RayPath path;
    path.energy_J = w;
    path.ring = ray.ring;
    path.azimuth = ray.azimuth;
    path.points.push_back(ray.origin);
    Eigen::Vector3d o = ray.origin, d = ray.direction;
    RayFate fate = RayFate::escaped;
    for (int bounce = 0; bounce <= opt.max_reflections; ++bounce) {
      const auto hit = first_hit(g, o, d, bounce == 0 ? 0.0 : eps, far);
      if (bounce > 0) {
        Interval iv[2];
        const int n = clip_to_grid(grid, o, d, hit ? hit->t : far, iv);
        double length = 0;
        for (int k = 0; k < n; ++k) length += iv[k].b - iv[k].a;
        if (length > 0) {
          const double e = opt.absorption * w;
          for (int k = 0; k < n; ++k) {
            const double len = iv[k].b - iv[k].a;
            const int ns = std::max(1, static_cast<int>(std::ceil(len / step)));
            const double dl = len / ns;
            for (int s = 0; s < ns; ++s) {
              int ir, iphi, ix;
              cell_of(grid, o + (iv[k].a + (s + 0.5) * dl) * d, ir, iphi, ix);
              grid.energy_J[grid.index(ir, iphi, ix)] += e * dl / length;
            }
          }
          res.deposited_J += e;
          res.unabsorbed_J += w - e;
          ++res.rays_captured;
          fate = RayFate::absorbed;
          path.points.push_back(o + iv[n - 1].b * d);
          break;
        }
      }
      if (!hit) {
        fate = bounce == 0 ? RayFate::missed : RayFate::escaped;
        path.points.push_back(o + (bounce == 0 ? far : 0.1 * far) * d);
        break;
      }
      path.points.push_back(hit->point);
      if (hit->part != vehicle::SurfacePart::mirror) {
        fate = bounce == 0 ? RayFate::shadowed : RayFate::escaped;
        break;
      }
      if (bounce == opt.max_reflections) break;  // escaped: still bouncing
      o = hit->point;
      d = reflect(d, hit->normal).normalized();
    }
    switch (fate) {
      case RayFate::missed:
        res.missed_J += w;
        break;
      case RayFate::shadowed:
        res.shadowed_J += w;
        break;
      case RayFate::escaped:
        res.escaped_J += w;
        break;
      case RayFate::absorbed:
        break;
    }
    if (opt.record_paths) {
      path.fate = fate;
      res.paths.push_back(std::move(path));
    }
  }

  // Energy along the ring and the densest cells, per azimuth bin and overall.
  res.ring_energy_J.assign(static_cast<std::size_t>(grid.nphi), 0.0);
  std::vector<double> best(static_cast<std::size_t>(grid.nphi), -1.0);
  std::vector<std::array<int, 2>> best_cell(static_cast<std::size_t>(grid.nphi), {0, 0});
  double overall = -1.0;
  std::array<int, 3> overall_cell{0, 0, 0};
  for (int ix = 0; ix < grid.nx; ++ix)
    for (int iphi = 0; iphi < grid.nphi; ++iphi)
      for (int ir = 0; ir < grid.nr; ++ir) {
        const double e = grid.energy_J[grid.index(ir, iphi, ix)];
        if (e <= 0) continue;
        res.ring_energy_J[iphi] += e;
        const double rho = e / grid.cell_volume(ir);
        if (rho > best[iphi]) {
          best[iphi] = rho;
          best_cell[iphi] = {ir, ix};
        }
        if (rho > overall) {
          overall = rho;
          overall_cell = {ir, iphi, ix};
        }
      }
  for (int iphi = 0; iphi < grid.nphi; ++iphi) {
    if (res.ring_energy_J[iphi] <= 0) continue;
    SourcePoint s;
    s.position = grid.cell_centre(best_cell[iphi][0], iphi, best_cell[iphi][1]);
    s.energy_J = res.ring_energy_J[iphi];
    s.energy_density_Jm3 = best[iphi];
    s.azimuth_rad = azimuth_of(s.position);
    res.ring_sources.push_back(s);
  }
  if (overall > 0) {
    res.source.position = grid.cell_centre(overall_cell[0], overall_cell[1], overall_cell[2]);
    res.source.energy_J = res.deposited_J;
    res.source.energy_density_Jm3 = overall;
    res.source.azimuth_rad = azimuth_of(res.source.position);
  }
  return res;
}

}  // namespace beamride::optics

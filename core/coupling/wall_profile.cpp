#include "core/coupling/wall_profile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace beamride::coupling {

namespace {

using vehicle::SurfacePart;

struct Range {
  bool along_station;
  double lo, hi;
};

// Each part's coordinate and its range (core/vehicle/geometry.hpp's profile): the mirror from the
// spike tip (r = 0) to its rim r_f, the base from r_f to the forebody's base radius, the cone from the
// nose (r = 0) to that radius, the shroud's cylinders from its aft to its fore station, its end faces
// from its inner to its outer radius.
Range range_of(const vehicle::LightcraftGeometry& g, SurfacePart part) {
  switch (part) {
    case SurfacePart::mirror:
      return {false, 0.0, g.focal_ring_radius_m};
    case SurfacePart::base:
      return {false, g.focal_ring_radius_m, g.forebody_base_radius_m};
    case SurfacePart::forebody:
      return {false, 0.0, g.forebody_base_radius_m};
    case SurfacePart::shroud_inner:
    case SurfacePart::shroud_outer:
      return {true, g.shroud_aft_station_m, g.shroud_fore_station_m};
    case SurfacePart::shroud_aft:
    case SurfacePart::shroud_fore:
      return {false, g.shroud_inner_radius_m, g.shroud_outer_radius_m};
  }
  throw std::logic_error("wall_profile: unknown part");
}

// The revolved area of part `part` between lo and hi of its coordinate.
double area(const vehicle::LightcraftGeometry& g, SurfacePart part, double lo, double hi) {
  constexpr double pi = std::numbers::pi;
  const double annulus = pi * (hi * hi - lo * lo);
  switch (part) {
    case SurfacePart::mirror: {
      // ∫ 2π r sqrt(1 + s'(r)²) dr with s' = -(r - r_f) / (2 f): with u = (r - r_f) / (2 f) it is
      // 4π f [r_f (u sqrt(1 + u²) + asinh u) / 2 + 2 f (1 + u²)^(3/2) / 3]
      const double f = g.focal_length_m, rf = g.focal_ring_radius_m;
      auto primitive = [&](double r) {
        const double u = (r - rf) / (2.0 * f), root = std::sqrt(1.0 + u * u);
        return 4.0 * pi * f * (0.5 * rf * (u * root + std::asinh(u)) + 2.0 * f * root * root * root / 3.0);
      };
      return primitive(hi) - primitive(lo);
    }
    case SurfacePart::base:
    case SurfacePart::shroud_aft:
    case SurfacePart::shroud_fore:
      return annulus;
    case SurfacePart::forebody: {
      const double rb = g.forebody_base_radius_m, len = std::hypot(rb, g.nose_station_m - g.focal_length_m);
      return rb > 0.0 ? annulus * len / rb : 0.0;
    }
    case SurfacePart::shroud_inner:
      return 2.0 * pi * g.shroud_inner_radius_m * (hi - lo);
    case SurfacePart::shroud_outer:
      return 2.0 * pi * g.shroud_outer_radius_m * (hi - lo);
  }
  throw std::logic_error("wall_profile: unknown part");
}

void check_bins(int bins) {
  if (bins < 1 || bins > kMaxWallBins)
    throw std::invalid_argument("wall_bins: 1 to " + std::to_string(kMaxWallBins) + " bins per part, not " +
                                std::to_string(bins));
}

}  // namespace

std::vector<WallBin> wall_bins(const vehicle::LightcraftGeometry& g, int bins) {
  check_bins(bins);
  std::vector<WallBin> out;
  for (int q = 0; q < vehicle::kSurfaceParts; ++q) {
    const auto part = SurfacePart(q);
    const Range r = range_of(g, part);
    const bool present = vehicle::has_part(g, part) && r.hi > r.lo;
    for (int b = 0; b < bins; ++b) {
      WallBin w;
      w.part = part, w.bin = b, w.along_station = r.along_station;
      w.lo_m = r.lo + (r.hi - r.lo) * b / bins;
      w.hi_m = b + 1 == bins ? r.hi : r.lo + (r.hi - r.lo) * (b + 1) / bins;
      w.area_m2 = present ? area(g, part, w.lo_m, w.hi_m) : 0.0;
      out.push_back(w);
    }
  }
  return out;
}

int wall_bin_of(const vehicle::LightcraftGeometry& g, SurfacePart part, double r_m, double station_m,
                int bins) {
  const Range r = range_of(g, part);
  if (!(r.hi > r.lo)) return 0;
  const double c = r.along_station ? station_m : r_m;
  const int b = int(std::floor((c - r.lo) / (r.hi - r.lo) * bins));
  return std::clamp(b, 0, bins - 1);
}

}  // namespace beamride::coupling

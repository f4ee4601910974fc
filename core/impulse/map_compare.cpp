#include "core/impulse/map_compare.hpp"

#include <algorithm>
#include <cmath>

namespace beamride::impulse {

namespace {
constexpr double kSameNode_m = 1e-9;  // nodes closer than this are one (a node written -0.02 or
                                      // -0.020000000000000004 by a builder's arithmetic)

// y moved onto the map's nearest node when it is within kSameNode_m of it: a node of the other map
// just outside this map's range is this map's end node, not a point where the beam is lost.
double on_node(double y, const std::vector<double>& axis) {
  for (double node : axis)
    if (std::abs(y - node) <= kSameNode_m) return node;
  return y;
}
}  // namespace

SliceComparison compare_slice(const DataMap& a, const DataMap& b, double z_m, double tilt_rad) {
  SliceComparison s;
  s.z_m = z_m;
  s.tilt_rad = tilt_rad;
  const auto& ya = a.axes.y_m;
  const auto& yb = b.axes.y_m;
  // a single-node axis covers the whole line
  const double lo = std::max(ya.size() > 1 ? ya.front() : -INFINITY, yb.size() > 1 ? yb.front() : -INFINITY);
  const double hi = std::min(ya.size() > 1 ? ya.back() : INFINITY, yb.size() > 1 ? yb.back() : INFINITY);
  std::vector<double> all(ya);
  all.insert(all.end(), yb.begin(), yb.end());
  std::sort(all.begin(), all.end());
  std::vector<double> inside;
  for (double y : all)
    if (y >= lo - kSameNode_m && y <= hi + kSameNode_m) inside.push_back(y);
  if (inside.empty()) inside = all;
  for (double y : inside)
    if (s.y_m.empty() || y - s.y_m.back() > kSameNode_m) s.y_m.push_back(y);
  for (double y : s.y_m) {
    s.a.push_back(interpolate(a, on_node(y, ya), z_m, tilt_rad));
    s.b.push_back(interpolate(b, on_node(y, yb), z_m, tilt_rad));
    if (!s.a.back() || !s.b.back()) continue;
    ++s.common;
    for (int c = 0; c < 6; ++c)
      s.max_abs_difference[c] =
          std::max(s.max_abs_difference[c], std::abs(component(*s.a.back(), c) - component(*s.b.back(), c)));
  }
  return s;
}

}  // namespace beamride::impulse

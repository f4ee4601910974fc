#include "core/impulse/node_symmetry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <stdexcept>
#include <tuple>

namespace beamride::impulse {

namespace {

struct Element {
  LateralMap map;
  const char* name;
};

// The identity first, so that a node that is its own representative is "computed".
const std::vector<Element>& dihedral4() {
  static const std::vector<Element> g = {
      {{1, 0, 0, 1}, "computed"},       {{1, 0, 0, -1}, "mirror z"},       {{-1, 0, 0, 1}, "mirror y"},
      {{-1, 0, 0, -1}, "rotation 180"}, {{0, -1, 1, 0}, "rotation 90"},    {{0, 1, -1, 0}, "rotation 270"},
      {{0, 1, 1, 0}, "mirror y = z"},   {{0, -1, -1, 0}, "mirror y = -z"},
  };
  return g;
}

std::vector<Element> group(double tilt_rad, NodeSymmetry s, bool mirrors) {
  const auto& d4 = dihedral4();
  if (s == NodeSymmetry::none) return {d4[0]};
  if (tilt_rad > 0.0) return mirrors ? std::vector<Element>{d4[0], d4[1]} : std::vector<Element>{d4[0]};
  if (mirrors) return d4;
  return {d4[0], d4[3], d4[4], d4[5]};  // the rotations C4
}

// The lateral axes' values, sorted once: whether a placement is a node in O(log n) (a map of 201 x
// 201 x 91 nodes asks it for every image of every node).
struct LateralNodes {
  std::vector<double> y, z;
  explicit LateralNodes(const Axes& axes) : y(axes.y_m), z(axes.z_m) {
    std::sort(y.begin(), y.end());
    std::sort(z.begin(), z.end());
  }
  bool contains(double py, double pz) const {
    return std::binary_search(y.begin(), y.end(), py) && std::binary_search(z.begin(), z.end(), pz);
  }
};

// Preference among the placements of one orbit: z = 0 first (the pulse then has its symmetry plane:
// half the cells), then z > 0, y >= 0, a node of the map, then by coordinates.
auto preference(const LateralNodes& nodes, double y, double z) {
  return std::make_tuple(z != 0.0, z < 0.0, y < 0.0, !nodes.contains(y, z), y, z);
}

}  // namespace

Increment map_increment(const LateralMap& L, const Increment& v) {
  const double s = L.det() > 0 ? 1.0 : -1.0;
  Increment out;
  const auto u = L.apply(v.dU_mps[1], v.dU_mps[2]);
  out.dU_mps = {v.dU_mps[0], u[0] + 0.0, u[1] + 0.0};  // + 0.0: no -0.0 in the files
  const auto w = L.apply(v.dOmega_radps[1], v.dOmega_radps[2]);
  out.dOmega_radps = {s * v.dOmega_radps[0] + 0.0, s * w[0] + 0.0, s * w[1] + 0.0};
  return out;
}

const char* to_string(NodeSymmetry s) {
  switch (s) {
    case NodeSymmetry::none:
      return "none";
    case NodeSymmetry::exact:
      return "exact";
    case NodeSymmetry::rotation:
      return "rotation";
  }
  return "?";
}

NodeSymmetry node_symmetry_from_string(const std::string& s) {
  if (s == "none") return NodeSymmetry::none;
  if (s == "exact") return NodeSymmetry::exact;
  if (s == "rotation") return NodeSymmetry::rotation;
  throw std::invalid_argument("node symmetry must be none | exact | rotation, got '" + s + "'");
}

NodePlan plan_nodes(const Axes& axes, NodeSymmetry symmetry, bool mirrors) {
  NodePlan plan;
  const LateralNodes nodes(axes);
  const std::vector<Element> at_zero = group(0.0, symmetry, mirrors), tilted = group(1.0, symmetry, mirrors);
  std::map<std::tuple<double, double, std::size_t>, std::size_t> index;  // placement -> computed node
  std::map<std::pair<std::size_t, double>, std::size_t> radii;  // rotation: (tilt, r) -> computed node
  auto computed_at = [&](double y, double z, std::size_t it) {
    const auto key = std::make_tuple(y, z, it);
    auto found = index.find(key);
    if (found != index.end()) return found->second;
    plan.computed.push_back({y, z, it, nodes.contains(y, z)});
    index.emplace(key, plan.computed.size() - 1);
    return plan.computed.size() - 1;
  };
  for (std::size_t iy = 0; iy < axes.y_m.size(); ++iy)
    for (std::size_t iz = 0; iz < axes.z_m.size(); ++iz)
      for (std::size_t it = 0; it < axes.tilt_rad.size(); ++it) {
        const double y = axes.y_m[iy], z = axes.z_m[iz], tilt = axes.tilt_rad[it];
        if (symmetry == NodeSymmetry::rotation && tilt == 0.0) {
          // the pulse at (r, 0): rotated by φ = atan2(z, y) it is this node; radii equal to round-off
          // are one pulse
          const double r = std::hypot(y, z), tol = 1e-12 * std::max(r, 1e-3);
          // the latest computed pulse at (r', 0) of this tilt with |r' - r| <= tol
          std::size_t k = plan.computed.size();
          for (auto c = radii.lower_bound({it, r - tol});
               c != radii.end() && c->first.first == it && c->first.second <= r + tol; ++c)
            if (k == plan.computed.size() || c->second > k) k = c->second;
          if (k == plan.computed.size()) {
            k = computed_at(r, 0.0, it);
            radii.emplace(std::make_pair(it, r), k);
          }
          const double rc = plan.computed[k].y_m;
          LateralMap L;
          std::string how = "computed";
          if (rc > 0.0 && !(y == rc && z == 0.0)) {
            L = {y / r, -z / r, z / r, y / r};
            char buf[48];
            std::snprintf(buf, sizeof buf, "rotation %.6g", std::atan2(z, y) * 180.0 / std::numbers::pi);
            how = buf;
          }
          plan.sources.push_back({k, L, how});
          continue;
        }
        const std::vector<Element>& g = tilt > 0.0 ? tilted : at_zero;
        // the orbit's preferred placement c = g0(node); the node is then g(c) for the first g that
        // maps c onto it
        std::array<double, 2> best = g[0].map.apply(y, z);
        for (const Element& e : g) {
          const auto p = e.map.apply(y, z);
          if (preference(nodes, p[0], p[1]) < preference(nodes, best[0], best[1])) best = p;
        }
        best = {best[0] + 0.0, best[1] + 0.0};  // no -0.0: the placement goes into run parameters
        const std::size_t k = computed_at(best[0], best[1], it);
        for (const Element& e : g) {
          const auto p = e.map.apply(best[0], best[1]);
          if (p[0] == y && p[1] == z) {
            plan.sources.push_back({k, e.map, e.name});
            break;
          }
        }
      }
  return plan;
}

void fill_from_plan(DataMap& map, const NodePlan& plan, const std::vector<Increment>& computed) {
  if (computed.size() != plan.computed.size() || plan.sources.size() != map.values.size())
    throw std::invalid_argument("fill_from_plan: " + std::to_string(computed.size()) +
                                " computed nodes for " + std::to_string(plan.computed.size()) + ", " +
                                std::to_string(plan.sources.size()) + " sources for " +
                                std::to_string(map.values.size()) + " nodes");
  for (std::size_t n = 0; n < plan.sources.size(); ++n)
    map.values[n] = map_increment(plan.sources[n].map, computed[plan.sources[n].computed]);
}

}  // namespace beamride::impulse

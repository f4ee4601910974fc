#include "core/impulse/datamap.hpp"

#include "core/impulse/monotone_cubic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace beamride::impulse {

const char* to_string(Outside o) {
  switch (o) {
    case Outside::beam_lost:
      return "beam_lost";
    case Outside::clamp:
      return "clamp";
    case Outside::zero:
      return "zero";
  }
  return "beam_lost";
}

Outside outside_from_string(const std::string& s) {
  if (s == "beam_lost") return Outside::beam_lost;
  if (s == "clamp") return Outside::clamp;
  if (s == "zero") return Outside::zero;
  throw std::invalid_argument("impulse map: 'outside' must be beam_lost, clamp or zero, got '" + s + "'");
}

const char* to_string(Interpolation i) {
  return i == Interpolation::monotone_cubic ? "monotone_cubic" : "trilinear";
}

Interpolation interpolation_from_string(const std::string& s) {
  if (s == "trilinear") return Interpolation::trilinear;
  if (s == "monotone_cubic") return Interpolation::monotone_cubic;
  throw std::invalid_argument("impulse map: 'interpolation' must be trilinear or monotone_cubic, got '" + s +
                              "'");
}

std::size_t node_count(std::size_t ny, std::size_t nz, std::size_t nt) {
  std::size_t n = 1;
  bool too_many = false;
  for (std::size_t k : {ny, nz, nt}) {
    if (k == 0) return 0;
    too_many = too_many || k > kMaxNodes || n > kMaxNodes / k;  // n * k > kMaxNodes, without overflow
    if (!too_many) n *= k;
  }
  if (too_many)
    throw std::invalid_argument("impulse map: " + std::to_string(ny) + " x " + std::to_string(nz) + " x " +
                                std::to_string(nt) + " nodes, more than the " + std::to_string(kMaxNodes) +
                                " a map may have");
  return n;
}

std::size_t node_count(const Axes& axes) {
  return node_count(axes.y_m.size(), axes.z_m.size(), axes.tilt_rad.size());
}

void DataMap::allocate() {
  values.assign(node_count(axes), Increment{});
}

namespace {

void check_axis(const std::vector<double>& axis, const char* name, bool non_negative) {
  if (axis.empty()) throw std::invalid_argument(std::string("impulse map: axis ") + name + " is empty");
  for (std::size_t i = 0; i < axis.size(); ++i) {
    if (!std::isfinite(axis[i]))
      throw std::invalid_argument(std::string("impulse map: axis ") + name + " has a non-finite node");
    if (non_negative && axis[i] < 0)
      throw std::invalid_argument(std::string("impulse map: axis ") + name + " must be >= 0");
    if (i > 0 && !(axis[i] > axis[i - 1]))
      throw std::invalid_argument(std::string("impulse map: axis ") + name +
                                  " must be strictly increasing (node " + std::to_string(i) + ")");
  }
}

// Cell and weight of x along one axis, after clamping to the axis range.
struct Bracket {
  std::size_t i0 = 0, i1 = 0;
  double w = 0;  // weight of i1
};

Bracket bracket(const std::vector<double>& axis, double x) {
  if (axis.size() == 1) return {0, 0, 0.0};
  x = std::clamp(x, axis.front(), axis.back());
  auto it = std::upper_bound(axis.begin(), axis.end(), x);
  std::size_t i1 = static_cast<std::size_t>(it - axis.begin());
  if (i1 >= axis.size()) i1 = axis.size() - 1;
  const std::size_t i0 = i1 - 1;
  const double w = (x - axis[i0]) / (axis[i1] - axis[i0]);
  return {i0, i1, w};
}

bool within(const std::vector<double>& axis, double x) {
  return axis.size() == 1 || (x >= axis.front() && x <= axis.back());
}

}  // namespace

void DataMap::validate() const {
  check_axis(axes.y_m, "y_m", false);
  check_axis(axes.z_m, "z_m", false);
  check_axis(axes.tilt_rad, "tilt_rad", true);
  if (values.size() != node_count(axes))
    throw std::invalid_argument("impulse map: " + std::to_string(values.size()) + " values for " +
                                std::to_string(ny()) + " x " + std::to_string(nz()) + " x " +
                                std::to_string(nt()) + " nodes");
  for (std::size_t i = 0; i < values.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(values[i].dU_mps[c]) || !std::isfinite(values[i].dOmega_radps[c]))
        throw std::invalid_argument("impulse map: non-finite value at node " + std::to_string(i));
  if (!node_provenance.empty() && node_provenance.size() != values.size())
    throw std::invalid_argument("impulse map: " + std::to_string(node_provenance.size()) +
                                " node provenance entries for " + std::to_string(values.size()) + " nodes");
  if (!(mass_kg > 0) || !std::isfinite(mass_kg))
    throw std::invalid_argument("impulse map: mass_kg must be > 0");
  if (!(energy_J > 0) || !std::isfinite(energy_J))
    throw std::invalid_argument("impulse map: energy_J must be > 0");
  if (!(reference_radius_m > 0) || !std::isfinite(reference_radius_m))
    throw std::invalid_argument("impulse map: reference_radius_m must be > 0");
  for (double i : inertia_kgm2)
    if (!(i > 0) || !std::isfinite(i))
      throw std::invalid_argument("impulse map: inertia_kgm2 must be three moments > 0");
  if (!(ambient_density_kgm3 > 0) || !std::isfinite(ambient_density_kgm3))
    throw std::invalid_argument("impulse map: ambient_density_kgm3 must be > 0");
  if (!(ambient_pressure_Pa > 0) || !std::isfinite(ambient_pressure_Pa))
    throw std::invalid_argument("impulse map: ambient_pressure_Pa must be > 0");
}

bool inside(const DataMap& map, double y_m, double z_m, double tilt_rad) {
  return within(map.axes.y_m, y_m) && within(map.axes.z_m, z_m) && within(map.axes.tilt_rad, tilt_rad);
}

std::optional<Increment> interpolate(const DataMap& map, double y_m, double z_m, double tilt_rad) {
  if (!std::isfinite(y_m) || !std::isfinite(z_m) || !std::isfinite(tilt_rad)) return std::nullopt;
  if (!inside(map, y_m, z_m, tilt_rad)) {
    if (map.outside == Outside::beam_lost) return std::nullopt;
    if (map.outside == Outside::zero) return Increment{};
  }
  if (map.interpolation == Interpolation::monotone_cubic)
    return interpolate_monotone_cubic(map, y_m, z_m, tilt_rad);
  const Bracket by = bracket(map.axes.y_m, y_m);
  const Bracket bz = bracket(map.axes.z_m, z_m);
  const Bracket bt = bracket(map.axes.tilt_rad, tilt_rad);
  Increment out;
  for (int a = 0; a < 2; ++a) {
    const double wy = a ? by.w : 1.0 - by.w;
    if (wy == 0.0) continue;
    const std::size_t iy = a ? by.i1 : by.i0;
    for (int b = 0; b < 2; ++b) {
      const double wz = b ? bz.w : 1.0 - bz.w;
      if (wz == 0.0) continue;
      const std::size_t iz = b ? bz.i1 : bz.i0;
      for (int c = 0; c < 2; ++c) {
        const double wt = c ? bt.w : 1.0 - bt.w;
        if (wt == 0.0) continue;
        const std::size_t it = c ? bt.i1 : bt.i0;
        const Increment& v = map.at(iy, iz, it);
        const double w = wy * wz * wt;
        for (int k = 0; k < 3; ++k) {
          out.dU_mps[k] += w * v.dU_mps[k];
          out.dOmega_radps[k] += w * v.dOmega_radps[k];
        }
      }
    }
  }
  return out;
}

const char* to_string(MapSimilarity s) {
  return s == MapSimilarity::extrapolated ? "extrapolated" : "exact";
}

namespace {
bool close(double a, double b, double tolerance) {
  return std::abs(a - b) <= tolerance * std::abs(b);
}
}  // namespace

MapSimilarity map_similarity(const DataMap& map, const MapVehicle& v) {
  bool same = close(v.mass_kg, map.mass_kg, 1e-12) && close(v.energy_J, map.energy_J, 1e-12) &&
              close(v.reference_radius_m, map.reference_radius_m, 1e-12);
  for (int i = 0; i < 3; ++i) same = same && close(v.inertia_kgm2[i], map.inertia_kgm2[i], 1e-12);
  if (same) return MapSimilarity::same;
  // The pow() of the scaling laws leaves ratios a few ulps apart: 1e-9 is far above that and far
  // below any exponent a study would call different.
  const double k = v.mass_kg / map.mass_kg, e = v.energy_J / map.energy_J;
  const double a = v.reference_radius_m / map.reference_radius_m;
  bool exact = close(e, k, 1e-9) && close(a * a * a, k, 1e-9);
  // A map whose pulses turned the body (the coupled pulse, builder "cfd") is similar only when the
  // walls' velocity ΔΩ r is too: I ∝ m r² (docs/datamap.md#scaling-to-another-vehicle). For a body
  // held still during the pulse the angular impulse ∝ E r holds for any moments.
  if (map.builder == "cfd")
    for (int i = 0; i < 3; ++i)
      exact = exact && close(v.inertia_kgm2[i] / map.inertia_kgm2[i], k * a * a, 1e-9);
  return exact ? MapSimilarity::exact : MapSimilarity::extrapolated;
}

DataMap scale_map(const DataMap& map, const MapVehicle& v) {
  bool positive = v.reference_radius_m > 0 && v.mass_kg > 0 && v.energy_J > 0;
  for (double i : v.inertia_kgm2) positive = positive && i > 0;
  if (!positive)
    throw std::invalid_argument("impulse map scaling: mass, energy, radius and moments must be > 0");
  const MapSimilarity similarity = map_similarity(map, v);
  if (similarity == MapSimilarity::same) return map;
  DataMap out = map;
  const double ratio = v.reference_radius_m / map.reference_radius_m;
  for (double& y : out.axes.y_m) y *= ratio;
  for (double& z : out.axes.z_m) z *= ratio;
  // impulse ∝ E (Eq. 30), angular impulse ∝ E r; ΔU = impulse / m, ΔΩ = angular impulse / I: exact
  // under similarity, the paper's laws outside it. A factor within 1e-12 of 1 (the pow() of the
  // scaling laws leaves a few ulps) is 1, so that a map flown on a vehicle of its own law keeps its
  // values bit for bit.
  const double e = v.energy_J / map.energy_J;
  const auto unity = [](double f) { return std::abs(f - 1.0) <= 1e-12 ? 1.0 : f; };
  const double du = unity(e * map.mass_kg / v.mass_kg);
  std::array<double, 3> dw{};
  for (int i = 0; i < 3; ++i) dw[i] = unity(e * ratio * map.inertia_kgm2[i] / v.inertia_kgm2[i]);
  if (du != 1.0 || dw != std::array<double, 3>{1.0, 1.0, 1.0})
    for (Increment& inc : out.values)
      for (int i = 0; i < 3; ++i) {
        inc.dU_mps[i] *= du;
        inc.dOmega_radps[i] *= dw[i];
      }
  out.mass_kg = v.mass_kg;
  out.energy_J = v.energy_J;
  out.reference_radius_m = v.reference_radius_m;
  out.inertia_kgm2 = v.inertia_kgm2;
  out.provenance["scaled_from_mass_kg"] = std::to_string(map.mass_kg);
  out.provenance["map_similarity"] = to_string(similarity);
  return out;
}

std::string MapEdge::describe() const {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s %s %.6g", axis.c_str(), upper ? ">" : "<", bound);
  return buf;
}

std::optional<MapEdge> crossed_edge(const DataMap& map, double y_m, double z_m, double tilt_rad) {
  const std::pair<const char*, std::pair<const std::vector<double>*, double>> axes[] = {
      {"y_m", {&map.axes.y_m, y_m}},
      {"z_m", {&map.axes.z_m, z_m}},
      {"tilt_rad", {&map.axes.tilt_rad, tilt_rad}}};
  for (const auto& [name, axis_value] : axes) {
    const auto& [axis, x] = axis_value;
    if (within(*axis, x)) continue;
    const bool upper = !(x < axis->front());
    return MapEdge{name, upper, upper ? axis->back() : axis->front(), x};
  }
  return std::nullopt;
}

}  // namespace beamride::impulse

#include "studies/kinds/datamap/map_study.hpp"

#include <fmt/format.h>

#include <numbers>

#include "studies/contract/params.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/study.hpp"

namespace beamride::studies {

using nlohmann::json;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<double> strictly_increasing(const std::vector<double>& v, const char* name,
                                        const std::string& source) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1]))
      throw InputError(source, InputIssue{fmt::format("/axes/{}/{}", name, i),
                                          fmt::format("a value above the previous one ({})", v[i - 1]),
                                          fmt::format("{}", v[i])});
  return v;
}

}  // namespace

MapParams MapParams::from_json(const json& params) {
  MapParams r;
  const json& axes = params.at("axes");
  read(axes, "y_m", r.y_m);
  read(axes, "z_m", r.z_m);
  read(axes, "tilt_deg", r.tilt_deg);
  read(params, "symmetry", r.symmetry);
  read(params, "outside", r.outside);
  read(params, "spin_coupling", r.spin_coupling);
  read(params, "viscous", r.viscous);
  return r;
}

namespace {

// The axes, symmetry, outside and node plan of a map study: everything but the nodes' parameters.
MapStudy map_plan(const json& params, const std::string& source) {
  const MapParams p = MapParams::from_json(params);
  MapStudy m;
  m.axes.y_m = strictly_increasing(p.y_m, "y_m", source);
  m.axes.z_m = strictly_increasing(p.z_m, "z_m", source);
  m.tilt_deg = strictly_increasing(p.tilt_deg, "tilt_deg", source);
  for (double t : m.tilt_deg) m.axes.tilt_rad.push_back(t * kDeg);
  m.symmetry = impulse::node_symmetry_from_string(p.symmetry);
  m.outside = impulse::outside_from_string(p.outside);
  // Mirror images of a pulse are pulses only when nothing spins in it: the gyroscopic term
  // (spin_coupling) and viscous walls spinning with the vehicle turn into the opposite spin's.
  m.mirrors = !p.spin_coupling && !p.viscous;
  m.plan = impulse::plan_nodes(m.axes, m.symmetry, m.mirrors);
  return m;
}

}  // namespace

std::size_t map_study_node_count(const json& params, const std::string& source) {
  return map_plan(params, source).plan.computed.size();
}

MapStudy map_study_from_params(const json& params, const std::string& source) {
  MapStudy m = map_plan(params, source);
  json base = params;
  for (const char* k : kMapOnlyParams) base.erase(k);
  if (!base.contains("history_every")) base["history_every"] = kDefaultHistoryEvery;
  base["mode"] = "3d";
  for (const impulse::ComputedNode& n : m.plan.computed) {
    json p = base;
    p["offset_y_m"] = n.y_m;
    p["offset_z_m"] = n.z_m;
    p["tilt_deg"] = m.tilt_deg[n.it];
    m.node_params.push_back(std::move(p));
  }
  return m;
}

json map_params_of_variant(const json& definition, const std::string& variant) {
  json p = json::object();
  for (const auto& [k, v] : definition.items())
    if (!is_common_field(k)) p[k] = v;
  for (const auto& v : definition.value("variants", json::array()))
    if (v.value("name", "") == variant)
      for (const auto& [k, x] : v.items())
        if (k != "name" && k != "description") p[k] = x;
  return p;
}

const json& datamap_schema() {
  static const json schema = [] {
    json s = embedded_schema("single_pulse.schema.json");
    const json& own = embedded_schema("datamap.schema.json");
    for (const char* k : kNodeParams) s["properties"].erase(k);
    for (const auto& [k, v] : own.at("properties").items()) s["properties"][k] = v;
    for (const char* k : {"$id", "title", "description", "required"}) s[k] = own.at(k);
    return s;
  }();
  return schema;
}

}  // namespace beamride::studies

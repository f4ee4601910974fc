#include "studies/files/impulse_map_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "core/dynamics/atmosphere.hpp"
#include "optimizers/nearest_names.hpp"
#include "studies/files/file_cache.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"
#include "studies/files/output_file.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"
#include "studies/files/vehicle_file.hpp"

namespace beamride::studies {

using nlohmann::json;

namespace {
json triples(const std::vector<impulse::Increment>& values, bool velocity) {
  json out = json::array();
  for (const auto& v : values) {
    const impulse::Vec3& a = velocity ? v.dU_mps : v.dOmega_radps;
    out.push_back({a[0], a[1], a[2]});
  }
  return out;
}
std::size_t check_node_count(std::size_t ny, std::size_t nz, std::size_t nt, const std::string& source) {
  try {
    return impulse::node_count(ny, nz, nt);
  } catch (const std::invalid_argument& e) {
    throw InputError(
        source, InputIssue{"/axes", "at most " + std::to_string(impulse::kMaxNodes) + " nodes (y x z x tilt)",
                           e.what()});
  }
}

// A file written before maps recorded the moments of their vehicle: the moments of the vehicle file
// its builder names (provenance vehicle_file, else the map's vehicle name) when that file's mass,
// pulse energy and radius are the map's; otherwise there is no telling which body the angular
// increments were computed for, and the file is refused at /inertia_kgm2.
std::array<double, 3> builder_vehicle_inertia(const impulse::DataMap& m, const std::string& source) {
  const auto named = m.provenance.find("vehicle_file");
  const std::string vehicle = named != m.provenance.end() ? named->second : m.vehicle;
  std::string why;
  try {
    const VehicleFile f = load_vehicle(vehicle);
    const auto same = [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(b); };
    if (same(f.vehicle.mass_kg, m.mass_kg) && same(f.vehicle.pulse.energy_J, m.energy_J) &&
        same(f.vehicle.reference_radius_m, m.reference_radius_m))
      return f.vehicle.inertia_kgm2;
    why = "the vehicle file '" + vehicle + "' the map names has another mass, energy or radius";
  } catch (const InputError&) {
    why = "the vehicle file '" + vehicle + "' the map names does not load";
  }
  throw InputError(
      source, InputIssue{"/inertia_kgm2", "[Ixx, Iyy, Izz] of the vehicle the map was computed for (kg m^2)",
                         "absent, and " + why});
}

}  // namespace

json map_to_json(const impulse::DataMap& m) {
  json d;
  d["format"] = "beamride-impulse-map/1";
  d["vehicle"] = m.vehicle;
  d["builder"] = m.builder;
  d["mass_kg"] = m.mass_kg;
  d["energy_J"] = m.energy_J;
  d["reference_radius_m"] = m.reference_radius_m;
  d["inertia_kgm2"] = m.inertia_kgm2;
  d["ambient_density_kgm3"] = m.ambient_density_kgm3;
  d["ambient_pressure_Pa"] = m.ambient_pressure_Pa;
  d["frame"] =
      "tilt-aligned body frame: x along the vehicle axis towards the nose, tilt in the x-y plane "
      "with the beam's lateral direction along +y; offsets of the beam centre from the vehicle axis";
  d["order"] = "y slowest, then z, tilt fastest: index = (iy * nz + iz) * nt + it";
  d["outside"] = impulse::to_string(m.outside);
  if (m.interpolation != impulse::Interpolation::trilinear)
    d["interpolation"] = impulse::to_string(m.interpolation);
  d["axes"] = {{"y_m", m.axes.y_m}, {"z_m", m.axes.z_m}, {"tilt_rad", m.axes.tilt_rad}};
  d["values"] = {{"dU_mps", triples(m.values, true)}, {"dOmega_radps", triples(m.values, false)}};
  d["resolution"] = json::object();
  for (const auto& [k, v] : m.resolution) d["resolution"][k] = v;
  d["provenance"] = json::object();
  for (const auto& [k, v] : m.provenance) d["provenance"][k] = v;
  if (!m.node_provenance.empty()) {
    json nodes = json::array();
    for (const auto& n : m.node_provenance)
      nodes.push_back({{"run_key", n.run_key}, {"how", n.how}, {"wall_s", n.wall_s}});
    d["node_provenance"] = std::move(nodes);
  }
  return d;
}

impulse::DataMap map_from_json(const json& d, const std::string& source) {
  // The node count first: before millions of axis nodes are validated one by one, and before the
  // value count is compared with a product that must not wrap around.
  if (d.is_object() && d.contains("axes") && d["axes"].is_object()) {
    const json& a = d["axes"];
    const auto size = [&](const char* key) {
      return a.contains(key) && a[key].is_array() ? a[key].size() : 1;
    };
    check_node_count(size("y_m"), size("z_m"), size("tilt_rad"), source);
  }
  validate_or_throw(embedded_schema("impulse_map.schema.json"), d, source);
  impulse::DataMap m;
  m.vehicle = d.at("vehicle").get<std::string>();
  m.builder = d.at("builder").get<std::string>();
  m.mass_kg = d.at("mass_kg").get<double>();
  m.energy_J = d.at("energy_J").get<double>();
  m.reference_radius_m = d.at("reference_radius_m").get<double>();
  if (d.contains("provenance"))
    for (const auto& [k, v] : d.at("provenance").items()) m.provenance[k] = v.get<std::string>();
  if (d.contains("inertia_kgm2"))
    m.inertia_kgm2 = d.at("inertia_kgm2").get<std::array<double, 3>>();
  else
    m.inertia_kgm2 = builder_vehicle_inertia(m, source);
  if (d.contains("ambient_density_kgm3") || d.contains("ambient_pressure_Pa")) {
    for (const char* key : {"ambient_density_kgm3", "ambient_pressure_Pa"})
      if (!d.contains(key))
        throw InputError(source,
                         InputIssue{std::string("/") + key,
                                    "ambient_density_kgm3 and ambient_pressure_Pa together", "absent"});
    m.ambient_density_kgm3 = d.at("ambient_density_kgm3").get<double>();
    m.ambient_pressure_Pa = d.at("ambient_pressure_Pa").get<double>();
  } else {
    // A file written before the map recorded its air: every builder's pulses and models were then at
    // sea level, which the flight's decay assumed for every map (docs/datamap.md#file-format).
    const dynamics::AtmosphereState sea = dynamics::ussa1976(0.0);
    m.ambient_density_kgm3 = sea.density_kgm3;
    m.ambient_pressure_Pa = sea.pressure_Pa;
  }
  m.outside = impulse::outside_from_string(d.value("outside", "beam_lost"));
  m.interpolation = impulse::interpolation_from_string(d.value("interpolation", "trilinear"));
  const json& a = d.at("axes");
  m.axes.y_m = a.at("y_m").get<std::vector<double>>();
  m.axes.z_m = a.at("z_m").get<std::vector<double>>();
  m.axes.tilt_rad = a.at("tilt_rad").get<std::vector<double>>();
  const json& du = d.at("values").at("dU_mps");
  const json& dw = d.at("values").at("dOmega_radps");
  const std::size_t nodes = check_node_count(m.ny(), m.nz(), m.nt(), source);
  if (du.size() != nodes || dw.size() != nodes)
    throw InputError(
        source, InputIssue{"/values",
                           std::to_string(nodes) + " triples per array (" + std::to_string(m.ny()) + " x " +
                               std::to_string(m.nz()) + " x " + std::to_string(m.nt()) + " nodes)",
                           std::to_string(du.size()) + " and " + std::to_string(dw.size())});
  m.values.resize(nodes);
  for (std::size_t i = 0; i < nodes; ++i)
    for (int k = 0; k < 3; ++k) {
      m.values[i].dU_mps[k] = du[i][k].get<double>();
      m.values[i].dOmega_radps[k] = dw[i][k].get<double>();
    }
  if (d.contains("resolution"))
    for (const auto& [k, v] : d.at("resolution").items()) m.resolution[k] = v.get<double>();
  if (d.contains("node_provenance")) {
    const json& nodes = d.at("node_provenance");
    if (nodes.size() != m.values.size())
      throw InputError(
          source, InputIssue{"/node_provenance", std::to_string(m.values.size()) + " entries (one per node)",
                             std::to_string(nodes.size())});
    for (const auto& n : nodes)
      m.node_provenance.push_back(
          {n.at("run_key").get<std::string>(), n.at("how").get<std::string>(), n.value("wall_s", 0.0)});
  }
  try {
    m.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(source, InputIssue{"/axes", "strictly increasing axes and finite values", e.what()});
  }
  return m;
}

std::string resolve_map_path(const std::string& path) {
  namespace fs = std::filesystem;
  if (path_exists(path)) return path;
  const fs::path p(path);
  if (p.is_relative()) {
    const fs::path in_tree = fs::path(BEAMRIDE_SOURCE_DIR) / p;
    if (path_exists(in_tree.string())) return in_tree.string();
  }
  // the files beside the one named (in the working directory or the tree) for a "did you mean"
  std::vector<std::string> files;
  for (const fs::path& dir : {p.parent_path(), fs::path(BEAMRIDE_SOURCE_DIR) / p.parent_path()}) {
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec))
      if (f.path().extension() == ".json") files.push_back(f.path().filename().string());
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  std::vector<std::string> near;
  for (const std::string& n : opt::nearest_names(p.filename().string(), files))
    near.push_back((p.parent_path() / n).string());
  const std::string hint = near.empty() ? "" : opt::did_you_mean(path, near);
  throw InputError("impulse map '" + path + "'",
                   InputIssue{"", "an existing beamride-impulse-map/1 file", "no such file" + hint});
}

namespace {
FileCache<impulse::DataMap>& map_cache() {
  static FileCache<impulse::DataMap> cache;
  return cache;
}
}  // namespace

std::shared_ptr<const impulse::DataMap> shared_impulse_map(const std::string& path) {
  return map_cache().get(resolve_map_path(path), [](const std::string& resolved) {
    return map_from_json(load_json_file(resolved), resolved);
  });
}

impulse::DataMap load_impulse_map(const std::string& path) {
  return *shared_impulse_map(path);
}

void save_impulse_map(const impulse::DataMap& map, const std::string& path) {
  OutputFile file(path);
  std::ostream& out = file.stream();
  // One key per line, one node per line in the value arrays: diff-able and readable.
  const json d = map_to_json(map);
  out << "{\n";
  bool first = true;
  for (const auto& [key, value] : d.items()) {
    out << (first ? "" : ",\n") << "  " << json(key).dump() << ": ";
    first = false;
    if (key == "node_provenance") {
      out << "[\n";
      for (std::size_t i = 0; i < value.size(); ++i)
        out << "    " << value[i].dump() << (i + 1 < value.size() ? ",\n" : "\n");
      out << "  ]";
      continue;
    }
    if (key != "values") {
      out << value.dump();
      continue;
    }
    out << "{\n";
    bool first_array = true;
    for (const auto& [name, rows] : value.items()) {
      out << (first_array ? "" : ",\n") << "    " << json(name).dump() << ": [\n";
      first_array = false;
      for (std::size_t i = 0; i < rows.size(); ++i)
        out << "      " << rows[i].dump() << (i + 1 < rows.size() ? ",\n" : "\n");
      out << "    ]";
    }
    out << "\n  }";
  }
  out << "\n}\n";
  file.commit();
}

impulse::DataMap load_map_parameter(const json& params) {
  return load_at_field("/map", [&] { return load_impulse_map(params.at("map").get<std::string>()); });
}

}  // namespace beamride::studies

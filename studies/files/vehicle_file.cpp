#include "studies/files/vehicle_file.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <numbers>

#include "optimizers/nearest_names.hpp"
#include "studies/files/file_cache.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"

namespace beamride::studies {

using nlohmann::json;

std::string resolve_vehicle_path(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  if (name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".json")) return name_or_path;
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("BEAMRIDE_VEHICLES")) dirs.emplace_back(env);
  dirs.emplace_back("studies/vehicles");
  dirs.emplace_back(fs::path(BEAMRIDE_SOURCE_DIR) / "studies" / "vehicles");
  for (const auto& d : dirs) {
    const fs::path p = d / (name_or_path + ".json");
    if (path_exists(p.string())) return p.string();
  }
  // the vehicles of those folders (vehicle files, not their data-maps) for a "did you mean"
  std::vector<std::string> names;
  for (const auto& d : dirs) {
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(d, ec)) {
      const std::string file = f.path().filename().string();
      if (file.ends_with(".json") && !file.ends_with(".map.json")) names.push_back(f.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  throw InputError("vehicle '" + name_or_path + "'",
                   InputIssue{"", "a vehicle file studies/vehicles/" + name_or_path + ".json",
                              "no such file" + opt::did_you_mean(name_or_path, names)});
}

VehicleFile parse_vehicle(const json& document, const std::string& path) {
  VehicleFile f;
  f.path = path;
  f.document = document;
  validate_or_throw(embedded_schema("vehicle.schema.json"), f.document, f.path);
  const json& d = f.document;
  vehicle::Vehicle& v = f.vehicle;
  v.name = d.at("name").get<std::string>();
  v.mass_kg = d.at("mass_kg").get<double>();
  for (int i = 0; i < 3; ++i) v.inertia_kgm2[i] = d.at("inertia_kgm2").at(i).get<double>();
  v.reference_radius_m = d.at("reference_radius_m").get<double>();
  v.reference_area_m2 =
      d.value("reference_area_m2", std::numbers::pi * v.reference_radius_m * v.reference_radius_m);
  v.drag_coefficient = d.at("drag_coefficient").get<double>();
  v.spin_rpm = d.value("spin_rpm", v.spin_rpm);
  const json& p = d.at("pulse");
  v.pulse.energy_J = p.at("energy_J").get<double>();
  v.pulse.frequency_Hz = p.at("frequency_Hz").get<double>();
  v.pulse.absorption = p.value("absorption", v.pulse.absorption);
  v.pulse.impulse_coupling_Ns_per_J = p.value("impulse_coupling_Ns_per_J", v.pulse.impulse_coupling_Ns_per_J);
  v.pulse.interaction_time_s = p.value("interaction_time_s", v.pulse.interaction_time_s);
  v.pulse.internal_fraction = p.value("internal_fraction", v.pulse.internal_fraction);
  const json& b = d.at("beam");
  v.beam.profile = b.value("profile", "uniform") == "gaussian" ? vehicle::BeamProfile::gaussian
                                                               : vehicle::BeamProfile::uniform;
  v.beam.radius_m = b.at("radius_m").get<double>();
  v.beam.wavelength_m = b.value("wavelength_m", v.beam.wavelength_m);
  if (d.contains("scaling")) {
    const json& s = d.at("scaling");
    v.scaling.length = s.value("length", v.scaling.length);
    v.scaling.area = s.value("area", v.scaling.area);
    v.scaling.inertia = s.value("inertia", v.scaling.inertia);
    v.scaling.energy = s.value("energy", v.scaling.energy);
  }
  return f;
}

namespace {

VehicleFile read_vehicle(const std::string& path) {
  return parse_vehicle(load_json_file(path), path);
}

FileCache<VehicleFile>& vehicle_cache() {
  static FileCache<VehicleFile> cache;
  return cache;
}

}  // namespace

std::shared_ptr<const VehicleFile> shared_vehicle(const std::string& name_or_path) {
  // Inside a FileScope (one study) a name is resolved once: a study of 10^6 runs names it 10^6
  // times, and each resolution is several stat calls.
  static std::mutex mutex;
  static std::map<std::string, std::string> resolved;
  static std::uint64_t generation = 0;
  std::string path;
  if (FileScope::active()) {
    std::lock_guard lock(mutex);
    if (generation != FileScope::generation()) {
      resolved.clear();
      generation = FileScope::generation();
    }
    auto it = resolved.find(name_or_path);
    if (it != resolved.end()) path = it->second;
  }
  if (path.empty()) {
    path = resolve_vehicle_path(name_or_path);
    if (FileScope::active()) {
      std::lock_guard lock(mutex);
      if (generation == FileScope::generation()) resolved[name_or_path] = path;
    }
  }
  return vehicle_cache().get(path, read_vehicle);
}

VehicleFile load_vehicle(const std::string& name_or_path) {
  return *shared_vehicle(name_or_path);
}

std::size_t vehicle_file_loads() {
  return vehicle_cache().loads();
}

std::shared_ptr<const VehicleFile> shared_vehicle_parameter(const json& params) {
  return load_at_field("/vehicle", [&] { return shared_vehicle(params.at("vehicle").get<std::string>()); });
}

VehicleFile load_vehicle_parameter(const json& params) {
  return load_at_field("/vehicle", [&] { return load_vehicle(params.at("vehicle").get<std::string>()); });
}

}  // namespace beamride::studies

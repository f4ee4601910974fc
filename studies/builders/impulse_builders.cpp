#include "studies/builders/impulse_builders.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <numbers>
#include <set>

#include "core/impulse/ray_impulse.hpp"
#include "core/impulse/table_builder.hpp"
#include "db/provenance.hpp"
#include "studies/builders/cfd_map_builder.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/vehicle_geometry.hpp"

namespace beamride::studies {

using nlohmann::json;

namespace {

constexpr double deg = std::numbers::pi / 180.0;

// Reads the section's fields over the defaults; options (from the command line) override the file.
void read_linear_fields(const json& section, impulse::LinearImpulseModel& m, const std::string& source,
                        const std::string& base) {
  static const std::set<std::string> known = {"lateral_per_offset_mps_per_m",
                                              "lateral_per_tilt_mps_per_rad",
                                              "angular_per_offset_radps_per_m",
                                              "angular_per_tilt_radps_per_rad",
                                              "offset_max_m",
                                              "offset_nodes",
                                              "tilt_max_deg",
                                              "tilt_nodes",
                                              "outside"};
  if (!section.is_object()) throw InputError(source, InputIssue{base, "an object", section.dump()});
  for (const auto& [key, value] : section.items()) {
    if (!known.count(key))
      throw InputError(source,
                       InputIssue{base + "/" + key, "a field of linear_impulse_model", "unknown field"});
    if (key == "outside") {
      if (!value.is_string())
        throw InputError(source, InputIssue{base + "/outside", "beam_lost | clamp | zero", value.dump()});
      try {
        m.outside = impulse::outside_from_string(value.get<std::string>());
      } catch (const std::invalid_argument&) {
        throw InputError(source, InputIssue{base + "/outside", "beam_lost | clamp | zero", value.dump()});
      }
      continue;
    }
    if (!value.is_number()) throw InputError(source, InputIssue{base + "/" + key, "a number", value.dump()});
    if (key == "offset_nodes" || key == "tilt_nodes") {
      if (!value.is_number_integer() || value.get<std::int64_t>() < 1 ||
          value.get<std::uint64_t>() > impulse::kMaxNodes)
        throw InputError(
            source, InputIssue{base + "/" + key, "an integer from 1 to " + std::to_string(impulse::kMaxNodes),
                               value.dump()});
      if (key == "offset_nodes")
        m.offset_nodes = value.get<std::size_t>();
      else
        m.tilt_nodes = value.get<std::size_t>();
      continue;
    }
    if (!value.is_number() || !std::isfinite(value.get<double>()))
      throw InputError(source, InputIssue{base + "/" + key, "a finite number", value.dump()});
    const double x = value.get<double>();
    if (key == "lateral_per_offset_mps_per_m") m.lateral_per_offset_mps_per_m = x;
    if (key == "lateral_per_tilt_mps_per_rad") m.lateral_per_tilt_mps_per_rad = x;
    if (key == "angular_per_offset_radps_per_m") m.angular_per_offset_radps_per_m = x;
    if (key == "angular_per_tilt_radps_per_rad") m.angular_per_tilt_radps_per_rad = x;
    if (key == "offset_max_m" || key == "tilt_max_deg") {
      if (!(x > 0)) throw InputError(source, InputIssue{base + "/" + key, "a number > 0", value.dump()});
      if (key == "offset_max_m")
        m.offset_max_m = x;
      else
        m.tilt_max_rad = x * deg;
    }
  }
}

impulse::DataMap build_table(const MapBuildRequest& r) {
  impulse::LinearImpulseModel model = linear_impulse_model(r.vehicle);
  read_linear_fields(r.options, model, "datamap options", "");
  const impulse::Axes axes = r.axes ? *r.axes : impulse::linear_model_axes(model);
  try {
    impulse::DataMap m = impulse::build_table_map(model, r.vehicle.vehicle, axes);
    stamp_provenance(m, r);
    return m;
  } catch (const std::invalid_argument& e) {
    throw InputError("datamap build", InputIssue{"", "valid axes and coefficients", e.what()});
  }
}

impulse::DataMap build_ray_impulse(const MapBuildRequest& r) {
  impulse::RayImpulseOptions o;
  // The ray pattern's limits are the optics kind's (studies/kinds/optics/optics.schema.json).
  static const std::map<std::string, std::pair<int, int>> ranges = {
      {"rings", {1, 2000}}, {"azimuths", {2, 4096}}, {"surface_azimuths", {1, 4096}}};
  for (const auto& [key, value] : r.options.items()) {
    const auto range = ranges.find(key);
    if (range == ranges.end())
      throw InputError("datamap options",
                       InputIssue{"/" + key, "rings | azimuths | surface_azimuths", "unknown option"});
    const auto [lo, hi] = range->second;
    if (!value.is_number_integer() || value.get<std::int64_t>() < lo || value.get<std::int64_t>() > hi ||
        (value.is_number_unsigned() && value.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)))
      throw InputError(
          "datamap options",
          InputIssue{"/" + key, "an integer from " + std::to_string(lo) + " to " + std::to_string(hi),
                     value.dump()});
    const int n = value.get<int>();
    if (key == "rings")
      o.trace.pattern.rings = n;
    else if (key == "azimuths")
      o.trace.pattern.azimuths = n;
    else
      o.surface_azimuths = n;
  }
  const vehicle::LightcraftGeometry geometry = load_geometry(r.vehicle);
  const impulse::Axes axes = r.axes ? *r.axes : impulse::ray_impulse_axes(r.vehicle.vehicle, geometry);
  try {
    impulse::DataMap m = impulse::build_ray_impulse_map(r.vehicle.vehicle, geometry, axes, o);
    stamp_provenance(m, r);
    return m;
  } catch (const std::invalid_argument& e) {
    throw InputError("datamap build", InputIssue{"", "valid axes and options", e.what()});
  }
}

// Options study, db, variant (the command line's --from-study, --db, --variant).
impulse::DataMap build_cfd(const MapBuildRequest& r) {
  CfdMapRequest c;
  for (const auto& [key, value] : r.options.items()) {
    if (!value.is_string())
      throw InputError("datamap options", InputIssue{"/" + key, "a string", value.dump()});
    if (key == "study")
      c.study = value.get<std::string>();
    else if (key == "db")
      c.db_path = value.get<std::string>();
    else if (key == "variant")
      c.variant = value.get<std::string>();
    else
      throw InputError("datamap options", InputIssue{"/" + key, "study | db | variant", "unknown option"});
  }
  if (c.study.empty())
    throw InputError("command line",
                     InputIssue{"--from-study", "the datamap study whose runs are the nodes", "none"});
  return build_cfd_map(c);
}

}  // namespace

impulse::LinearImpulseModel linear_impulse_model(const VehicleFile& file) {
  impulse::LinearImpulseModel m;
  if (file.document.contains("linear_impulse_model"))
    read_linear_fields(file.document.at("linear_impulse_model"), m, file.path, "/linear_impulse_model");
  return m;
}

void stamp_provenance(impulse::DataMap& m, const MapBuildRequest& r) {
  m.provenance["tool_version"] = db::tool_version();
  m.provenance["git_commit"] = db::git_commit();
  m.provenance["vehicle_file"] = r.vehicle.path;
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  m.provenance["created_at"] = buf;
  if (!r.options.empty()) m.provenance["options"] = r.options.dump();
}

const std::vector<MapBuilderInfo>& map_builders() {
  static const std::vector<MapBuilderInfo> builders = {
      {"table", "linear-response model of the vehicle file's linear_impulse_model section (docs/datamap.md)",
       build_table},
      {"ray-impulse", "reduced-order blast impulse of the ray-traced deposition (docs/optics.md)",
       build_ray_impulse},
      {"cfd", "coupled pulses of a datamap study's complete runs: --from-study NAME [--db F] [--variant V]",
       build_cfd},
  };
  return builders;
}

const MapBuilderInfo* find_map_builder(const std::string& name) {
  for (const auto& b : map_builders())
    if (b.name == name) return &b;
  return nullptr;
}

}  // namespace beamride::studies

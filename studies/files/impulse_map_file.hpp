// The impulse data-map file, JSON "beamride-impulse-map/1" (docs/datamap.md): read, validated
// against studies/files/impulse_map.schema.json, and written. The codec lives here because core
// knows no JSON.
#pragma once

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

#include "core/impulse/datamap.hpp"

namespace beamride::studies {

nlohmann::json map_to_json(const impulse::DataMap& map);
// Throws InputError naming `source` and the JSON path for a document that breaks the schema or the
// map's own rules (sorted axes, value count).
impulse::DataMap map_from_json(const nlohmann::json& document, const std::string& source);

// A relative path is looked up in the working directory, then in the source tree (so that
// "studies/vehicles/type200-linear.map.json" works from anywhere). Throws InputError when missing.
std::string resolve_map_path(const std::string& path);
// A file is read once per process while it is unchanged (studies/files/file_cache.hpp).
impulse::DataMap load_impulse_map(const std::string& path);
std::shared_ptr<const impulse::DataMap> shared_impulse_map(const std::string& path);
// The map a study's parameters name in "map"; its file's problems are reported at /map.
impulse::DataMap load_map_parameter(const nlohmann::json& params);
// Writes the file (pretty-printed); throws std::runtime_error when it cannot.
void save_impulse_map(const impulse::DataMap& map, const std::string& path);

}  // namespace beamride::studies

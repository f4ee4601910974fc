// The `geometry` section of a vehicle file (studies/files/vehicle.schema.json) as the core's
// parametric lightcraft geometry (core/vehicle/geometry.hpp). Absent fields, or an absent section,
// take the docs/models.md#the-reference-vehicle defaults.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "core/vehicle/geometry.hpp"
#include "studies/files/vehicle_file.hpp"

namespace beamride::studies {

// Throws InputError (path /geometry) when the section is inconsistent (e.g. the shroud inside the
// focal ring).
vehicle::LightcraftGeometry geometry_from_json(const nlohmann::json& section, const std::string& source);
vehicle::LightcraftGeometry load_geometry(const VehicleFile& file);

// The file's geometry scaled to a vehicle of reference radius r: every length times r/r0.
vehicle::LightcraftGeometry load_geometry(const VehicleFile& file, double reference_radius_m);

}  // namespace beamride::studies

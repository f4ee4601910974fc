// The computed altitude factor of the thrust decay (docs/flight.md#thrust-decay-with-altitude): a file
// `beamride-altitude-table/1` with the impulse factor I(h)/I(0) of the coupled pulse against the
// altitude, written by `beamride datamap altitude-table` from a single_pulse study over altitude_m
// (studies/examples/altitude-impulse.json) and read by a flight with `decay.altitude: "computed"`.
//   {"format": "beamride-altitude-table/1", "vehicle": "type200", "altitude_m": [0, ...],
//    "impulse_factor": [1, ...], "impulse_Ns": [...], "cells_per_radius": 48, "provenance": {...}}
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "core/impulse/decay.hpp"
#include "db/query.hpp"

namespace beamride::studies {

// Reads and checks a table file (a relative path: the working directory, then the source tree);
// InputError(path) naming the field (/format, /altitude_m,
// /impulse_factor) for a missing file, bad JSON or a bad table.
impulse::AltitudeTable load_altitude_table(const std::string& path);

// The table of a single_pulse study's complete runs at `cells_per_radius` (0: the study's finest): the
// axial impulse per altitude (run parameter altitude_m, default 0) over the one at 0 m. InputError naming
// --from-study or --resolution when the study is absent, of another kind, has no complete run at that
// resolution, lacks the altitude 0 m, or holds two runs at one altitude.
nlohmann::json altitude_table_from_study(const db::ReadOnlyDatabase& db, const std::string& study,
                                         int cells_per_radius);

}  // namespace beamride::studies

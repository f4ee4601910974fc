#include "studies/files/altitude_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include "studies/contract/kind.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"
#include "studies/files/pulse_constants.hpp"

namespace beamride::studies {

using nlohmann::json;

namespace {

constexpr char kFormat[] = "beamride-altitude-table/1";

std::vector<double> numbers(const json& doc, const char* key, const std::string& path) {
  const std::string field = std::string("/") + key;
  if (!doc.contains(key)) throw InputError(path, InputIssue{field, "an array of numbers", "nothing"});
  const json& a = doc.at(key);
  if (!a.is_array()) throw InputError(path, InputIssue{field, "an array of numbers", a.dump()});
  std::vector<double> v;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number() || !std::isfinite(a[i].get<double>()))
      throw InputError(path, InputIssue{field + "/" + std::to_string(i), "a finite number", a[i].dump()});
    v.push_back(a[i].get<double>());
  }
  return v;
}

}  // namespace

impulse::AltitudeTable load_altitude_table(const std::string& named) {
  // As a map's path: the working directory first, then the source tree, so that
  // "studies/vehicles/type200-altitude.json" works from anywhere.
  std::string path = named;
  if (!path_exists(path) && std::filesystem::path(path).is_relative()) {
    const std::string in_tree = (std::filesystem::path(BEAMRIDE_SOURCE_DIR) / path).string();
    if (path_exists(in_tree)) path = in_tree;
  }
  const json doc = load_json_file(path);
  if (!doc.is_object()) throw InputError(path, InputIssue{"", "a JSON object", doc.dump().substr(0, 40)});
  if (doc.value("format", json()) != kFormat)
    throw InputError(path, InputIssue{"/format", std::string("\"") + kFormat + "\"",
                                      doc.contains("format") ? doc.at("format").dump() : "nothing"});
  impulse::AltitudeTable t;
  t.altitude_m = numbers(doc, "altitude_m", path);
  t.factor = numbers(doc, "impulse_factor", path);
  if (t.altitude_m.size() < 2)
    throw InputError(path,
                     InputIssue{"/altitude_m", "at least 2 altitudes", std::to_string(t.altitude_m.size())});
  if (t.altitude_m.front() != 0.0)
    throw InputError(path, InputIssue{"/altitude_m/0", "0 (the factor is I(h)/I(0))",
                                      fmt::format("{}", t.altitude_m.front())});
  for (std::size_t i = 1; i < t.altitude_m.size(); ++i)
    if (!(t.altitude_m[i] > t.altitude_m[i - 1]))
      throw InputError(path, InputIssue{"/altitude_m/" + std::to_string(i), "strictly increasing altitudes",
                                        fmt::format("{} after {}", t.altitude_m[i], t.altitude_m[i - 1])});
  if (t.factor.size() != t.altitude_m.size())
    throw InputError(path, InputIssue{"/impulse_factor",
                                      std::to_string(t.altitude_m.size()) + " factors (one per altitude)",
                                      std::to_string(t.factor.size())});
  for (std::size_t i = 0; i < t.factor.size(); ++i)
    if (!(t.factor[i] > 0))
      throw InputError(path, InputIssue{"/impulse_factor/" + std::to_string(i), "a factor > 0",
                                        fmt::format("{}", t.factor[i])});
  t.validate();
  return t;
}

json altitude_table_from_study(const db::ReadOnlyDatabase& db, const std::string& study,
                               int cells_per_radius) {
  const std::vector<std::string> names = {"impulse_x_Ns", "cells_per_radius", "energy_J", "mass_kg"};
  const auto rows = single_pulse_metric_columns(db, study, names);
  const auto alts = db.query(
      "SELECT p.run_id, p.value FROM run_params p JOIN runs r ON r.id = p.run_id JOIN studies s ON s.id = "
      "r.study_id WHERE s.name = ?1 AND p.name = 'altitude_m'",
      {study});
  std::map<std::int64_t, double> altitude;
  for (const auto& r : alts.rows) altitude[std::get<std::int64_t>(r[0])] = db::to_double(r[1]);
  struct Run {
    double impulse, cells, energy, mass;
  };
  std::map<std::int64_t, Run> runs;
  std::set<int> resolutions;
  for (const auto& r : rows.rows) {
    bool complete = true;
    for (std::size_t k = 0; k < names.size(); ++k)
      complete = complete && !std::holds_alternative<std::nullptr_t>(r[3 + k]);
    if (!complete) continue;
    const Run run{db::to_double(r[3]), db::to_double(r[4]), db::to_double(r[5]), db::to_double(r[6])};
    runs[std::get<std::int64_t>(r[0])] = run;
    resolutions.insert(static_cast<int>(std::lround(run.cells)));
  }
  if (runs.empty())
    throw InputError("command line", InputIssue{"--from-study", "a single_pulse study with complete runs",
                                                "'" + study + "' has none"});
  const int cells = cells_per_radius > 0 ? cells_per_radius : *resolutions.rbegin();
  std::map<double, Run> by_altitude;
  for (const auto& [id, run] : runs) {
    if (std::lround(run.cells) != cells) continue;
    const double h = altitude.count(id) ? altitude.at(id) : 0.0;
    if (by_altitude.count(h))
      throw InputError(
          "command line",
          InputIssue{"--from-study", "one complete run per altitude at the resolution",
                     fmt::format("two runs at {} m and {} cells per radius in '{}'", h, cells, study)});
    by_altitude[h] = run;
  }
  if (by_altitude.empty())
    throw InputError("command line", InputIssue{"--resolution", "a resolution of the study's complete runs",
                                                fmt::format("{} cells per radius", cells)});
  if (!by_altitude.count(0.0) || by_altitude.size() < 2)
    throw InputError(
        "command line",
        InputIssue{"--from-study", "complete runs at 0 m and at least one other altitude",
                   fmt::format("{} altitudes at {} cells per radius", by_altitude.size(), cells)});
  const Run& ground = by_altitude.at(0.0);
  json doc = {{"format", kFormat}, {"cells_per_radius", cells}};
  json h = json::array(), f = json::array(), imp = json::array();
  for (const auto& [alt, run] : by_altitude) {
    if (run.energy != ground.energy || run.mass != ground.mass)
      throw InputError("command line",
                       InputIssue{"--from-study", "runs of one mass and one energy",
                                  fmt::format("{} kg, {} J at {} m against {} kg, {} J at 0 m", run.mass,
                                              run.energy, alt, ground.mass, ground.energy)});
    h.push_back(alt);
    f.push_back(run.impulse / ground.impulse);
    imp.push_back(run.impulse);
  }
  doc["altitude_m"] = h;
  doc["impulse_factor"] = f;
  doc["impulse_Ns"] = imp;
  doc["mass_kg"] = ground.mass;
  doc["energy_J"] = ground.energy;
  return doc;
}

}  // namespace beamride::studies

#include "studies/kinds/pulse_design/design_space.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "core/coupling/pulse.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/vehicle_file.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"

namespace beamride::studies {

using nlohmann::json;

namespace {

const char* const kGeometryKeys[] = {
    "focal_ring_radius_m",    "focal_length_m",       "shroud_inner_radius_m",
    "shroud_outer_radius_m",  "shroud_aft_station_m", "shroud_fore_station_m",
    "forebody_base_radius_m", "nose_station_m",       "cg_station_m"};
const char* const kCaseKeys[] = {"offset_y_m", "offset_z_m", "tilt_deg", "energy_J"};

bool is_one_of(const std::string& name, const auto& list) {
  return std::find(std::begin(list), std::end(list), name) != std::end(list);
}

// A quantity of a pulse's results (computed, or read from the evaluation cache).
double result_value(const std::map<std::string, double>& r, const std::string& name) {
  const auto it = r.find(name);
  if (it == r.end())
    throw std::runtime_error("the pulse's results have no value '" + name +
                             "' (an evaluation-cache entry without it is damaged: delete the entry, or "
                             "rerun with \"cache\": false)");
  return it->second;
}

// The geometry a case flies: the vehicle file's section (its defaults filled in) with the case's
// overrides.
json complete_geometry(const json& file_section, const json& overrides) {
  json g = file_section;
  for (const auto& [k, v] : overrides.items()) g[k] = v;
  return g;
}

double magnitude_or_one(double v) {
  return std::abs(v) > 0 ? std::abs(v) : 1.0;
}

}  // namespace

const std::vector<std::string>& DesignSpace::quantities() {
  static const std::vector<std::string> names = [] {
    // The names the summary of any pulse has: those of a default case and an empty result.
    std::vector<std::string> out;
    for_each_pulse_number(pulse_summary(PulseCase{}, coupling::PulseResult{}),
                          [&](const std::string& n, double) { out.push_back(n); });
    return out;
  }();
  return names;
}

DesignSpace::DesignSpace(const json& p, const std::string& source) {
  reference_case_ = p.at("pulse");
  const VehicleFile file =
      load_at_field("/pulse/vehicle", [&] { return load_vehicle_parameter(reference_case_); });
  // The file's section with every length written out (absent fields take the geometry's defaults).
  const vehicle::LightcraftGeometry defaults;
  const json section = file.document.value("geometry", json::object());
  file_geometry_ = {{"focal_ring_radius_m", defaults.focal_ring_radius_m},
                    {"focal_length_m", defaults.focal_length_m},
                    {"shroud_inner_radius_m", defaults.shroud_inner_radius_m},
                    {"shroud_outer_radius_m", defaults.shroud_outer_radius_m},
                    {"shroud_aft_station_m", defaults.shroud_aft_station_m},
                    {"shroud_fore_station_m", defaults.shroud_fore_station_m},
                    {"forebody_base_radius_m", defaults.forebody_base_radius_m},
                    {"nose_station_m", defaults.nose_station_m},
                    {"cg_station_m", defaults.cg_station_m}};
  for (const auto& [k, v] : section.items()) file_geometry_[k] = v;

  std::set<std::string> seen;
  const json& design = p.at("design");
  for (std::size_t i = 0; i < design.size(); ++i) {
    const std::string path = "/design/" + std::to_string(i);
    DesignVariable v{design[i].at("name").get<std::string>(), design[i].at("lower").get<double>(),
                     design[i].at("upper").get<double>()};
    // Optimizers scale x by the width: one that overflows a double (±1e308) makes every point NaN.
    if (!std::isfinite(v.upper - v.lower))
      throw InputError(source, InputIssue{path, "bounds whose width upper - lower is a finite number",
                                          fmt::format("[{}, {}]", v.lower, v.upper)});
    if (!(v.lower < v.upper))
      throw InputError(source, InputIssue{path + "/upper", fmt::format("a bound above lower ({})", v.lower),
                                          fmt::format("{}", v.upper)});
    if (!seen.insert(v.name).second)
      throw InputError(source, InputIssue{path + "/name", "each variable once", "'" + v.name + "' again"});
    if (v.name == "tilt_deg" && (v.lower < 0 || v.upper > 80))
      throw InputError(source, InputIssue{path, "tilt bounds within [0, 80] deg",
                                          fmt::format("[{}, {}]", v.lower, v.upper)});
    if (v.name == "energy_J") {  // within the pulse case's range (single_pulse.schema.json)
      const json& range = embedded_schema("single_pulse.schema.json").at("properties").at("energy_J");
      const double lo = range.at("minimum").get<double>(), hi = range.at("maximum").get<double>();
      if (!(v.lower >= lo && v.upper <= hi))
        throw InputError(source, InputIssue{path, fmt::format("energy bounds within [{}, {}] J", lo, hi),
                                            fmt::format("[{}, {}]", v.lower, v.upper)});
    }
    variables_.push_back(v);
  }
  const bool shroud_stations = seen.count("shroud_aft_station_m") || seen.count("shroud_fore_station_m");
  if (shroud_stations && (seen.count("shroud_length_m") || seen.count("shroud_centre_station_m")))
    throw InputError(source, InputIssue{"/design", "either the shroud's stations or its length and centre",
                                        "both (they set the same lengths)"});
  if (seen.count("shroud_outer_radius_m") && seen.count("shroud_thickness_m"))
    throw InputError(source, InputIssue{"/design", "either shroud_outer_radius_m or shroud_thickness_m",
                                        "both (they set the same length)"});

  auto known = [&](const std::string& q, const std::string& path) {
    const auto& names = quantities();
    if (std::find(names.begin(), names.end(), q) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw InputError(source,
                       InputIssue{path, "a numeric result of the pulse (" + list + ")", "'" + q + "'"});
    }
  };
  const json& o = p.at("objective");
  objective_quantity_ = o.at("quantity").get<std::string>();
  known(objective_quantity_, "/objective/quantity");
  maximize_ = o.at("goal") == "maximize";
  objective_absolute_ = o.value("absolute", false);
  objective_scale_ = o.value("scale", 0.0);
  constraint_specs_ = p.value("constraints", json::array());
  for (std::size_t j = 0; j < constraint_specs_.size(); ++j) {
    const json& c = constraint_specs_[j];
    const std::string path = "/constraints/" + std::to_string(j);
    known(c.at("quantity").get<std::string>(), path + "/quantity");
    int bounds = 0;
    for (const char* k : {"min", "max", "min_fraction_of_reference", "max_fraction_of_reference"})
      bounds += c.contains(k);
    if (bounds != 1)
      throw InputError(source, InputIssue{path,
                                          "exactly one of min, max, min_fraction_of_reference, "
                                          "max_fraction_of_reference",
                                          std::to_string(bounds) + " of them"});
  }
}

opt::Vector DesignSpace::lower() const {
  opt::Vector v;
  for (const auto& d : variables_) v.push_back(d.lower);
  return v;
}

opt::Vector DesignSpace::upper() const {
  opt::Vector v;
  for (const auto& d : variables_) v.push_back(d.upper);
  return v;
}

json DesignSpace::case_at(const opt::Vector& x) const {
  json c = reference_case_;
  json g = complete_geometry(file_geometry_, reference_case_.value("geometry", json::object()));
  const double aft0 = g.at("shroud_aft_station_m").get<double>(),
               fore0 = g.at("shroud_fore_station_m").get<double>();
  double length = fore0 - aft0, centre = 0.5 * (fore0 + aft0);
  bool move_shroud = false;
  for (std::size_t i = 0; i < variables_.size(); ++i) {
    const std::string& n = variables_[i].name;
    if (is_one_of(n, kCaseKeys))
      c[n] = x[i];
    else if (is_one_of(n, kGeometryKeys))
      g[n] = x[i];
  }
  for (std::size_t i = 0; i < variables_.size(); ++i) {
    const std::string& n = variables_[i].name;
    if (n == "shroud_thickness_m")
      g["shroud_outer_radius_m"] = g.at("shroud_inner_radius_m").get<double>() + x[i];
    if (n == "shroud_length_m") length = x[i], move_shroud = true;
    if (n == "shroud_centre_station_m") centre = x[i], move_shroud = true;
  }
  if (move_shroud) {
    g["shroud_aft_station_m"] = centre - 0.5 * length;
    g["shroud_fore_station_m"] = centre + 0.5 * length;
  }
  c["geometry"] = g;
  return c;
}

opt::Vector DesignSpace::reference_point(double reference_energy_J) const {
  const json g = complete_geometry(file_geometry_, reference_case_.value("geometry", json::object()));
  opt::Vector x;
  for (const auto& v : variables_) {
    const std::string& n = v.name;
    if (n == "energy_J")
      x.push_back(reference_case_.value("energy_J", reference_energy_J));
    else if (is_one_of(n, kCaseKeys))
      x.push_back(reference_case_.value(n, 0.0));
    else if (is_one_of(n, kGeometryKeys))
      x.push_back(g.at(n).get<double>());
    else if (n == "shroud_thickness_m")
      x.push_back(g.at("shroud_outer_radius_m").get<double>() - g.at("shroud_inner_radius_m").get<double>());
    else if (n == "shroud_length_m")
      x.push_back(g.at("shroud_fore_station_m").get<double>() - g.at("shroud_aft_station_m").get<double>());
    else  // shroud_centre_station_m
      x.push_back(0.5 *
                  (g.at("shroud_fore_station_m").get<double>() + g.at("shroud_aft_station_m").get<double>()));
  }
  return x;
}

void DesignSpace::set_reference(const std::map<std::string, double>& ref) {
  const double q_obj = result_value(ref, objective_quantity_);
  if (objective_scale_ <= 0) objective_scale_ = magnitude_or_one(q_obj);
  constraints_.clear();
  for (const auto& c : constraint_specs_) {
    DesignConstraint d;
    d.quantity = c.at("quantity").get<std::string>();
    d.absolute = c.value("absolute", false);
    double q_ref = result_value(ref, d.quantity);
    if (d.absolute) q_ref = std::abs(q_ref);
    if (c.contains("min")) d.bound = c.at("min").get<double>();
    if (c.contains("max")) d.bound = c.at("max").get<double>(), d.lower_bound = false;
    if (c.contains("min_fraction_of_reference"))
      d.bound = c.at("min_fraction_of_reference").get<double>() * q_ref;
    if (c.contains("max_fraction_of_reference"))
      d.bound = c.at("max_fraction_of_reference").get<double>() * q_ref, d.lower_bound = false;
    d.scale = std::abs(d.bound) > 0 ? std::abs(d.bound) : magnitude_or_one(q_ref);
    constraints_.push_back(d);
  }
}

DesignValues DesignSpace::values(const std::map<std::string, double>& r) const {
  DesignValues v;
  v.quantity = result_value(r, objective_quantity_);
  const double q = objective_absolute_ ? std::abs(v.quantity) : v.quantity;
  v.objective = (maximize_ ? -q : q) / objective_scale_;
  for (const auto& c : constraints_) {
    double qc = result_value(r, c.quantity);
    if (c.absolute) qc = std::abs(qc);
    const double g = (c.lower_bound ? c.bound - qc : qc - c.bound) / c.scale;
    v.constraints.push_back(g);
    v.violation = std::max(v.violation, g);
  }
  return v;
}

std::string design_geometry_problem(const json& g) {
  const double aft = g.at("shroud_aft_station_m").get<double>(),
               fore = g.at("shroud_fore_station_m").get<double>();
  if (!(aft < 0.0 && fore > 0.0))
    return fmt::format(
        "the shroud (stations {} to {} m) misses the focal ring at station 0: the blast would not "
        "be enclosed",
        aft, fore);
  return "";
}

}  // namespace beamride::studies

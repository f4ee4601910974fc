#include "studies/kinds/aero/aero_case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "core/dynamics/atmosphere.hpp"
#include "core/vehicle/scaling.hpp"
#include "studies/contract/params.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"
#include "studies/files/memory.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"
#include "studies/files/vehicle_geometry.hpp"
#include "studies/kinds/flow_block.hpp"

namespace beamride::studies {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<double> number_or_list(const nlohmann::json& v) {
  if (v.is_array()) return v.get<std::vector<double>>();
  return {v.get<double>()};
}
}  // namespace

coupling::AeroSetup AeroCase::point(double m, double alpha) const {
  coupling::AeroSetup s = base;
  s.mach = m;
  s.alpha_rad = alpha * kDeg;
  return s;
}

AeroParams AeroParams::from_json(const nlohmann::json& p) {
  AeroParams r;
  read(p, "vehicle", r.vehicle);
  read(p, "mass_kg", r.mass_kg);
  read(p, "mach", r.mach);
  read(p, "alpha_deg", r.alpha_deg);
  read(p, "table_mach", r.table_mach);
  read(p, "resolution", r.resolution);
  read(p, "altitude_m", r.altitude_m);
  const nlohmann::json domain = p.value("domain", nlohmann::json::object());
  read(domain, "lateral", r.domain_lateral);
  read(domain, "upstream", r.domain_upstream);
  read(domain, "downstream", r.domain_downstream);
  read(p, "symmetry_plane", r.symmetry_plane);
  read(p, "mode", r.mode);
  read(p, "viscous", r.viscous);
  read(p, "turbulence", r.turbulence);
  read(p, "flux", r.flux);
  read(p, "walls", r.walls);
  read(p, "reconstruction", r.reconstruction);
  read(p, "threads", r.threads);
  read(p, "method", r.method);
  read(p, "duration_lengths", r.duration_lengths);
  read(p, "average_lengths", r.average_lengths);
  read(p, "cfl", r.cfl);
  read(p, "steady_tolerance", r.steady_tolerance);
  read(p, "steady_max_iterations", r.steady_max_iterations);
  read(p, "average_iterations", r.average_iterations);
  read(p, "max_memory_GB", r.max_memory_GB);
  read(p, "max_steps", r.max_steps);
  read(p, "history_every", r.history_every);
  return r;
}

AeroCase aero_case_from_params(const nlohmann::json& params, const std::string& source) {
  const AeroParams p = AeroParams::from_json(params);
  AeroCase c;
  c.file = load_vehicle_parameter(params);
  c.vehicle_name = p.vehicle;
  coupling::AeroSetup& s = c.base;
  s.vehicle = c.file.vehicle;
  if (p.mass_kg) s.vehicle = vehicle::scaled_vehicle(c.file.vehicle, *p.mass_kg, c.file.vehicle.scaling);
  s.geometry = load_at_field("/vehicle", [&] { return load_geometry(c.file, s.vehicle.reference_radius_m); });
  c.mach = number_or_list(p.mach);
  c.alpha_deg = number_or_list(p.alpha_deg);
  std::sort(c.mach.begin(), c.mach.end());
  std::sort(c.alpha_deg.begin(), c.alpha_deg.end());
  c.table_mach = p.table_mach.value_or(c.mach.front());
  if (std::find(c.mach.begin(), c.mach.end(), c.table_mach) == c.mach.end())
    throw InputError(source, InputIssue{"/table_mach", "one of mach", fmt::format("{}", c.table_mach)});
  if (p.resolution.is_string()) {
    c.resolution = p.resolution.get<std::string>();
    s.cells_per_radius = coupling::cells_per_radius(c.resolution);
  } else {
    s.cells_per_radius = p.resolution.get<int>();
    c.resolution = std::to_string(s.cells_per_radius);
  }
  const dynamics::AtmosphereState air = dynamics::ussa1976(p.altitude_m);
  s.ambient_density_kgm3 = air.density_kgm3;
  s.ambient_pressure_Pa = air.pressure_Pa;
  s.margins = {p.domain_lateral.value_or(s.margins.lateral), p.domain_upstream.value_or(s.margins.upstream),
               p.domain_downstream.value_or(s.margins.downstream)};
  s.symmetry_plane = p.symmetry_plane;
  // one discretisation for every point: axisymmetric only when every angle is 0
  const bool all_zero = c.alpha_deg.back() == 0.0;
  if (p.mode == "axisymmetric" && !all_zero)
    throw InputError(source,
                     InputIssue{"/mode", "3d or auto when an angle of attack is not 0", "axisymmetric"});
  s.mode = p.mode == "3d" || (p.mode == "auto" && !all_zero) ? coupling::PulseMode::three_d
                                                             : coupling::PulseMode::axisymmetric;
  s.viscous = p.viscous;
  s.turbulence = p.turbulence == "spalart-allmaras";
  if (!s.viscous && s.turbulence)
    throw InputError(source, InputIssue{"/turbulence", "none unless viscous is true", "spalart-allmaras"});
  s.solver.flux = cfd::parse_flux(p.flux);
  s.solver.reconstruction = cfd::parse_reconstruction(p.reconstruction);
  s.solver.threads = p.threads;
  s.solver.walls = parse_case_walls(p.walls, s.viscous, source);
  s.method = coupling::aero_method_from_string(p.method);
  s.duration_lengths = p.duration_lengths.value_or(s.duration_lengths);
  s.average_lengths = p.average_lengths.value_or(s.average_lengths);
  if (!(s.average_lengths < s.duration_lengths))
    throw InputError(source, InputIssue{"/average_lengths",
                                        fmt::format("less than duration_lengths ({})", s.duration_lengths),
                                        fmt::format("{}", s.average_lengths)});
  s.steady.cfl = p.cfl.value_or(s.steady.cfl);
  s.steady.cfl_start = std::min(s.steady.cfl_start, s.steady.cfl);
  s.steady.tolerance = p.steady_tolerance.value_or(s.steady.tolerance);
  s.steady.max_iterations = p.steady_max_iterations.value_or(s.steady.max_iterations);
  s.average_iterations = p.average_iterations.value_or(s.average_iterations);
  s.max_steps = p.max_steps.value_or(s.max_steps);
  s.max_memory_bytes = case_memory_limit_bytes(
      p.max_memory_GB ? std::optional<double>(*p.max_memory_GB * 1e9) : std::nullopt, s.max_memory_bytes,
      source, "/max_memory_GB", p.max_memory_GB ? params.at("max_memory_GB").dump() + " GB" : "");
  c.history_every = p.history_every;
  s.steady.history_every = 1;  // every iterate's loads feed the average; history_every thins what is recorded
  // every point has the same block (its mode is the case's, its box does not depend on the stream)
  coupling::PulseEstimate e;
  try {
    e = coupling::estimate_aero(c.point(c.mach.front(), c.alpha_deg.back()));
  } catch (const std::invalid_argument& err) {
    throw InputError(source, InputIssue{"", "a consistent aero case", err.what()});
  }
  // the lowest Mach number's flow takes the most steps
  const coupling::AeroSetup slowest = c.point(c.mach.front(), c.alpha_deg.back());
  // max_steps bounds the time-accurate march; a steady one has steady_max_iterations
  const long max_steps = s.method == coupling::AeroMethod::steady ? LONG_MAX : s.max_steps;
  check_flow_cost(e, coupling::minimum_aero_steps(slowest, e), max_steps,
                  s.method == coupling::AeroMethod::steady
                      ? fmt::format("steady_max_iterations {}", s.steady.max_iterations)
                      : fmt::format("duration_lengths {} x L/V at mach {} over a step of at most cfl {} x dx "
                                    "{:.3g} m / (V + c0)",
                                    s.duration_lengths, c.mach.front(), s.solver.cfl, e.spacing_m),
                  source);
  return c;
}

AeroCase load_aero_case(const std::string& path) {
  const nlohmann::json doc = load_json_file(path);
  validate_or_throw(embedded_schema("aero.schema.json"), doc, path);
  return aero_case_from_params(doc, path);
}

nlohmann::json aero_summary(const AeroCase& c, double mach, double alpha_deg, const coupling::AeroResult& r) {
  nlohmann::json j;
  j["vehicle"] = c.vehicle_name;
  j["mach"] = mach;
  j["alpha_deg"] = alpha_deg;
  j["resolution"] = c.resolution;
  j["cells_per_radius"] = c.base.cells_per_radius;
  j["mode"] = coupling::to_string(r.grid.mode);
  j["method"] = coupling::to_string(c.base.method);
  j["viscous"] = c.base.viscous ? 1 : 0;
  j["turbulence"] = c.base.turbulence ? "spalart-allmaras" : "none";
  j["CD"] = r.mean.drag;
  j["CL"] = r.mean.lift;
  j["CA"] = r.mean.axial;
  j["CN"] = r.mean.normal;
  j["Cm"] = r.mean.pitching_moment;
  j["CD_band"] = r.spread.drag;
  j["CL_band"] = r.spread.lift;
  j["CN_band"] = r.spread.normal;
  j["Cm_band"] = r.spread.pitching_moment;
  j["CD_last"] = r.last.drag;
  j["CN_last"] = r.last.normal;
  j["Cm_last"] = r.last.pitching_moment;
  j["averaged_iterations"] = r.averaged_iterations;
  if (c.base.method == coupling::AeroMethod::time_accurate) {
    j["averaged_time_s"] = r.averaged_time_s;
    j["steps"] = r.steps;
    j["flow_time_s"] = r.time_s;
    j["reached_end"] = r.reached_end ? 1 : 0;
  }
  j["force_N"] = {r.force_N.x(), r.force_N.y(), r.force_N.z()};
  j["moment_Nm"] = {r.moment_Nm.x(), r.moment_Nm.y(), r.moment_Nm.z()};
  j["speed_mps"] = r.speed_mps;
  j["dynamic_pressure_Pa"] = r.dynamic_pressure_Pa;
  j["reynolds"] = r.reynolds;
  j["reference_area_m2"] = r.reference_area_m2;
  j["reference_length_m"] = r.reference_length_m;
  j["ambient_density_kgm3"] = c.base.ambient_density_kgm3;
  j["ambient_pressure_Pa"] = c.base.ambient_pressure_Pa;
  if (c.base.method == coupling::AeroMethod::steady) {
    j["converged"] = r.march.converged ? 1 : 0;
    j["iterations"] = r.march.iterations;
    j["rejected_iterations"] = r.march.rejected;
    j["residual_drop"] = r.march.drop;
  } else {
    j["converged"] = 0;  // a time average, not a steady state
  }
  j["cells"] = r.grid.cell_count;
  j["grid"] = {r.grid.cells[0], r.grid.cells[1], r.grid.cells[2]};
  j["spacing_m"] = r.grid.spacing_m;
  j["solid_cells"] = r.solid_cells;
  j["wall_faces"] = r.wall_faces;
  j["walls"] = c.base.solver.walls == cfd::WallModel::cut_cell ? "cut_cell" : "staircase";
  j["cut_cells"] = r.cut_cells;
  j["threads"] = r.threads;
  j["wall_s"] = r.wall_s;
  j["cell_updates_per_s"] = r.cell_updates_per_s;
  return j;
}

AeroPoint aero_point(const nlohmann::json& s) {
  AeroPoint a;
  a.mach = s.at("mach").get<double>();
  a.alpha_deg = s.at("alpha_deg").get<double>();
  a.drag = s.at("CD").get<double>();
  a.lift = s.at("CL").get<double>();
  a.axial = s.at("CA").get<double>();
  a.normal = s.at("CN").get<double>();
  a.pitching_moment = s.at("Cm").get<double>();
  a.drag_band = s.at("CD_band").get<double>();
  a.pitching_moment_band = s.at("Cm_band").get<double>();
  a.converged = s.at("converged").get<double>() != 0.0;
  return a;
}

nlohmann::json aero_tables(const std::vector<AeroPoint>& points, double table_mach) {
  std::vector<AeroPoint> at;
  for (const AeroPoint& p : points)
    if (p.mach == table_mach) at.push_back(p);
  if (at.empty())
    throw InputError("aero tables", InputIssue{"/table_mach", "a Mach number with computed points",
                                               fmt::format("{}", table_mach)});
  std::sort(at.begin(), at.end(),
            [](const AeroPoint& a, const AeroPoint& b) { return a.alpha_deg < b.alpha_deg; });
  const double cd = at.front().drag;
  nlohmann::json alpha = nlohmann::json::array(), cn = nlohmann::json::array(), cm = nlohmann::json::array();
  for (const AeroPoint& p : at) {
    alpha.push_back(p.alpha_deg);
    cn.push_back(p.normal - cd * std::sin(p.alpha_deg * kDeg));
    cm.push_back(p.pitching_moment);
  }
  return {{"drag_coefficient", cd},
          {"aerodynamics", {{"alpha_deg", alpha}, {"normal_force", cn}, {"pitching_moment", cm}}}};
}

nlohmann::json vehicle_with_tables(const VehicleFile& file, const nlohmann::json& tables,
                                   const std::string& basis) {
  nlohmann::json v = file.document;
  v["drag_coefficient"] = tables.at("drag_coefficient");
  v["aerodynamics"] = tables.at("aerodynamics");
  v["basis"]["drag_coefficient"] = basis + "; C_D at the smallest angle of attack";
  v["basis"]["aerodynamics"] =
      basis + "; normal_force = C_N(alpha) - C_D sin(alpha) (the flight adds the drag along the velocity)";
  return v;
}

std::string aero_points_csv(const std::vector<AeroPoint>& points) {
  std::string out = "mach,alpha_deg,CD,CL,CA,CN,Cm,CD_band,Cm_band,converged\n";
  for (const AeroPoint& p : points)
    out += fmt::format("{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.3g},{:.3g},{}\n", p.mach, p.alpha_deg,
                       p.drag, p.lift, p.axial, p.normal, p.pitching_moment, p.drag_band,
                       p.pitching_moment_band, p.converged ? 1 : 0);
  return out;
}

nlohmann::json aero_physics_key(const nlohmann::json& params) {
  static const std::set<std::string> controls = {"resolution",    "threads",       "max_steps",
                                                 "max_memory_GB", "history_every", "table_mach"};
  const nlohmann::json& props = embedded_schema("aero.schema.json").at("properties");
  nlohmann::json key = nlohmann::json::object();
  for (const auto& [name, prop] : props.items()) {
    if (controls.count(name)) continue;
    if (name == "domain") {
      nlohmann::json margins = nlohmann::json::object();
      const nlohmann::json given = params.value("domain", nlohmann::json::object());
      for (const auto& [m, mp] : prop.at("properties").items())
        margins[m] = given.contains(m) ? given.at(m) : mp.value("default", nlohmann::json());
      key[name] = margins;
      continue;
    }
    key[name] = params.contains(name) ? params.at(name) : prop.value("default", nlohmann::json());
  }
  for (const char* list : {"mach", "alpha_deg"})
    if (key[list].is_array() && key[list].size() == 1) key[list] = key[list][0];
  return key;
}

}  // namespace beamride::studies

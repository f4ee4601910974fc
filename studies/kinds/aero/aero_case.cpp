#include "studies/kinds/aero/aero_case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <numbers>

#include "core/dynamics/atmosphere.hpp"
#include "core/vehicle/scaling.hpp"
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

AeroCase aero_case_from_params(const nlohmann::json& p, const std::string& source) {
  AeroCase c;
  c.file = load_vehicle_parameter(p);
  c.vehicle_name = p.at("vehicle").get<std::string>();
  coupling::AeroSetup& s = c.base;
  s.vehicle = c.file.vehicle;
  if (p.contains("mass_kg"))
    s.vehicle =
        vehicle::scaled_vehicle(c.file.vehicle, p.at("mass_kg").get<double>(), c.file.vehicle.scaling);
  s.geometry = load_at_field("/vehicle", [&] { return load_geometry(c.file, s.vehicle.reference_radius_m); });
  c.mach = number_or_list(p.at("mach"));
  c.alpha_deg = number_or_list(p.at("alpha_deg"));
  std::sort(c.mach.begin(), c.mach.end());
  std::sort(c.alpha_deg.begin(), c.alpha_deg.end());
  c.table_mach = p.value("table_mach", c.mach.front());
  if (std::find(c.mach.begin(), c.mach.end(), c.table_mach) == c.mach.end())
    throw InputError(source, InputIssue{"/table_mach", "one of mach", fmt::format("{}", c.table_mach)});
  const nlohmann::json res = p.value("resolution", nlohmann::json(8));
  if (res.is_string()) {
    c.resolution = res.get<std::string>();
    s.cells_per_radius = coupling::cells_per_radius(c.resolution);
  } else {
    s.cells_per_radius = res.get<int>();
    c.resolution = std::to_string(s.cells_per_radius);
  }
  const dynamics::AtmosphereState air = dynamics::ussa1976(p.value("altitude_m", 0.0));
  s.ambient_density_kgm3 = air.density_kgm3;
  s.ambient_pressure_Pa = air.pressure_Pa;
  if (p.contains("domain")) {
    const auto& d = p.at("domain");
    s.margins = {d.value("lateral", s.margins.lateral), d.value("upstream", s.margins.upstream),
                 d.value("downstream", s.margins.downstream)};
  }
  s.symmetry_plane = p.value("symmetry_plane", true);
  // one discretisation for every point: axisymmetric only when every angle is 0
  const bool all_zero = c.alpha_deg.back() == 0.0;
  const std::string mode = p.value("mode", std::string("auto"));
  if (mode == "axisymmetric" && !all_zero)
    throw InputError(source,
                     InputIssue{"/mode", "3d or auto when an angle of attack is not 0", "axisymmetric"});
  s.mode = mode == "3d" || (mode == "auto" && !all_zero) ? coupling::PulseMode::three_d
                                                         : coupling::PulseMode::axisymmetric;
  s.viscous = p.value("viscous", false);
  s.turbulence = p.value("turbulence", std::string("none")) == "spalart-allmaras";
  if (!s.viscous && s.turbulence)
    throw InputError(source, InputIssue{"/turbulence", "none unless viscous is true", "spalart-allmaras"});
  s.solver.flux = cfd::parse_flux(p.value("flux", std::string("ausmdv")));
  s.solver.reconstruction =
      cfd::parse_reconstruction(p.value("reconstruction", std::string("muscl-characteristic")));
  s.solver.threads = p.value("threads", 0);
  s.method = coupling::aero_method_from_string(p.value("method", std::string("time-accurate")));
  s.duration_lengths = p.value("duration_lengths", s.duration_lengths);
  s.average_lengths = p.value("average_lengths", s.average_lengths);
  if (!(s.average_lengths < s.duration_lengths))
    throw InputError(source, InputIssue{"/average_lengths",
                                        fmt::format("less than duration_lengths ({})", s.duration_lengths),
                                        fmt::format("{}", s.average_lengths)});
  s.steady.cfl = p.value("cfl", s.steady.cfl);
  s.steady.cfl_start = std::min(s.steady.cfl_start, s.steady.cfl);
  s.steady.tolerance = p.value("steady_tolerance", s.steady.tolerance);
  s.steady.max_iterations = p.value("steady_max_iterations", s.steady.max_iterations);
  s.average_iterations = p.value("average_iterations", s.average_iterations);
  s.max_steps = p.value("max_steps", s.max_steps);
  s.max_memory_bytes = case_memory_limit_bytes(
      p.contains("max_memory_GB") ? std::optional<double>(p.at("max_memory_GB").get<double>() * 1e9)
                                  : std::nullopt,
      s.max_memory_bytes, source, "/max_memory_GB",
      p.contains("max_memory_GB") ? p.at("max_memory_GB").dump() + " GB" : "");
  c.history_every = p.value("history_every", 10);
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

}  // namespace beamride::studies

#include "studies/kinds/single_pulse/pulse_case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <ostream>
#include <stdexcept>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/coupling/wall_profile.hpp"
#include "core/dynamics/atmosphere.hpp"
#include "core/optics/ray_tracer.hpp"
#include "core/vehicle/scaling.hpp"
#include "studies/cfd/cfd_case.hpp"
#include "studies/contract/kind.hpp"
#include "studies/contract/params.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/memory.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"
#include "studies/files/vehicle_file.hpp"
#include "studies/files/vehicle_geometry.hpp"
#include "studies/kinds/flow_block.hpp"

namespace beamride::studies {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

nlohmann::json vec(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}
}  // namespace

PulseParams PulseParams::from_json(const nlohmann::json& p) {
  PulseParams r;
  read(p, "vehicle", r.vehicle);
  read(p, "mass_kg", r.mass_kg);
  read(p, "inertia_exponent", r.inertia_exponent);
  read(p, "geometry", r.geometry);
  read(p, "energy_J", r.energy_J);
  read(p, "beam_profile", r.beam_profile);
  read(p, "beam_radius_m", r.beam_radius_m);
  read(p, "offset_y_m", r.offset_y_m);
  read(p, "offset_z_m", r.offset_z_m);
  read(p, "tilt_deg", r.tilt_deg);
  read(p, "resolution", r.resolution);
  read(p, "source", r.source);
  read(p, "source_width_m", r.source_width_m);
  read(p, "mode", r.mode);
  read(p, "symmetry_plane", r.symmetry_plane);
  read(p, "altitude_m", r.altitude_m);
  read(p, "gravity", r.gravity);
  read(p, "spin_coupling", r.spin_coupling);
  read(p, "rotation_feedback", r.rotation_feedback);
  const nlohmann::json domain = p.value("domain", nlohmann::json::object());
  read(domain, "lateral", r.domain_lateral);
  read(domain, "aft", r.domain_aft);
  read(domain, "fore", r.domain_fore);
  read(p, "flux", r.flux);
  read(p, "reconstruction", r.reconstruction);
  read(p, "time", r.time);
  read(p, "walls", r.walls);
  read(p, "redistribution", r.redistribution);
  read(p, "cfl", r.cfl);
  read(p, "threads", r.threads);
  read(p, "viscous", r.viscous);
  read(p, "turbulence", r.turbulence);
  read(p, "steady_initial", r.steady_initial);
  read(p, "steady_tolerance", r.steady_tolerance);
  read(p, "steady_max_iterations", r.steady_max_iterations);
  read(p, "rings", r.rings);
  read(p, "azimuths", r.azimuths);
  read(p, "end_force_fraction", r.end_force_fraction);
  read(p, "end_quiet_tstar", r.end_quiet_tstar);
  read(p, "max_tstar", r.max_tstar);
  read(p, "max_memory_GB", r.max_memory_GB);
  read(p, "max_steps", r.max_steps);
  read(p, "history_every", r.history_every);
  read(p, "wall_bins", r.wall_bins);
  read(p, "compare_map", r.compare_map);
  if (p.contains("refinement")) r.refinement = p["refinement"];
  return r;
}

nlohmann::json pulse_physics_key(const nlohmann::json& params) {
  const PulseParams p = PulseParams::from_json(params);
  const auto opt = [](const auto& v) -> nlohmann::json {
    if (v) return *v;
    return nullptr;
  };
  // the schema's defaults of the margins (single_pulse.schema.json, "domain")
  const nlohmann::json& margins =
      embedded_schema("single_pulse.schema.json").at("properties").at("domain").at("properties");
  const nlohmann::json& props = embedded_schema("single_pulse.schema.json").at("properties");
  const auto or_default = [&](const auto& v, const char* name) -> nlohmann::json {
    if (v) return *v;
    return props.at(name).at("default");
  };
  const auto margin = [&](const std::optional<double>& v, const char* name) {
    return v ? *v : margins.at(name).at("default").get<double>();
  };
  return {{"vehicle", p.vehicle},
          {"mass_kg", opt(p.mass_kg)},
          {"energy_J", opt(p.energy_J)},
          {"beam_radius_m", opt(p.beam_radius_m)},
          {"inertia_exponent", opt(p.inertia_exponent)},
          {"geometry", opt(p.geometry)},
          {"beam_profile", opt(p.beam_profile)},
          {"offset_y_m", p.offset_y_m},
          {"offset_z_m", p.offset_z_m},
          {"tilt_deg", p.tilt_deg},
          {"source", p.source},
          {"mode", p.mode},
          {"source_width_m", opt(p.source_width_m)},
          {"symmetry_plane", p.symmetry_plane},
          {"gravity", p.gravity},
          {"spin_coupling", p.spin_coupling},
          {"rotation_feedback", p.rotation_feedback},
          {"altitude_m", p.altitude_m},
          {"domain",
           {{"lateral", margin(p.domain_lateral, "lateral")},
            {"aft", margin(p.domain_aft, "aft")},
            {"fore", margin(p.domain_fore, "fore")}}},
          {"flux", p.flux},
          {"reconstruction", p.reconstruction},
          {"time", p.time},
          {"walls", p.walls},
          {"redistribution", p.redistribution},
          {"cfl", p.cfl},
          {"viscous", p.viscous},
          {"steady_initial", p.steady_initial},
          {"turbulence", p.turbulence},
          {"steady_tolerance", or_default(p.steady_tolerance, "steady_tolerance")},
          {"steady_max_iterations", or_default(p.steady_max_iterations, "steady_max_iterations")},
          {"rings", p.rings},
          {"azimuths", p.azimuths},
          {"end_force_fraction", p.end_force_fraction},
          {"end_quiet_tstar", p.end_quiet_tstar},
          {"max_tstar", p.max_tstar}};
}

namespace {
// The case's `refinement` (the cfd case's fields, refinement_levels; `patch` by default
// coupling::default_patch), refused with what the forest does not build: staircase walls and viscous
// flow (and with it the steady initial flow).
coupling::PulseRefinement pulse_refinement(const nlohmann::json& r, const coupling::PulseSetup& s,
                                           const PulseParams& p, const std::string& source) {
  std::vector<InputIssue> issues;
  cfd::AmrOptions a;
  refinement_levels(r, a, issues);
  const double radius = s.vehicle.reference_radius_m;
  refinement_far_field(r, "distance_radii", radius, a, issues);
  if (s.solver.walls != cfd::WallModel::cut_cell)
    issues.push_back({"/walls", "cut_cell with refinement (the forest's body has cut-cell walls only)",
                      "'" + p.walls + "'"});
  if (s.viscous)
    issues.push_back({"/viscous", "false with refinement (viscous terms are not built on patches)", "true"});
  if (!issues.empty()) throw InputError(source, issues);
  coupling::PulseRefinement out;
  out.min_level = a.min_level, out.max_level = a.max_level;
  out.patch = r.contains("patch") ? a.patch : coupling::default_patch(s.cells_per_radius);
  out.threshold = a.threshold, out.coarsen_fraction = a.coarsen_fraction, out.regrid_every = a.regrid_every;
  out.far_distance_radii = a.far_distance / radius, out.far_levels = a.far_levels;
  return out;
}
}  // namespace

PulseCase pulse_case_from_params(const nlohmann::json& params, const std::string& source) {
  const PulseParams p = PulseParams::from_json(params);
  const VehicleFile file = load_vehicle_parameter(params);
  PulseCase c;
  coupling::PulseSetup& s = c.setup;
  c.vehicle_name = p.vehicle;
  c.source = source;
  s.vehicle = file.vehicle;
  vehicle::ScalingExponents exponents = file.vehicle.scaling;
  exponents.inertia = p.inertia_exponent.value_or(exponents.inertia);
  if (p.mass_kg) s.vehicle = vehicle::scaled_vehicle(file.vehicle, *p.mass_kg, exponents);
  s.vehicle.scaling = exponents;
  if (p.geometry) {
    // The file's section with the case's overrides, checked as one geometry at the case's /geometry.
    nlohmann::json g = file.document.value("geometry", nlohmann::json::object());
    load_at_field("/vehicle", [&] { return geometry_from_json(g, file.path); });
    for (const auto& [key, value] : p.geometry->items()) g[key] = value;
    s.geometry =
        geometry_from_json(g, source).scaled(s.vehicle.reference_radius_m / file.vehicle.reference_radius_m);
  } else {
    s.geometry = load_at_field("/vehicle", [&] { return load_geometry(file, s.vehicle.reference_radius_m); });
  }
  if (p.energy_J) s.vehicle.pulse.energy_J = *p.energy_J;
  if (p.beam_profile)
    s.vehicle.beam.profile =
        *p.beam_profile == "gaussian" ? vehicle::BeamProfile::gaussian : vehicle::BeamProfile::uniform;
  if (p.beam_radius_m) s.vehicle.beam.radius_m = *p.beam_radius_m;
  s.placement = {p.offset_y_m, p.offset_z_m, p.tilt_deg * kDeg};
  if (p.resolution.is_string()) {
    c.resolution = p.resolution.get<std::string>();
    s.cells_per_radius = coupling::cells_per_radius(c.resolution);
  } else {
    s.cells_per_radius = p.resolution.get<int>();
    c.resolution = std::to_string(s.cells_per_radius);
  }
  s.source = coupling::source_model_from_string(p.source);
  if (p.source_width_m) {
    const double h = s.vehicle.reference_radius_m / s.cells_per_radius;
    if (!(*p.source_width_m >= h))
      throw InputError(
          source, InputIssue{"/source_width_m",
                             fmt::format("at least the cell size, {:.4g} m (the reference radius "
                                         "{:.4g} m over {} cells: resolution {})",
                                         h, s.vehicle.reference_radius_m, s.cells_per_radius, c.resolution),
                             fmt::format("{:.4g} m", *p.source_width_m)});
    s.source_width_m = *p.source_width_m;
  }
  s.mode = coupling::pulse_mode_from_string(p.mode);
  s.symmetry_plane = p.symmetry_plane;
  const dynamics::AtmosphereState air = dynamics::ussa1976(p.altitude_m);
  s.ambient_density_kgm3 = air.density_kgm3;
  s.ambient_pressure_Pa = air.pressure_Pa;
  s.gravity = p.gravity;
  s.spin_coupling = p.spin_coupling;
  s.rotation_feedback = p.rotation_feedback;
  s.margins = {p.domain_lateral.value_or(s.margins.lateral), p.domain_aft.value_or(s.margins.aft),
               p.domain_fore.value_or(s.margins.fore)};
  s.solver.flux = cfd::parse_flux(p.flux);
  s.solver.reconstruction = cfd::parse_reconstruction(p.reconstruction);
  s.solver.time = cfd::parse_time_scheme(p.time);
  s.solver.cfl = p.cfl;
  s.solver.threads = p.threads;
  s.viscous = p.viscous;
  s.turbulence = p.turbulence == "spalart-allmaras";
  s.steady_initial = p.steady_initial;
  s.solver.walls = parse_case_walls(p.walls, s.viscous, source);
  // the small cut cells' state redistribution (the schema has checked the name)
  if (params.contains("redistribution") && s.solver.walls != cfd::WallModel::cut_cell)
    throw InputError(source, InputIssue{"/redistribution",
                                        "no redistribution unless walls is cut_cell (it acts on cut cells)",
                                        "'" + p.redistribution + "'"});
  s.solver.redistribution = cfd::parse_redistribution(p.redistribution);
  s.steady.tolerance = p.steady_tolerance.value_or(s.steady.tolerance);
  s.steady.max_iterations = p.steady_max_iterations.value_or(s.steady.max_iterations);
  if (!s.viscous && s.turbulence)
    throw InputError(source, InputIssue{"/turbulence", "none unless viscous is true", "spalart-allmaras"});
  if (!s.viscous && s.steady_initial)
    throw InputError(source, InputIssue{"/steady_initial", "false unless viscous is true", "true"});
  s.rays_rings = p.rings;
  s.rays_azimuths = p.azimuths;
  if (s.rays_azimuths % 2 != 0)
    throw InputError(
        source, InputIssue{"/azimuths", "an even number of rays per ring", std::to_string(s.rays_azimuths)});
  s.end_force_fraction = p.end_force_fraction;
  s.end_quiet_tstar = p.end_quiet_tstar;
  s.max_tstar = p.max_tstar;
  s.max_steps = p.max_steps.value_or(s.max_steps);
  s.wall_bins = p.wall_bins;
  if (!(s.max_tstar > s.end_quiet_tstar))
    throw InputError(
        source,
        InputIssue{"/max_tstar", "more than end_quiet_tstar (" + fmt::format("{}", s.end_quiet_tstar) + ")",
                   fmt::format("{}", s.max_tstar)});
  s.max_memory_bytes = case_memory_limit_bytes(
      p.max_memory_GB ? std::optional<double>(*p.max_memory_GB * 1e9) : std::nullopt, s.max_memory_bytes,
      source, "/max_memory_GB", p.max_memory_GB ? params.at("max_memory_GB").dump() + " GB" : "");
  c.history_every = p.history_every;
  c.reference_energy_J = file.vehicle.pulse.energy_J;
  c.radius_ratio = s.vehicle.reference_radius_m / file.vehicle.reference_radius_m;
  if (p.compare_map) {
    c.compare_map = *p.compare_map;
    const impulse::DataMap map =
        load_at_field("/compare_map", [&] { return load_impulse_map(c.compare_map); });
    const impulse::MapVehicle flown{s.vehicle.mass_kg, s.vehicle.pulse.energy_J, s.vehicle.reference_radius_m,
                                    s.vehicle.inertia_kgm2};
    c.map_similarity = impulse::to_string(impulse::map_similarity(map, flown));
    const impulse::DataMap scaled = impulse::scale_map(map, flown);
    c.map_increment =
        impulse::interpolate(scaled, s.placement.offset_y_m, s.placement.offset_z_m, s.placement.tilt_rad);
  }
  coupling::PulseEstimate e;
  try {
    e = coupling::estimate(s);
  } catch (const std::invalid_argument& err) {
    throw InputError(source, InputIssue{"", "a consistent pulse case", err.what()});
  }
  // The blast's strength, absorbed energy over the ambient air's in the vehicle's volume r^3: the
  // paper's pulse has 10.9 at any mass (Eqs. 14, 22 keep it); the first flow step of a much stronger
  // one fails (README, "Limits").
  const double strength = s.vehicle.pulse.absorption * s.vehicle.pulse.energy_J /
                          (s.ambient_pressure_Pa * std::pow(s.vehicle.reference_radius_m, 3));
  if (!(strength <= kMaxBlastStrength))
    throw InputError(
        source, InputIssue{params.contains("altitude_m") && !params.contains("energy_J") ? "/altitude_m"
                                                                                         : "/energy_J",
                           fmt::format("a blast of strength mu E / (p0 r^3) at most {} (energy_J "
                                       "lower, or altitude_m lower)",
                                       kMaxBlastStrength),
                           fmt::format("{:.3g} (mu E = {:.4g} J, p0 = {:.4g} Pa, r = {:.4g} m)", strength,
                                       s.vehicle.pulse.absorption * s.vehicle.pulse.energy_J,
                                       s.ambient_pressure_Pa, s.vehicle.reference_radius_m)});
  // the beam must reach the mirror (a trace of ~3,000 rays: milliseconds against the pulse's minutes)
  optics::TraceOptions topt;
  topt.absorption = s.vehicle.pulse.absorption;
  topt.pattern = {s.rays_rings, s.rays_azimuths};
  if (!(optics::trace(s.geometry, optics::BeamSpec::from_vehicle(s.vehicle), s.placement, topt).deposited_J >
        0.0))
    throw InputError(source, InputIssue{"/offset_y_m", "a beam placement whose light reaches the mirror",
                                        fmt::format("offset ({}, {}) m, tilt {} deg: no energy captured",
                                                    s.placement.offset_y_m, s.placement.offset_z_m,
                                                    s.placement.tilt_rad / kDeg)});
  if (p.refinement) {
    c.refinement = pulse_refinement(*p.refinement, s, p, source);
    e = coupling::forest_plan(s, *c.refinement);
    const cfd::AmrOptions forest = coupling::forest_options(e, *c.refinement, s.vehicle.reference_radius_m);
    std::vector<InputIssue> issues;
    check_far_field(forest, "distance_radii", s.vehicle.reference_radius_m, issues);
    if (!issues.empty()) throw InputError(source, issues);
    e.memory_bytes = double(cfd::amr_estimated_bytes(forest, 1.0));
  }
  check_flow_block_memory(e, s.max_memory_bytes, source);
  // cut-cell walls on an axisymmetric block (a plane of cells: milliseconds): a cell with fluid on both
  // sides of a wall thinner than it is refused here rather than when the pulse starts
  if (s.solver.walls == cfd::WallModel::cut_cell && e.mode == coupling::PulseMode::axisymmetric) {
    const std::size_t thin = coupling::refused_cut_cells(s, e);
    if (thin > 0)
      throw InputError(source, refused_cut_cells_issue(fmt::format(
                                   "cut_cell at {} cells per radius: {} such cells (their minor parts "
                                   "over a quarter of the cell)",
                                   s.cells_per_radius, thin)));
  }
  check_flow_cost(e, coupling::minimum_steps(s, e), s.max_steps,
                  fmt::format("max_tstar {} x t* {:.3g} s over a step of at most cfl {} x dx {:.3g} m / c0 "
                              "{:.4g} m/s",
                              s.max_tstar,
                              vehicle::blast_time_s(s.vehicle.reference_radius_m, s.ambient_density_kgm3,
                                                    s.vehicle.pulse.absorption * s.vehicle.pulse.energy_J),
                              s.solver.cfl, e.spacing_m,
                              std::sqrt(s.solver.gamma * s.ambient_pressure_Pa / s.ambient_density_kgm3)),
                  source);
  return c;
}

PulseCase load_pulse_case(const std::string& path) {
  const nlohmann::json doc = load_json_file(path);
  validate_or_throw(embedded_schema("single_pulse.schema.json"), doc, path);
  return pulse_case_from_params(doc, path);
}

void refuse_uniform_over_ranks(const PulseCase& c, cfd::AmrComm comm) {
  if (comm == cfd::AmrComm::world && !c.refinement)
    throw InputError(c.source, InputIssue{"/refinement",
                                          "an object for a pulse over several MPI ranks (the "
                                          "uniform block runs on one process)",
                                          "none"});
}

coupling::PulseResult run_pulse_case(const PulseCase& c, const std::function<bool()>& should_stop,
                                     const coupling::FlowSnapshots& snapshots, cfd::AmrComm comm) {
  refuse_uniform_over_ranks(c, comm);
  coupling::PulseResult r = refusing_thin_cut_cells(c.source, [&] {
    return c.refinement ? coupling::run_pulse_forest(c.setup, *c.refinement, should_stop, snapshots, comm)
                        : coupling::run_pulse(c.setup, should_stop, snapshots);
  });
  if (r.end_reason == "max_steps")
    throw std::runtime_error(
        fmt::format("max_steps: the pulse took {} flow steps to t = {:.3g} t* of its {} "
                    "(max_tstar) without ending",
                    r.steps, r.end_time_s / r.tstar_s, c.setup.max_tstar));
  return r;
}

nlohmann::json impulse_by_part(const vehicle::LightcraftGeometry& g, const coupling::PulseResult& r) {
  nlohmann::json parts = nlohmann::json::object();
  for (int q = 0; q < vehicle::kSurfaceParts; ++q)
    if (const auto part = vehicle::SurfacePart(q); vehicle::has_part(g, part))
      parts[vehicle::to_string(part)] = vec(r.part_impulse_Ns[std::size_t(q)]);
  return parts;
}

nlohmann::json pulse_summary(const PulseCase& c, const coupling::PulseResult& r) {
  const coupling::PulseSetup& s = c.setup;
  nlohmann::json j;
  j["vehicle"] = c.vehicle_name;
  j["mass_kg"] = s.vehicle.mass_kg;
  j["energy_J"] = s.vehicle.pulse.energy_J;
  j["inertia_exponent"] = s.vehicle.scaling.inertia;
  j["inertia_kgm2"] = s.vehicle.inertia_kgm2;
  j["offset_y_m"] = s.placement.offset_y_m;
  j["offset_z_m"] = s.placement.offset_z_m;
  j["tilt_deg"] = s.placement.tilt_rad / kDeg;
  j["resolution"] = c.resolution;
  j["cells_per_radius"] = s.cells_per_radius;
  j["source"] = coupling::to_string(s.source);
  j["source_width_m"] = r.source_width_m;
  j["mode"] = coupling::to_string(r.grid.mode);
  j["symmetry_plane"] = r.grid.symmetric;
  j["dU_mps"] = vec(r.dU_mps);
  j["dOmega_radps"] = vec(r.dOmega_radps);
  j["dU_body_mps"] = vec(r.dU_body_mps);
  j["dOmega_body_radps"] = vec(r.dOmega_body_radps);
  j["impulse_Ns"] = vec(r.impulse_Ns);
  j["angular_impulse_Nms"] = vec(r.angular_impulse_Nms);
  j["impulse_by_part"] = impulse_by_part(s.geometry, r);
  j["interaction_time_s"] = r.interaction_time_s;
  j["interaction_time_90_s"] = r.interaction_time_90_s;
  j["peak_force_N"] = r.peak_force_N;
  j["peak_time_s"] = r.peak_time_s;
  j["positive_impulse_Ns"] = r.positive_impulse_Ns;
  j["positive_phase_s"] = r.positive_phase_s;
  for (const coupling::PulseHorizon& h : r.horizons) {  // dU_at_5tstar_mps -> dU_at_5tstar_x_mps, ...
    j[fmt::format("dU_at_{:g}tstar_mps", h.tstar)] = vec(h.dU_mps);
    j[fmt::format("dOmega_at_{:g}tstar_radps", h.tstar)] = vec(h.dOmega_radps);
  }
  j["beam_energy_J"] = r.beam_energy_J;
  j["absorbed_J"] = r.absorbed_J;
  j["energy_deposited_J"] = r.deposited_J;
  j["source_in_solid_J"] = r.source_in_solid_J;
  j["source_wall_s"] = r.source_wall_s;
  j["kb_NsJ"] = r.kb_NsJ;
  j["tstar_s"] = r.tstar_s;
  j["end_time_s"] = r.end_time_s;
  j["end_time_tstar"] = r.end_time_s / r.tstar_s;
  j["end_reason"] = r.end_reason;
  j["cells"] = r.grid.cell_count;
  j["grid"] = {r.grid.cells[0], r.grid.cells[1], r.grid.cells[2]};
  j["spacing_m"] = r.grid.spacing_m;
  j["box_m"] = r.grid.box;
  j["memory_estimate_bytes"] = r.grid.memory_bytes;
  j["solid_cells"] = r.solid_cells;
  j["wall_faces"] = r.wall_faces;
  j["thin_wall_faces"] = r.thin_wall_faces;
  j["walls"] = s.solver.walls == cfd::WallModel::cut_cell ? "cut_cell" : "staircase";
  j["redistribution"] =
      s.solver.walls == cfd::WallModel::cut_cell ? cfd::to_string(s.solver.redistribution) : "none";
  j["cut_cells"] = r.cut_cells;
  j["covered_cells"] = r.covered_cells;
  j["small_cells"] = r.small_cells;
  j["min_kappa"] = r.min_kappa;
  j["viscous"] = s.viscous;
  j["turbulence"] = s.turbulence ? "spalart-allmaras" : "none";
  if (r.steady_initial) {
    j["steady_from_cache"] = r.steady_cached ? 1 : 0;
    j["steady_converged"] = r.steady_converged ? 1 : 0;
    j["steady_iterations"] = r.steady_iterations;
    j["steady_residual_drop"] = r.steady_drop;
    j["steady_wall_s"] = r.steady_wall_s;
    j["steady_torque_Nm"] = r.steady_torque_Nm;
  }
  if (c.refinement) {  // the forest: cells is the mean of the leaf cells over the steps
    const coupling::PulseRefinement& f = *c.refinement;
    j["refinement"] = {{"min_level", f.min_level},
                       {"max_level", f.max_level},
                       {"patch", f.patch},
                       {"threshold", f.threshold},
                       {"coarsen_fraction", f.coarsen_fraction},
                       {"regrid_every", f.regrid_every}};
    if (f.far_distance_radii > 0.0)
      j["refinement"]["far_field"] = {{"distance_radii", f.far_distance_radii}, {"levels", f.far_levels}};
    j["leaf_cells_initial"] = r.leaf_cells_initial;
    j["leaf_cells_mean"] = r.leaf_cells_mean;
    j["leaf_cells_max"] = r.leaf_cells_max;
    for (std::size_t l = 0; l < r.leaf_cells_mean_per_level.size(); ++l)
      j["leaf_cells_mean_level_" + std::to_string(l)] = r.leaf_cells_mean_per_level[l];
    j["subcycled_update_fraction"] = r.subcycled_update_fraction;
  }
  j["steps"] = r.steps;
  j["threads"] = r.threads;
  j["wall_s"] = r.wall_s;
  j["setup_wall_s"] = r.setup_wall_s;
  j["flow_wall_s"] = r.flow_wall_s;
  j["cell_updates_per_s"] = r.cell_updates_per_s;
  j["ambient_density_kgm3"] = s.ambient_density_kgm3;
  j["ambient_pressure_Pa"] = s.ambient_pressure_Pa;
  j["reference_energy_J"] = c.reference_energy_J;
  j["radius_ratio"] = c.radius_ratio;
  if (c.map_increment) {
    const auto& m = *c.map_increment;
    j["map_dU_mps"] = nlohmann::json::array({m.dU_mps[0], m.dU_mps[1], m.dU_mps[2]});
    j["map_dOmega_radps"] = nlohmann::json::array({m.dOmega_radps[0], m.dOmega_radps[1], m.dOmega_radps[2]});
  }
  if (!c.compare_map.empty()) {
    j["compare_map"] = c.compare_map;
    j["map_similarity"] = c.map_similarity;
  }
  return j;
}

void for_each_pulse_number(const nlohmann::json& summary,
                           const std::function<void(const std::string&, double)>& fn) {
  static const char* axes[3] = {"x", "y", "z"};
  for (const auto& [key, value] : summary.items()) {
    if (key == "impulse_by_part" && value.is_object()) {  // impulse_x_mirror_Ns, ...
      for (const auto& [part, v] : value.items())
        for (int m = 0; m < 3; ++m)
          fn("impulse_" + std::string(axes[m]) + "_" + part + "_Ns", v[m].get<double>());
    } else if (value.is_number()) {
      fn(key, value.get<double>());
    } else if (value.is_array() && value.size() == 3 && value[0].is_number()) {
      // The axis goes before the unit: dU_mps -> dU_x_mps, map_dOmega_radps -> map_dOmega_x_radps; a key
      // without one takes the axis at its end (grid -> grid_x).
      const auto unit = std::min(key.rfind('_'), key.size());
      for (int m = 0; m < 3; ++m)
        fn(key.substr(0, unit) + "_" + axes[m] + key.substr(unit), value[m].get<double>());
    }
  }
}

const std::vector<db::Quantity>& pulse_summary_quantities() {
  using db::Quantity;
  auto num = [](std::string n, std::string u, std::string d) {
    return Quantity{Quantity::Type::number, std::move(n), std::move(u), std::move(d)};
  };
  auto txt = [](std::string n, std::string d) {
    return Quantity{Quantity::Type::text, std::move(n), "", std::move(d)};
  };
  // the horizons' names, {1|2|5|10|20}, from the list the pulse records
  static const std::string horizons = [] {
    std::string h = "{";
    for (const double t : coupling::kPulseHorizonsTstar)
      h += fmt::format("{}{:g}", h.size() > 1 ? "|" : "", t);
    return h + "}";
  }();
  // the forest's levels, {0|1|...|12}
  static const std::string levels = [] {
    std::string l = "{";
    for (int level = 0; level <= cfd::kMaxAmrLevel; ++level)
      l += fmt::format("{}{}", level ? "|" : "", level);
    return l + "}";
  }();
  static const std::vector<Quantity> q = {
      txt("vehicle", "the vehicle file's name"),
      num("mass_kg", "kg", "the vehicle's mass"),
      num("energy_J", "J", "pulse energy"),
      num("inertia_exponent", "", "xi of the inertia law I = I0 (m/m0)^xi the vehicle was scaled by"),
      num("inertia_{x|y|z}_kgm2", "kg m^2", "the vehicle's principal moments of inertia (body axes)"),
      num("offset_{y|z}_m", "m", "the beam's offset from the vehicle's axis"),
      num("tilt_deg", "deg", "the beam's tilt"),
      txt("resolution", "the resolution preset, or the cells per radius"),
      num("cells_per_radius", "", "cells per reference radius"),
      txt("source", "the blast-source model"),
      txt("mode", "the discretisation: axisymmetric or 3d"),
      num("dU_{x|y|z}_mps", "m/s", "velocity increment of the pulse (earth axes)"),
      num("dOmega_{x|y|z}_radps", "rad/s", "angular-rate increment (earth axes)"),
      num("dU_body_{x|y|z}_mps", "m/s", "velocity increment in body axes"),
      num("dOmega_body_{x|y|z}_radps", "rad/s", "angular-rate increment in body axes"),
      num("impulse_{x|y|z}_Ns", "N s", "impulse of the blast load"),
      num("angular_impulse_{x|y|z}_Nms", "N m s", "angular impulse about the centre of mass"),
      num("impulse_{x|y|z}_{mirror|base|forebody|shroud_inner|shroud_outer|shroud_aft|shroud_fore}_Ns", "N s",
          "impulse of the blast load on one part of the surface (docs/coupling.md, \"Impulse by part\")"),
      num("interaction_time_s", "s", "blast interaction time Delta t_b"),
      num("interaction_time_90_s", "s", "time to 90 % of the axial impulse"),
      num("dU_at_" + horizons + "tstar_{x|y|z}_mps", "m/s",
          "velocity increment up to that time of the pulse (a horizon it reached; docs/convergence.md, "
          "\"Horizons\")"),
      num("dOmega_at_" + horizons + "tstar_{x|y|z}_radps", "rad/s",
          "angular-rate increment up to that time of the pulse (a horizon it reached)"),
      num("peak_force_N", "N", "peak blast force"),
      num("peak_time_s", "s", "time of the peak force"),
      num("positive_impulse_Ns", "N s", "the positive phase's axial impulse: the running impulse's maximum"),
      num("positive_phase_s", "s", "time of the running axial impulse's maximum (the suction begins)"),
      num("beam_energy_J", "J", "energy in the beam"),
      num("absorbed_J", "J", "energy absorbed at the focal ring"),
      num("energy_deposited_J", "J", "energy deposited in the flow"),
      num("source_width_m", "m", "full width at half maximum of the source kernel"),
      num("source_in_solid_J", "J", "the source kernels' share over the solids, given to their gas"),
      num("source_wall_s", "s", "wall time of the energy deposition"),
      num("kb_NsJ", "N s/J", "k_b = axial impulse / E (Eq. 30)"),
      num("tstar_s", "s", "characteristic time t* (Eq. 25)"),
      num("end_time_s", "s", "flow time at the end"),
      num("end_time_tstar", "", "end time / t*"),
      txt("end_reason", "why the pulse ended"),
      num("cells", "",
          "cells of the flow block (refinement: the mean of the forest's leaf cells over the steps)"),
      num("leaf_cells_{initial|mean|max}", "",
          "refinement: the forest's leaf cells after the deposit, their mean and maximum over the steps"),
      num("leaf_cells_mean_level_" + levels, "",
          "refinement: the mean over the steps of the forest's leaf cells at that level (0 .. max_level)"),
      num("subcycled_update_fraction", "",
          "refinement: what a march subcycled by level would update of the one global step's leaf-cell "
          "updates, at least (docs/coupling.md, \"The pulse on the forest\")"),
      num("grid_{x|y|z}", "", "cells along each axis"),
      num("spacing_m", "m", "cell size"),
      num("memory_estimate_bytes", "B", "the flow block's memory estimate"),
      num("solid_cells", "", "cells inside the vehicle"),
      num("{wall|thin_wall}_faces", "", "faces on the vehicle's walls; of thin walls (staircase walls)"),
      txt("walls", "the walls of the solids: staircase or cut_cell"),
      txt("redistribution",
          "cut-cell walls: the small cells' state redistribution (none with staircase walls)"),
      num("cut_cells", "", "cut-cell walls: the cells the walls cut (0 < kappa < 1)"),
      num("covered_cells", "",
          "cut-cell walls: cells with fluid on both sides of a thin wall, their minor parts covered"),
      num("small_cells", "", "cut-cell walls: the cut cells below kappa 1/2 (state redistribution)"),
      num("min_kappa", "", "cut-cell walls: the smallest fluid fraction (1 with staircase walls)"),
      txt("turbulence", "the turbulence model"),
      num("steady_from_cache", "", "1 when the steady initial flow came from the cache"),
      num("steady_converged", "", "1 when the steady initial flow converged"),
      num("steady_iterations", "", "iterations of the steady initial flow"),
      num("steady_residual_drop", "", "density residual drop of the steady initial flow"),
      num("steady_wall_s", "s", "wall time of the steady initial flow"),
      num("steady_torque_Nm", "N m", "torque on the spinning vehicle in the steady flow"),
      num("steps", "", "time steps"),
      num("threads", "", "flow-solver threads"),
      num("wall_s", "s", "wall time of the pulse"),
      num("setup_wall_s", "s", "wall time of the set-up"),
      num("flow_wall_s", "s", "wall time of the flow solution"),
      num("cell_updates_per_s", "1/s", "cell updates per second of wall time"),
      num("ambient_density_kgm3", "kg/m^3", "ambient density"),
      num("ambient_pressure_Pa", "Pa", "ambient pressure"),
      num("reference_energy_J", "J", "the vehicle file's E0"),
      num("radius_ratio", "", "r/r0 (Eq. 14)"),
      num("map_dU_{x|y|z}_mps", "m/s", "compare_map's velocity increment at this placement"),
      num("map_dOmega_{x|y|z}_radps", "rad/s", "compare_map's angular-rate increment at this placement"),
      txt("compare_map", "the data-map compared with"),
      txt("map_similarity",
          "how compare_map holds for this vehicle: exact (similar) or extrapolated (Eq. 30; "
          "docs/datamap.md)"),
  };
  return q;
}

const std::vector<db::Quantity>& pulse_series_quantities() {
  using db::Quantity;
  static const std::vector<Quantity> q = {
      {Quantity::Type::series, "F{x|y|z}_N", "N", "blast load on the walls (tilt-aligned frame)"},
      {Quantity::Type::series, "M{x|y|z}_Nm", "N m", "moment about the centre of mass"},
      {Quantity::Type::series, "U{x|y|z}_mps", "m/s", "velocity change since the pulse began"},
      {Quantity::Type::series, "{p|q|r}_radps", "rad/s", "body rates"},
  };
  return q;
}

std::vector<std::string> pulse_history_columns(const vehicle::LightcraftGeometry& g) {
  std::vector<std::string> names = {"t_s",   "tstar",  "Fx_N",   "Fy_N",   "Fz_N",    "Mx_Nm",   "My_Nm",
                                    "Mz_Nm", "Ux_mps", "Uy_mps", "Uz_mps", "p_radps", "q_radps", "r_radps"};
  for (int q = 0; q < vehicle::kSurfaceParts; ++q)
    if (const auto part = vehicle::SurfacePart(q); vehicle::has_part(g, part))
      names.push_back(std::string("Jx_") + vehicle::to_string(part) + "_Ns");
  return names;
}

void pulse_history_row(const vehicle::LightcraftGeometry& g, const coupling::PulseResult& r, std::size_t i,
                       std::vector<double>& values) {
  const coupling::PulseSample& h = r.history[i];
  values = {h.t_s,
            h.t_s / r.tstar_s,
            h.force_N.x(),
            h.force_N.y(),
            h.force_N.z(),
            h.moment_Nm.x(),
            h.moment_Nm.y(),
            h.moment_Nm.z(),
            h.velocity_mps.x(),
            h.velocity_mps.y(),
            h.velocity_mps.z(),
            h.rates_radps.x(),
            h.rates_radps.y(),
            h.rates_radps.z()};
  for (int q = 0; q < vehicle::kSurfaceParts; ++q)
    if (vehicle::has_part(g, vehicle::SurfacePart(q))) values.push_back(h.part_impulse_x_Ns[std::size_t(q)]);
}

void write_pulse_history(std::ostream& out, const vehicle::LightcraftGeometry& g,
                         const coupling::PulseResult& r) {
  const std::vector<std::string> names = pulse_history_columns(g);
  for (std::size_t k = 0; k < names.size(); ++k) out << (k ? "," : "") << names[k];
  out << "\n";
  std::vector<double> values;
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    pulse_history_row(g, r, i, values);
    // the time to 9 digits, t* to 6, the loads, velocities, rates and impulses to 9
    for (std::size_t k = 0; k < values.size(); ++k)
      out << (k ? "," : "") << (k == 1 ? fmt::format("{:.6g}", values[k]) : fmt::format("{:.9g}", values[k]));
    out << "\n";
  }
}

std::vector<WallImpulseRow> wall_impulse_rows(const vehicle::LightcraftGeometry& g,
                                              const coupling::PulseResult& r, int bins) {
  std::vector<WallImpulseRow> rows;
  if (bins < 1 || r.wall_impulse_Ns.size() != std::size_t(vehicle::kSurfaceParts * bins)) return rows;
  for (const coupling::WallBin& b : coupling::wall_bins(g, bins)) {
    if (!vehicle::has_part(g, b.part)) continue;
    const Eigen::Vector3d& j = r.wall_impulse_Ns[std::size_t(int(b.part) * bins + b.bin)];
    rows.push_back({b, j, b.area_m2 > 0.0 ? j.x() / b.area_m2 : 0.0});
  }
  return rows;
}

void write_wall_impulse(std::ostream& out, const vehicle::LightcraftGeometry& g,
                        const coupling::PulseResult& r, int bins) {
  out << "part,bin,coordinate,lo_m,hi_m,area_m2,impulse_x_Ns,impulse_y_Ns,impulse_z_Ns,impulse_x_per_area_"
         "Nsm2\n";
  for (const WallImpulseRow& w : wall_impulse_rows(g, r, bins)) {
    const coupling::WallBin& b = w.bin;
    out << fmt::format("{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                       vehicle::to_string(b.part), b.bin, b.along_station ? "s" : "r", b.lo_m, b.hi_m,
                       b.area_m2, w.impulse_Ns.x(), w.impulse_Ns.y(), w.impulse_Ns.z(),
                       w.impulse_x_per_area_Nsm2);
  }
}

}  // namespace beamride::studies

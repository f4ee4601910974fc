#include "studies/kinds/flight/flight_case.hpp"

#include <cmath>
#include <numbers>

#include "core/vehicle/scaling.hpp"
#include "optimizers/registry.hpp"
#include "studies/contract/params.hpp"
#include "studies/files/altitude_table.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "studies/files/input_error.hpp"

namespace beamride::studies {

using nlohmann::json;

namespace {

constexpr double deg = std::numbers::pi / 180.0;

std::vector<double> table_column(const json& section, const char* key, std::size_t n,
                                 const std::string& source) {
  if (!section.contains(key)) return {};
  const auto v = section.at(key).get<std::vector<double>>();
  if (v.size() != n)
    throw InputError(source,
                     InputIssue{std::string("/aerodynamics/") + key,
                                std::to_string(n) + " values (one per alpha_deg)", std::to_string(v.size())});
  return v;
}

json default_optimizer() {
  return json{{"kind", "ga"}};
}

// The per-pulse search through a registry optimizer.
class RegistrySearch {
 public:
  RegistrySearch(json spec, const json& controller, opt::Rng& rng, PulseEvaluationSink sink)
      : spec_(std::move(spec)), rng_(rng), sink_(std::move(sink)) {
    optimizer_ = opt::make_optimizer(spec_, "/controller/optimizer");
    if (controller.contains("target")) {
      opt::Budget b = optimizer_->budget();
      b.target = controller.at("target").get<double>();
      optimizer_->set_budget(b);
    }
    const std::string start = controller.value("start", "auto");
    random_start_ = start == "auto" && spec_.at("kind") == "ga";
    parallel_ = controller.value("parallel_candidates", false);
  }

  flight::SearchOutcome operator()(const flight::PulseProblem& p) {
    opt::Problem problem;
    problem.dimension = p.dimension;
    problem.lower = p.lower;
    problem.upper = p.upper;
    problem.thread_safe = parallel_;
    problem.evaluate = [&p](const opt::Vector& x) {
      opt::Evaluation e;
      e.f = p.evaluate(x);
      return e;
    };
    if (sink_) {
      const std::int64_t pulse = p.pulse;
      optimizer_->set_callback([this, pulse](const opt::EvaluationRecord& r) { sink_(pulse, r); });
    }
    const opt::Result r = optimizer_->minimize(problem, random_start_ ? opt::Vector{} : p.start, rng_);
    if (r.x.size() != 2)
      throw std::runtime_error("flight: the optimizer returned no point (" + r.message + ")");
    return {r.x, r.f, r.evaluations};
  }

 private:
  json spec_;
  opt::Rng& rng_;
  PulseEvaluationSink sink_;
  std::shared_ptr<opt::Optimizer> optimizer_;
  bool random_start_ = false, parallel_ = false;
};

}  // namespace

void read_aerodynamic_tables(const VehicleFile& file, dynamics::Aerodynamics& aero) {
  if (!file.document.contains("aerodynamics")) return;
  const json& a = file.document.at("aerodynamics");
  if (!a.contains("alpha_deg")) return;
  std::vector<double> alpha = a.at("alpha_deg").get<std::vector<double>>();
  for (double& x : alpha) x *= deg;
  const std::size_t n = alpha.size();
  auto set = [&](const char* key, dynamics::CoefficientTable& t) {
    std::vector<double> v = table_column(a, key, n, file.path);
    if (!v.empty()) t = {alpha, v};
  };
  set("normal_force", aero.normal_force);
  set("pitching_moment", aero.pitching_moment);
  set("pitch_damping", aero.pitch_damping);
  try {
    aero.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(file.path, InputIssue{"/aerodynamics/alpha_deg", "increasing angles", e.what()});
  }
}

FlightParams FlightParams::from_json(const json& p) {
  FlightParams r;
  read(p, "map", r.map);
  const json scaling = p.value("scaling", json::object());
  read(scaling, "length", r.length_exponent);
  read(scaling, "area", r.area_exponent);
  read(scaling, "inertia", r.inertia_exponent);
  read(scaling, "energy", r.energy_exponent);
  read(p, "mass_kg", r.mass_kg);
  read(p, "spin_rpm", r.spin_rpm);
  read(p, "aerodynamic_tables", r.aerodynamic_tables);
  const json integrator = p.value("integrator", json::object());
  read(integrator, "method", r.integrator_method);
  read(integrator, "max_step_s", r.integrator_max_step_s);
  if (p.contains("decay") && p.at("decay").is_object()) {
    const json& d = p.at("decay");
    read(d, "model", r.decay);
    read(d, "altitude", r.decay_altitude);
    read(d, "altitude_table", r.decay_altitude_table);
  } else {
    read(p, "decay", r.decay);
  }
  read(p, "wavelength_m", r.wavelength_m);
  read(p, "spin_decay", r.spin_decay);
  const json stop = p.value("stop", json::object());
  read(stop, "duration_s", r.stop_duration_s);
  read(stop, "altitude_m", r.stop_altitude_m);
  read(stop, "max_pulses", r.stop_max_pulses);
  read(p, "scale_thresholds", r.scale_thresholds);
  read(p, "scale_offsets", r.scale_offsets);
  read(p, "initial_offset_m", r.initial_offset_m);
  read(p, "initial_tilt_deg", r.initial_tilt_deg);
  r.controller = p.at("controller");
  read(r.controller, "objective", r.objective);
  read(r.controller, "alpha_unit", r.alpha_unit);
  read(r.controller, "threshold_base_m", r.threshold_base_m);
  read(r.controller, "threshold_step", r.threshold_step);
  read(r.controller, "threshold_count", r.threshold_count);
  read(r.controller, "lateral_weight", r.lateral_weight);
  read(r.controller, "thrust_weight", r.thrust_weight);
  return r;
}

FlightCase make_flight_case(const json& params) {
  const FlightParams p = FlightParams::from_json(params);
  const auto file = shared_vehicle_parameter(params);
  const auto map = load_at_field("/map", [&] { return shared_impulse_map(p.map.value_or("")); });
  return make_flight_case(params, *file, *map);
}

FlightCase make_flight_case(const json& params, const VehicleFile& file, const impulse::DataMap& map) {
  const FlightParams p = FlightParams::from_json(params);
  FlightCase c;
  c.file = file;
  const vehicle::Vehicle& ref = c.file.vehicle;
  vehicle::ScalingExponents e = ref.scaling;
  e.length = p.length_exponent.value_or(e.length);
  e.area = p.area_exponent.value_or(e.area);
  e.inertia = p.inertia_exponent.value_or(e.inertia);
  e.energy = p.energy_exponent.value_or(e.energy);
  const double mass = p.mass_kg.value_or(ref.mass_kg);
  c.flown = vehicle::scaled_vehicle(ref, mass, e);
  c.length_ratio = c.flown.reference_radius_m / ref.reference_radius_m;
  if (p.spin_rpm) c.flown.spin_rpm = *p.spin_rpm;
  if (p.wavelength_m) c.flown.beam.wavelength_m = *p.wavelength_m;

  flight::FlightSetup& s = c.setup;
  c.map_similarity = impulse::map_similarity(
      map, {c.flown.mass_kg, c.flown.pulse.energy_J, c.flown.reference_radius_m, c.flown.inertia_kgm2});
  s = flight::make_setup(c.flown, map);
  if (p.aerodynamic_tables) load_at_field("/vehicle", [&] { read_aerodynamic_tables(c.file, s.model.aero); });
  const bool moments = s.model.aero.has_moments() || !s.model.aero.normal_force.empty();
  if (moments && s.integration.method == dynamics::Method::split) s.integration.max_step_s = 2.0e-4;
  if (params.contains("integrator")) {
    if (p.integrator_method) {
      s.integration.method = dynamics::method_from_string(p.integrator_method->c_str());
      if (!p.integrator_max_step_s && s.integration.method == dynamics::Method::rk4)
        s.integration.max_step_s = 2.0e-4;
    }
    if (p.integrator_max_step_s) s.integration.max_step_s = *p.integrator_max_step_s;
    if (s.integration.method == dynamics::Method::split &&
        std::abs(c.flown.inertia_kgm2[1] - c.flown.inertia_kgm2[2]) > 1e-12 * c.flown.inertia_kgm2[1])
      throw InputError("study",
                       InputIssue{"/integrator/method", "rk4 for a vehicle with Iyy != Izz", "split"});
  }
  s.decay.model = impulse::decay_model_from_string(p.decay.c_str());
  if (p.decay_altitude == "computed") {
    if (!p.decay_altitude_table)
      throw InputError("study",
                       InputIssue{"/decay/altitude_table",
                                  "a beamride-altitude-table/1 file with altitude \"computed\"", "none"});
    s.decay.altitude = impulse::AltitudeFactor::computed;
    s.decay.table =
        load_at_field("/decay/altitude_table", [&] { return load_altitude_table(*p.decay_altitude_table); });
  } else if (p.decay_altitude_table) {
    throw InputError("study", InputIssue{"/decay/altitude_table", "none unless altitude is \"computed\"",
                                         "'" + *p.decay_altitude_table + "'"});
  }
  const dynamics::SpinFrictionModel spin = dynamics::spin_friction_model_from_string(p.spin_decay.c_str());
  if (spin != dynamics::SpinFrictionModel::off)
    s.model.spin_friction = dynamics::calibrated_spin_friction(spin, c.flown.reference_radius_m);
  s.stop.duration_s = p.stop_duration_s.value_or(s.stop.duration_s);
  if (p.stop_altitude_m) s.stop.altitude_m = *p.stop_altitude_m;
  s.stop.max_pulses = p.stop_max_pulses.value_or(s.stop.max_pulses);
  s.objective.kind = p.objective == "smooth" ? flight::ObjectiveKind::smooth : flight::ObjectiveKind::paper;
  const double threshold_scale = p.scale_thresholds ? c.length_ratio : 1.0;
  s.objective.threshold_base_m = p.threshold_base_m.value_or(s.objective.threshold_base_m) * threshold_scale;
  s.objective.threshold_step = p.threshold_step.value_or(s.objective.threshold_step);
  s.objective.threshold_count = p.threshold_count.value_or(s.objective.threshold_count);
  s.objective.alpha_in_degrees = p.alpha_unit == "deg";
  s.objective.lateral_weight = p.lateral_weight.value_or(s.objective.lateral_weight);
  s.objective.thrust_weight = p.thrust_weight.value_or(s.objective.thrust_weight);
  try {
    s.validate();
  } catch (const std::invalid_argument& err) {
    throw InputError("study", InputIssue{"", "a consistent flight setup", err.what()});
  }

  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (p.initial_offset_m)
    offset = {(*p.initial_offset_m)[0], (*p.initial_offset_m)[1], (*p.initial_offset_m)[2]};
  if (p.scale_offsets) offset *= c.length_ratio;
  c.initial = flight::launch_state(s, offset, c.flown.spin_rpm * 2.0 * std::numbers::pi / 60.0,
                                   p.initial_tilt_deg * deg);
  return c;
}

void check_controller(const json& controller) {
  if (controller.at("kind") != "optimized") return;
  try {
    opt::check_optimizer_spec(controller.value("optimizer", default_optimizer()), "/controller/optimizer");
  } catch (const opt::SpecError& e) {
    throw InputError("study", InputIssue{e.path, e.expected, e.found});
  }
}

std::unique_ptr<flight::Controller> make_controller(const json& ctl, const FlightCase& c, opt::Rng& rng,
                                                    PulseEvaluationSink sink) {
  const std::string kind = ctl.at("kind").get<std::string>();
  if (kind == "fixed") return std::make_unique<flight::FixedController>();
  if (kind == "tracking") return std::make_unique<flight::TrackingController>();
  check_controller(ctl);
  const impulse::Axes& a = c.setup.map.axes;
  double radius = 0;
  if (ctl.contains("search_radius_m")) {
    radius = ctl.at("search_radius_m").get<double>();
  } else {
    const auto half = [](const std::vector<double>& v) {
      return v.size() > 1 ? std::min(std::abs(v.front()), std::abs(v.back())) : 0.0;
    };
    radius = std::min(half(a.y_m), half(a.z_m));
    if (!(radius > 0)) radius = c.flown.beam.radius_m;  // a map independent of the offsets
  }
  auto search = std::make_shared<RegistrySearch>(ctl.value("optimizer", default_optimizer()), ctl, rng,
                                                 std::move(sink));
  const bool warm = ctl.value("start", "auto") == "previous";
  return std::make_unique<flight::OptimizedController>(
      [search](const flight::PulseProblem& p) { return (*search)(p); }, radius, warm);
}

}  // namespace beamride::studies

#include "studies/kinds/flight/flight_case.hpp"

#include <cmath>
#include <numbers>

#include "core/vehicle/scaling.hpp"
#include "optimizers/registry.hpp"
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

FlightCase make_flight_case(const json& p) {
  const auto file = shared_vehicle_parameter(p);
  const auto map = load_at_field("/map", [&] { return shared_impulse_map(p.at("map").get<std::string>()); });
  return make_flight_case(p, *file, *map);
}

FlightCase make_flight_case(const json& p, const VehicleFile& file, const impulse::DataMap& map) {
  FlightCase c;
  c.file = file;
  const vehicle::Vehicle& ref = c.file.vehicle;
  vehicle::ScalingExponents e = ref.scaling;
  if (p.contains("scaling")) {
    const json& s = p.at("scaling");
    e.length = s.value("length", e.length);
    e.area = s.value("area", e.area);
    e.inertia = s.value("inertia", e.inertia);
    e.energy = s.value("energy", e.energy);
  }
  const double mass = p.value("mass_kg", ref.mass_kg);
  c.flown = vehicle::scaled_vehicle(ref, mass, e);
  c.length_ratio = c.flown.reference_radius_m / ref.reference_radius_m;
  if (p.contains("spin_rpm")) c.flown.spin_rpm = p.at("spin_rpm").get<double>();

  flight::FlightSetup& s = c.setup;
  s = flight::make_setup(c.flown, map);
  if (p.value("aerodynamic_tables", true))
    load_at_field("/vehicle", [&] { read_aerodynamic_tables(c.file, s.model.aero); });
  const bool moments = s.model.aero.has_moments() || !s.model.aero.normal_force.empty();
  if (moments && s.integration.method == dynamics::Method::split) s.integration.max_step_s = 2.0e-4;
  if (p.contains("integrator")) {
    const json& i = p.at("integrator");
    if (i.contains("method")) {
      s.integration.method = dynamics::method_from_string(i.at("method").get<std::string>().c_str());
      if (!i.contains("max_step_s") && s.integration.method == dynamics::Method::rk4)
        s.integration.max_step_s = 2.0e-4;
    }
    if (i.contains("max_step_s")) s.integration.max_step_s = i.at("max_step_s").get<double>();
    if (s.integration.method == dynamics::Method::split &&
        std::abs(c.flown.inertia_kgm2[1] - c.flown.inertia_kgm2[2]) > 1e-12 * c.flown.inertia_kgm2[1])
      throw InputError("study",
                       InputIssue{"/integrator/method", "rk4 for a vehicle with Iyy != Izz", "split"});
  }
  s.decay.model = impulse::decay_model_from_string(p.value("decay", "paper").c_str());
  if (p.contains("stop")) {
    const json& st = p.at("stop");
    s.stop.duration_s = st.value("duration_s", s.stop.duration_s);
    if (st.contains("altitude_m")) s.stop.altitude_m = st.at("altitude_m").get<double>();
    s.stop.max_pulses = st.value("max_pulses", s.stop.max_pulses);
  }
  const json& ctl = p.at("controller");
  s.objective.kind = ctl.value("objective", "paper") == "smooth" ? flight::ObjectiveKind::smooth
                                                                 : flight::ObjectiveKind::paper;
  const double threshold_scale = p.value("scale_thresholds", true) ? c.length_ratio : 1.0;
  s.objective.threshold_base_m =
      ctl.value("threshold_base_m", s.objective.threshold_base_m) * threshold_scale;
  s.objective.threshold_step = ctl.value("threshold_step", s.objective.threshold_step);
  s.objective.threshold_count = ctl.value("threshold_count", s.objective.threshold_count);
  s.objective.alpha_in_degrees = ctl.value("alpha_unit", "deg") == "deg";
  s.objective.lateral_weight = ctl.value("lateral_weight", s.objective.lateral_weight);
  s.objective.thrust_weight = ctl.value("thrust_weight", s.objective.thrust_weight);
  try {
    s.validate();
  } catch (const std::invalid_argument& err) {
    throw InputError("study", InputIssue{"", "a consistent flight setup", err.what()});
  }

  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (p.contains("initial_offset_m")) {
    const auto v = p.at("initial_offset_m").get<std::vector<double>>();
    offset = {v[0], v[1], v[2]};
  }
  if (p.value("scale_offsets", true)) offset *= c.length_ratio;
  c.initial = flight::launch_state(s, offset, c.flown.spin_rpm * 2.0 * std::numbers::pi / 60.0,
                                   p.value("initial_tilt_deg", 0.0) * deg);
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

// Study kind `reference_area_scaling` (paper Section III.C, Eq. 37;
// docs/flight.md#reference-area-law-study-kind-reference_area_scaling): the scaling exponents — at least β
// (reference area) — that make a heavier vehicle's multi-pulse flight dynamically equivalent to the 32.5-g
// reference's. One objective evaluation flies the vehicle scaled with the candidate exponents for a fixed
// number of pulses with a deterministic controller and returns the mismatch of its history against the
// reference's (core/flight/equivalence.hpp). Mode `optimize`: any registry optimizer; mode `sweep`: a grid
// over one or two exponents. Every evaluation is recorded; the histories of the reference, of geometric
// scaling and of the found law are series.
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "core/flight/equivalence.hpp"
#include "core/vehicle/scaling.hpp"
#include "optimizers/registry.hpp"
#include "studies/contract/kind.hpp"
#include "studies/contract/params.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/kinds/flight/flight_case.hpp"

namespace beamride::studies {

namespace {

using nlohmann::json;

const char* const exponent_names[] = {"length", "area", "inertia", "energy"};

// The parameters of reference_area_scaling.schema.json, each default the schema's (the vehicle and
// the map are read by load_vehicle_parameter and load_map_parameter).
struct Params {
  struct Range {
    double lower = 0, upper = 0;
    int points = 21;  // mode sweep
    json source;      // as written, for messages
  };
  double mass_kg = 0;
  std::string mode = "optimize";
  std::map<std::string, Range> design;  // by exponent name
  json scaling = json::object();        // the exponents not varied
  json optimizer = {{"kind", "ga"}};
  json controller = {{"kind", "tracking"}};
  int pulses = 200;
  json flight = json::object();  // initial_offset_m, initial_tilt_deg, decay, integrator: as given
  flight::EquivalenceScales scales;
  static Params from_json(const json& p) {
    Params r;
    read(p, "mass_kg", r.mass_kg);
    read(p, "mode", r.mode);
    for (const auto& [name, range] : p.at("design").items()) {
      Range g;
      read(range, "lower", g.lower);
      read(range, "upper", g.upper);
      read(range, "points", g.points);
      g.source = range;
      r.design.emplace(name, std::move(g));
    }
    read(p, "scaling", r.scaling);
    read(p, "optimizer", r.optimizer);
    read(p, "controller", r.controller);
    read(p, "pulses", r.pulses);
    for (const char* k : {"initial_offset_m", "initial_tilt_deg", "decay", "integrator"})
      if (auto it = p.find(k); it != p.end()) r.flight[k] = *it;
    const json scales = p.value("scales", json::object());
    read(scales, "altitude_m", r.scales.altitude_m);
    read(scales, "velocity_mps", r.scales.velocity_mps);
    read(scales, "lateral_per_radius", r.scales.lateral_per_radius);
    read(scales, "angle_rad", r.scales.angle_rad);
    read(scales, "missing_pulse", r.scales.missing_pulse);
    return r;
  }
};

struct Design {
  std::vector<std::string> names;  // in the order of exponent_names
  opt::Vector lower, upper;
  std::vector<int> points;
};

Design design_of(const Params& p) {
  Design d;
  for (const char* n : exponent_names) {
    const auto it = p.design.find(n);
    if (it == p.design.end()) continue;
    const Params::Range& r = it->second;
    if (!(r.lower < r.upper))
      throw InputError("study", InputIssue{std::string("/design/") + n + "/upper", "a bound above lower",
                                           r.source.dump()});
    d.names.emplace_back(n);
    d.lower.push_back(r.lower);
    d.upper.push_back(r.upper);
    d.points.push_back(r.points);
  }
  if (d.names.empty())
    throw InputError("study", InputIssue{"/design", "at least one exponent (area, …)", "none"});
  if (p.mode == "sweep" && d.names.size() > 2)
    throw InputError(
        "study", InputIssue{"/design", "one or two exponents in sweep mode", std::to_string(d.names.size())});
  return d;
}

// Everything a candidate needs, loaded once per run.
class Objective {
 public:
  explicit Objective(const json& p)
      : params_(Params::from_json(p)),
        file_(load_vehicle_parameter(p)),
        map_(load_map_parameter(p)),
        design_(design_of(params_)),
        scales_(params_.scales) {
    base_ = {{"length", file_.vehicle.scaling.length},
             {"area", file_.vehicle.scaling.area},
             {"inertia", file_.vehicle.scaling.inertia},
             {"energy", file_.vehicle.scaling.energy}};
    for (const auto& [k, v] : params_.scaling.items()) base_[k] = v;
    reference_ = fly(file_.vehicle.mass_kg, base_);
  }

  const Design& design() const { return design_; }
  const json& base() const { return base_; }
  const flight::EquivalentHistory& reference() const { return reference_; }

  json exponents(const opt::Vector& x) const {
    json e = base_;
    for (std::size_t i = 0; i < design_.names.size(); ++i) e[design_.names[i]] = x[i];
    return e;
  }
  opt::Vector start() const {
    opt::Vector x;
    for (std::size_t i = 0; i < design_.names.size(); ++i)
      x.push_back(std::clamp(base_.at(design_.names[i]).get<double>(), design_.lower[i], design_.upper[i]));
    return x;
  }

  flight::EquivalentHistory fly(double mass_kg, const json& exponents) const {
    json p = json::object();
    p["mass_kg"] = mass_kg;
    p["scaling"] = exponents;
    for (const auto& [k, v] : params_.flight.items()) p[k] = v;
    p["scale_offsets"] = true;
    const json& controller = params_.controller;
    p["controller"] = controller;
    p["stop"] = {{"duration_s", 1e9}, {"max_pulses", params_.pulses}};
    FlightCase c = make_flight_case(p, file_, map_);
    opt::Rng unused(0);
    const auto ctl = make_controller(controller, c, unused);
    flight::EquivalentHistory h;
    flight::FlightCallbacks cb;
    cb.on_pulse = [&](const flight::PulseRecord& r) {
      if (r.captured) h.add(r, c.flown.reference_radius_m);
    };
    flight::fly(c.setup, c.initial, *ctl, cb);
    return h;
  }

  // How the map holds for the vehicle scaled with exponents x (docs/datamap.md#scaling-to-another-vehicle).
  impulse::MapSimilarity similarity(const opt::Vector& x) const {
    const json e = exponents(x);
    const vehicle::ScalingExponents s{e.at("length").get<double>(), e.at("area").get<double>(),
                                      e.at("inertia").get<double>(), e.at("energy").get<double>()};
    const vehicle::Vehicle v = vehicle::scaled_vehicle(file_.vehicle, params_.mass_kg, s);
    return impulse::map_similarity(map_, {v.mass_kg, v.pulse.energy_J, v.reference_radius_m, v.inertia_kgm2});
  }

  flight::Mismatch evaluate(const opt::Vector& x, flight::EquivalentHistory* history = nullptr) const {
    flight::EquivalentHistory h = fly(params_.mass_kg, exponents(x));
    const flight::Mismatch m = flight::mismatch(h, reference_, scales_);
    if (history) *history = std::move(h);
    return m;
  }

 public:
  const Params& params() const { return params_; }

 private:
  Params params_;
  VehicleFile file_;
  impulse::DataMap map_;
  Design design_;
  flight::EquivalenceScales scales_;
  json base_;
  flight::EquivalentHistory reference_;
};

void record_history(Recorder& rec, const std::string& prefix, const flight::EquivalentHistory& h) {
  for (std::size_t k = 0; k < h.size(); ++k) {
    rec.series(prefix + ".altitude_m", static_cast<std::int64_t>(k), h.t_s[k], h.altitude_m[k]);
    rec.series(prefix + ".vertical_velocity_mps", static_cast<std::int64_t>(k), h.t_s[k],
               h.vertical_velocity_mps[k]);
    rec.series(prefix + ".lateral_per_radius", static_cast<std::int64_t>(k), h.t_s[k],
               h.lateral_per_radius[k]);
  }
}

class ReferenceAreaScalingKind final : public StudyKind {
 public:
  std::string name() const override { return "reference_area_scaling"; }
  const db::Quantities& quantities() const override {
    using namespace declare;
    static const db::Quantities q({
        number("iterations", "", "the optimizer's iterations (mode optimize)"),
        number("{length|area|inertia|energy}_exponent", "", "the found exponent of each design variable"),
        text("design", "the design variables, comma-separated"),
        text("status", "how the optimizer stopped (complete for a sweep)"),
        number("mismatch", "", "the found law's mismatch with the reference flight"),
        number("mismatch_geometric", "", "geometric scaling's mismatch (beta = 2/3)"),
        number("analytic_area_exponent", "", "the analytic beta = 1 (Eq. 36)"),
        number("mismatch_analytic", "", "the mismatch at beta = 1 (when area is a design variable)"),
        number("mass_kg", "kg", "the scaled vehicle's mass"),
        number("evaluations", "", "flights evaluated"),
        number("pulses", "", "pulses of the reference flight"),
        number("wall_time_s", "s", "wall time of the run"),
        text("map_similarity",
             "how the map holds for the found law's vehicle: exact or extrapolated "
             "(docs/datamap.md#scaling-to-another-vehicle)"),
        text("map_similarity_geometric", "the same for geometric scaling's vehicle"),
        series("{reference|geometric|found}.altitude_m", "m", "equivalent altitude history; t: flight time"),
        series("{reference|geometric|found}.vertical_velocity_mps", "m/s",
               "equivalent vertical-velocity history; t: flight time"),
        series("{reference|geometric|found}.lateral_per_radius", "",
               "lateral offset / r history; t: flight time"),
    });
    return q;
  }

  const json& schema() const override { return embedded_schema("reference_area_scaling.schema.json"); }

  void check(const RunSpec& spec) const override {
    const Params p = Params::from_json(spec.params);
    design_of(p);  // the vehicle and map files are checked by the study loader
    if (p.mode == "optimize") {
      try {
        opt::check_optimizer_spec(p.optimizer, "/optimizer");
      } catch (const opt::SpecError& e) {
        throw InputError("study", InputIssue{e.path, e.expected, e.found});
      }
    }
  }

  void execute(const RunSpec& spec, Recorder& rec) const override {
    const auto wall0 = std::chrono::steady_clock::now();
    const Objective objective(spec.params);
    const Params& p = objective.params();
    const Design& d = objective.design();
    std::int64_t seq = 0;
    double best_f = INFINITY;
    opt::Vector best_x;
    auto record = [&](const opt::Vector& x, const flight::Mismatch& m, double wall_s) {
      db::EvaluationRow row;
      row.seq = seq++;
      row.f = m.total;
      row.x = x;
      row.wall_s = wall_s;
      row.extras = {{"altitude", m.altitude},
                    {"velocity", m.velocity},
                    {"lateral", m.lateral},
                    {"angle", m.angle},
                    {"missing", m.missing}};
      rec.evaluation(row);
      if (m.total < best_f) {
        best_f = m.total;
        best_x = x;
      }
    };

    std::string status = "complete";
    if (p.mode == "sweep") {
      const int n0 = d.points[0], n1 = d.names.size() > 1 ? d.points[1] : 1;
      for (int i = 0; i < n0; ++i)
        for (int j = 0; j < n1; ++j) {
          if (rec.stop_requested()) throw Interrupted();
          opt::Vector x{d.lower[0] + (d.upper[0] - d.lower[0]) * i / (n0 - 1)};
          if (d.names.size() > 1) x.push_back(d.lower[1] + (d.upper[1] - d.lower[1]) * j / (n1 - 1));
          const auto t0 = std::chrono::steady_clock::now();
          const flight::Mismatch m = objective.evaluate(x);
          record(x, m, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
    } else {
      std::unique_ptr<opt::Optimizer> optimizer;
      try {
        optimizer = opt::make_optimizer(p.optimizer, "/optimizer");
      } catch (const opt::SpecError& e) {
        throw InputError("study", InputIssue{e.path, e.expected, e.found});
      }
      opt::Problem problem;
      problem.dimension = d.names.size();
      problem.lower = d.lower;
      problem.upper = d.upper;
      problem.evaluate = [&](const opt::Vector& x) {
        const flight::Mismatch m = objective.evaluate(x);
        opt::Evaluation e;
        e.f = m.total;
        e.extras = {{"altitude", m.altitude},
                    {"velocity", m.velocity},
                    {"lateral", m.lateral},
                    {"angle", m.angle},
                    {"missing", m.missing}};
        return e;
      };
      optimizer->set_callback([&](const opt::EvaluationRecord& r) {
        if (rec.stop_requested()) throw Interrupted();
        flight::Mismatch m;
        m.total = r.eval.f;
        m.altitude = r.eval.extras.count("altitude") ? r.eval.extras.at("altitude") : NAN;
        m.velocity = r.eval.extras.count("velocity") ? r.eval.extras.at("velocity") : NAN;
        m.lateral = r.eval.extras.count("lateral") ? r.eval.extras.at("lateral") : NAN;
        m.angle = r.eval.extras.count("angle") ? r.eval.extras.at("angle") : NAN;
        m.missing = r.eval.extras.count("missing") ? r.eval.extras.at("missing") : NAN;
        record(r.x, m, r.wall_s);
      });
      opt::Rng rng(spec.seed);
      const opt::Result r = optimizer->minimize(problem, objective.start(), rng);
      status = opt::to_string(r.status);
      rec.metric("iterations", static_cast<double>(r.iterations));
      if (!r.x.empty() && r.f <= best_f) {
        best_f = r.f;
        best_x = r.x;
      }
    }

    // The optimum, geometric scaling and the analytic law (β = 1, Eq. 36 with Φ_d/Φ_d0 = k^{β−1} = 1).
    flight::EquivalentHistory found, geometric;
    objective.evaluate(best_x, &found);
    opt::Vector geometric_x = objective.start();
    const flight::Mismatch mg = objective.evaluate(geometric_x, &geometric);
    for (std::size_t i = 0; i < d.names.size(); ++i) rec.metric(d.names[i] + "_exponent", best_x[i]);
    rec.text_metric("design", [&] {
      std::string s;
      for (const auto& n : d.names) s += (s.empty() ? "" : ",") + n;
      return s;
    }());
    rec.text_metric("status", status);
    rec.metric("mismatch", best_f);
    rec.metric("mismatch_geometric", mg.total);
    rec.metric("analytic_area_exponent", 1.0);
    for (std::size_t i = 0; i < d.names.size(); ++i)
      if (d.names[i] == "area") {
        opt::Vector analytic = geometric_x;
        analytic[i] = std::clamp(1.0, d.lower[i], d.upper[i]);
        rec.metric("mismatch_analytic", objective.evaluate(analytic).total);
      }
    rec.metric("mass_kg", p.mass_kg);
    rec.text_metric("map_similarity", impulse::to_string(objective.similarity(best_x)));
    rec.text_metric("map_similarity_geometric", impulse::to_string(objective.similarity(geometric_x)));
    rec.metric("evaluations", static_cast<double>(seq));
    rec.metric("pulses", static_cast<double>(objective.reference().size()));
    record_history(rec, "reference", objective.reference());
    record_history(rec, "geometric", geometric);
    record_history(rec, "found", found);
    rec.metric("wall_time_s",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
  }
};

}  // namespace

std::unique_ptr<StudyKind> make_reference_area_scaling_kind() {
  return std::make_unique<ReferenceAreaScalingKind>();
}

}  // namespace beamride::studies

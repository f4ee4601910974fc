// Study kind `flight` (laser pointing, docs/flight.md): one multi-pulse 6-DOF flight per
// run — a vehicle scaled to mass_kg, an initial offset, a controller (fixed, tracking, or any
// optimizer minimising the paper's Π per pulse) — with the trajectory recorded per pulse, the
// optimizer's evaluations every k-th pulse, and the flight's metrics.
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "studies/contract/kind.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/kinds/evaluation_row.hpp"
#include "studies/kinds/flight/flight_case.hpp"

namespace beamride::studies {

namespace {

using nlohmann::json;

db::TrajectoryRow trajectory_row(const flight::PulseRecord& r) {
  db::TrajectoryRow t;
  t.pulse = r.pulse;
  t.t_s = r.t_s;
  const dynamics::State& s = r.state;
  t.x_m = s.position_m.x();
  t.y_m = s.position_m.y();
  t.z_m = s.position_m.z();
  const Eigen::Vector3d v = s.velocity_E_mps();
  t.vx_mps = v.x();
  t.vy_mps = v.y();
  t.vz_mps = v.z();
  t.p_radps = s.rates_b_radps.x();
  t.q_radps = s.rates_b_radps.y();
  t.r_radps = s.rates_b_radps.z();
  t.qw = s.attitude.w();
  t.qx = s.attitude.x();
  t.qy = s.attitude.y();
  t.qz = s.attitude.z();
  t.lateral_offset_m = r.lateral_offset_m;
  t.angular_offset_rad = r.angular_offset_rad;
  t.beam_y_m = r.aim.y_m;
  t.beam_z_m = r.aim.z_m;
  t.objective = r.objective;
  t.evaluations = static_cast<std::int64_t>(r.evaluations);
  t.decay_factor = r.decay_factor;
  return t;
}

class FlightKind final : public StudyKind {
 public:
  std::string name() const override { return "flight"; }
  const db::Quantities& quantities() const override {
    using namespace declare;
    static const db::Quantities q({
        text("termination", "why the flight ended"),
        text("controller", "the controller's name"),
        number("mass_kg", "kg", "the flown vehicle's mass"),
        number("radius_m", "m", "the flown vehicle's reference radius"),
        number("length_ratio", "", "r/r0, the flown vehicle's length scale"),
        number("energy_J", "J", "pulse energy"),
        number("max_altitude_m", "m", "highest altitude reached"),
        number("final_altitude_m", "m", "altitude at the end"),
        number("final_vertical_velocity_mps", "m/s", "vertical velocity at the end"),
        number("flight_time_s", "s", "flight time"),
        number("pulses", "", "pulses fired"),
        number("max_lateral_offset_m", "m", "largest lateral offset from the beam"),
        number("max_lateral_offset_per_radius", "", "max_lateral_offset_m / radius_m"),
        number("max_angular_offset_rad", "rad", "largest angle between the vehicle's axis and the beam"),
        number("max_angular_offset_deg", "deg", "max_angular_offset_rad in degrees"),
        number("evaluations", "", "objective evaluations of the controller's searches"),
        number("evaluations_per_pulse", "", "evaluations / pulses"),
        number("wall_time_s", "s", "wall time of the flight"),
        number("wavelength_m", "m", "the laser's wavelength of the decay's Gaussian spread"),
        text("spin_decay", "the axial friction law between pulses (off: the paper's constant spin)"),
        number("spin_initial_rpm", "rpm", "axial spin at launch"),
        number("spin_final_rpm", "rpm", "axial spin at the end"),
        number("spin_lost_fraction", "", "1 - spin_final_rpm / spin_initial_rpm"),
        series("spin_radps", "rad/s", "axial spin P before each pulse (index: pulse), with spin_decay on"),
        text("map_file", "the data-map flown, as the study names it"),
        text("map_builder", "the builder that made the map (table, ray-impulse, cfd, ...)"),
        text("map_resolution", "the map's resolution fields, name=value, comma-separated"),
        text("map_commit", "the git commit of the map's builder (its provenance)"),
        text("map_similarity",
             "how the map holds for the flown vehicle: exact (similar) or extrapolated (Eq. 30; "
             "docs/datamap.md#scaling-to-another-vehicle)"),
        text("map_edge",
             "the bound of the map the incidence crossed when the beam was lost (y_m > 0.03, ...)"),
        text("map_edge_axis", "the map axis crossed: y_m, z_m, tilt_rad, or behind (tilt >= 90 deg)"),
        number("map_edge_bound", "",
               "the node crossed, in the flown vehicle's map (m for y_m, z_m; rad for tilt)"),
        number("map_edge_value", "", "the incidence's coordinate on that axis at the pulse lost (m or rad)"),
    });
    return q;
  }

  const json& schema() const override { return embedded_schema("flight.schema.json"); }

  void check(const RunSpec& spec) const override {
    check_controller(spec.params.at("controller"));
    make_flight_case(spec.params);
  }

  void execute(const RunSpec& spec, Recorder& rec) const override {
    const auto wall0 = std::chrono::steady_clock::now();
    const json& p = spec.params;
    const FlightCase c = make_flight_case(p);
    const auto every = p.value("record_evaluations_every", std::int64_t{50});
    opt::Rng rng(spec.seed);
    std::int64_t seq = 0;
    PulseEvaluationSink sink = [&](std::int64_t pulse, const opt::EvaluationRecord& r) {
      if (every <= 0 || pulse % every != 0) return;
      db::EvaluationRow row = evaluation_row(r);
      row.seq = seq++;  // the run's order over all pulses (r.seq counts within the pulse)
      row.pulse = pulse;
      rec.evaluation(row);
    };
    const std::unique_ptr<flight::Controller> controller = make_controller(p.at("controller"), c, rng, sink);

    flight::FlightCallbacks cb;
    const bool spin_decay = c.setup.model.spin_friction.model != dynamics::SpinFrictionModel::off;
    std::optional<flight::PulseRecord> lost;  // the pulse whose beam missed the map
    cb.on_pulse = [&](const flight::PulseRecord& r) {
      rec.trajectory(trajectory_row(r));
      if (spin_decay) rec.series("spin_radps", r.pulse, r.t_s, r.state.rates_b_radps.x());
      if (!r.captured) lost = r;
    };
    cb.stop_requested = [&] { return rec.stop_requested(); };
    const flight::FlightSummary sum = flight::fly(c.setup, c.initial, *controller, cb);
    if (sum.termination == flight::Termination::interrupted) throw Interrupted();

    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    rec.text_metric("termination", flight::to_string(sum.termination));
    rec.text_metric("controller", controller->name());
    rec.metric("mass_kg", c.flown.mass_kg);
    rec.metric("radius_m", c.flown.reference_radius_m);
    rec.metric("length_ratio", c.length_ratio);
    rec.metric("energy_J", c.flown.pulse.energy_J);
    rec.metric("max_altitude_m", sum.max_altitude_m);
    rec.metric("final_altitude_m", sum.final_state.position_m.x());
    rec.metric("final_vertical_velocity_mps", sum.final_state.velocity_E_mps().x());
    rec.metric("flight_time_s", sum.flight_time_s);
    rec.metric("pulses", static_cast<double>(sum.pulses));
    rec.metric("max_lateral_offset_m", sum.max_lateral_offset_m);
    rec.metric("max_lateral_offset_per_radius", sum.max_lateral_offset_m / c.flown.reference_radius_m);
    rec.metric("max_angular_offset_rad", sum.max_angular_offset_rad);
    rec.metric("max_angular_offset_deg", sum.max_angular_offset_rad * 180.0 / M_PI);
    rec.metric("evaluations", static_cast<double>(sum.evaluations));
    rec.metric("evaluations_per_pulse",
               sum.pulses > 0 ? static_cast<double>(sum.evaluations) / static_cast<double>(sum.pulses) : 0.0);
    rec.metric("wall_time_s", wall);
    rec.metric("wavelength_m", c.setup.decay.wavelength_m);
    rec.text_metric("spin_decay", dynamics::to_string(c.setup.model.spin_friction.model));
    constexpr double rpm = 60.0 / (2.0 * M_PI);
    const double p0 = c.initial.rates_b_radps.x(), p1 = sum.final_state.rates_b_radps.x();
    rec.metric("spin_initial_rpm", p0 * rpm);
    rec.metric("spin_final_rpm", p1 * rpm);
    rec.metric("spin_lost_fraction", p0 != 0.0 ? 1.0 - p1 / p0 : 0.0);
    record_map(rec, p, c, sum.termination == flight::Termination::beam_lost ? lost : std::nullopt);
  }

 private:
  // The map flown and, when the beam was lost, the edge of the map the incidence crossed.
  static void record_map(Recorder& rec, const json& p, const FlightCase& c,
                         const std::optional<flight::PulseRecord>& lost) {
    const impulse::DataMap& m = c.setup.map;
    rec.text_metric("map_file", p.value("map", std::string()));
    rec.text_metric("map_builder", m.builder);
    std::string resolution;
    for (const auto& [k, v] : m.resolution)
      resolution += (resolution.empty() ? "" : ", ") + k + "=" + fmt::format("{:.6g}", v);
    rec.text_metric("map_resolution", resolution.empty() ? "none recorded" : resolution);
    const auto commit = m.provenance.find("git_commit");
    rec.text_metric("map_commit", commit == m.provenance.end() ? "not recorded" : commit->second);
    rec.text_metric("map_similarity", impulse::to_string(c.map_similarity));
    if (!lost) return;
    const flight::BeamIncidence bi = flight::beam_incidence(lost->state, lost->aim);
    if (!bi.captured) {
      rec.text_metric("map_edge", "beam behind the vehicle's lateral plane (tilt >= 90 deg)");
      rec.text_metric("map_edge_axis", "behind");
      return;
    }
    const auto edge = impulse::crossed_edge(m, bi.incidence.y_m, bi.incidence.z_m, bi.incidence.tilt_rad);
    if (!edge) return;  // lost inside the map: cannot happen with beam_lost, said by its absence
    rec.text_metric("map_edge", edge->describe());
    rec.text_metric("map_edge_axis", edge->axis);
    rec.metric("map_edge_bound", edge->bound);
    rec.metric("map_edge_value", edge->value);
  }
};

}  // namespace

std::unique_ptr<StudyKind> make_flight_kind() {
  return std::make_unique<FlightKind>();
}

}  // namespace beamride::studies

// Multi-pulse flight (docs/flight.md, paper Section II.E–G). At each pulse t_k = k/f the controller
// chooses where the laser beam (a vertical line, parallel to X_E, at lateral position aim) hits the
// vehicle; the incidence relative to the vehicle (offset and tilt, core/impulse/incidence.hpp) is
// looked up in the data-map; the increments times the decay factor of Eqs. 10–11 are added to the
// velocities (Eqs. 8–9), the axial spin kept; the 6-DOF equations are integrated to the next pulse.
// The flight ends at a duration, an altitude, the ground, the top of the atmosphere model, or
// when the beam is lost (the incidence is outside the map).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/dynamics/integrator.hpp"
#include "core/dynamics/rigid_body.hpp"
#include "core/impulse/datamap.hpp"
#include "core/impulse/decay.hpp"
#include "core/impulse/incidence.hpp"
#include "core/vehicle/vehicle.hpp"

namespace beamride::flight {

// Lateral position of the beam axis in reference axes (Y_E, Z_E).
struct Aim {
  double y_m = 0, z_m = 0;
};

// altitude_table: a pulse finds the vehicle above the computed altitude factor's table (decay.altitude).
enum class Termination {
  duration,
  altitude,
  ground,
  beam_lost,
  pulses,
  atmosphere_top,
  altitude_table,
  interrupted
};
const char* to_string(Termination t);

struct StopConditions {
  double duration_s = 120.0;
  double altitude_m = std::numeric_limits<double>::infinity();
  std::int64_t max_pulses = 0;  // 0: no limit other than the duration
};

// The per-pulse evaluation function of the optimised controller (Eqs. 12–13):
//   Π = R0 if R_pre < R_Eth,i ≤ R0 for some i, else α,  R_Eth,i = (1 + step (i−1)) × base, i = 1..count,
// R the vehicle's lateral distance from the launch axis at this pulse (R_pre) and the next (R0), α
// the angle between the body axis and the beam at the next pulse. The smooth variant is
// Π = α + lateral_weight · R0 / base (no steps, for gradient methods). Either may add
// thrust_weight · max(0, 1 − ΔU_x / ΔU_x,axis), the share of the on-axis axial increment the candidate
// gives up (Π alone sees only attitude and drift; with a map whose thrust falls off the axis it would
// trade the climb for a level vehicle). thrust_weight = 0 (default) is the paper's Π.
enum class ObjectiveKind { paper, smooth };
struct ObjectiveOptions {
  ObjectiveKind kind = ObjectiveKind::paper;
  double threshold_base_m = 0.1;  // scaled by r/r0 for scaled vehicles when the study asks
  double threshold_step = 0.125;
  int threshold_count = 69;
  bool alpha_in_degrees = true;  // the paper's nomenclature gives α in degrees
  double lateral_weight = 1.0;   // smooth variant
  double thrust_weight = 0.0;    // both: weight of the lost share of the on-axis axial increment
  double lost_penalty = 1.0e3;   // Π of a candidate whose beam misses the map
};
double objective_value(const ObjectiveOptions& o, double r_pre_m, double r_next_m, double alpha_next_rad);
// The thrust term alone: thrust_weight · max(0, 1 − axial_increment / axial_increment_on_axis).
double thrust_penalty(const ObjectiveOptions& o, double axial_increment_mps,
                      double axial_increment_on_axis_mps);

struct FlightSetup {
  dynamics::Model model;
  impulse::DataMap map;  // already for this vehicle (impulse::scale_map)
  impulse::DecayParameters decay;
  double frequency_Hz = 26.0;
  dynamics::IntegrationOptions integration;
  StopConditions stop;
  ObjectiveOptions objective;
  bool keep_axial_spin = true;  // Section II.E: the blast never changes the axial spin
  // Throws std::invalid_argument naming the problem.
  void validate() const;
};

// A setup for vehicle v (already scaled, vehicle::scaled_vehicle): mass, inertia, drag on S with the
// moment length 2r, pulse frequency, the decay's beam waist (the vehicle's beam radius), wavelength
// and catch radius (r), the integrator (split at 10 ms for an axisymmetric body, else RK4 at
// 0.2 ms; with aerodynamic moment tables choose a step that resolves the nutation), the map scaled to v
// when it was made for another vehicle (impulse::scale_map: exact by similarity or extrapolated), and the
// decay's ρ0 the map's ambient density. Aerodynamic tables, stops and objective are left at defaults.
FlightSetup make_setup(const vehicle::Vehicle& v, const impulse::DataMap& map);

// The incidence of the beam at aim on the vehicle in state s; captured = false when the beam
// comes from behind the vehicle's lateral plane (tilt ≥ 90°).
struct BeamIncidence {
  impulse::Incidence incidence;
  bool captured = true;
};
BeamIncidence beam_incidence(const dynamics::State& s, const Aim& aim);

double lateral_offset_m(const dynamics::State& s);    // distance of the CoM from the launch axis
double angular_offset_rad(const dynamics::State& s);  // angle between body x and the beam (+X_E)

// Applies one pulse to s in place. Returns false (s unchanged) when the beam is lost.
struct PulseEffect {
  bool captured = false;
  impulse::Incidence incidence;
  double decay_factor = 1.0;
  impulse::Increment applied_body;  // after the decay factor and the spin rule
};
PulseEffect apply_pulse(const FlightSetup& setup, dynamics::State& s, const Aim& aim);

// One candidate laser position at this pulse, simulated to the next pulse: what the optimised
// controller's objective is made of. Thread-safe (pure).
struct CandidateOutcome {
  double objective = 0;
  bool captured = false;
  bool ground = false;
  dynamics::State next;
};
CandidateOutcome evaluate_candidate(const FlightSetup& setup, const dynamics::State& at_pulse, double t_s,
                                    const Aim& aim);

// ---- controllers ----
struct PulseContext {
  const FlightSetup& setup;
  const dynamics::State& state;  // at the pulse, before it
  double t_s;
  std::int64_t pulse;
};
struct Decision {
  Aim aim;
  double objective = std::numeric_limits<double>::quiet_NaN();  // Π of the chosen aim (optimised only)
  std::uint64_t evaluations = 0;
};
class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  virtual Decision decide(const PulseContext& context) = 0;
};

// The beam stays on the launch axis.
class FixedController final : public Controller {
 public:
  std::string name() const override { return "fixed"; }
  Decision decide(const PulseContext&) override { return {}; }
};

// The beam axis passes through the vehicle's centre of mass.
class TrackingController final : public Controller {
 public:
  std::string name() const override { return "tracking"; }
  Decision decide(const PulseContext& c) override;
};

// The per-pulse minimisation handed to a search (any optimizer): x = (dy, dz), the aim relative to
// the vehicle's lateral position, within ±search_radius_m. The controller fires the best candidate
// evaluated when the search reports a worse point.
struct PulseProblem {
  std::size_t dimension = 2;
  std::vector<double> lower, upper, start;
  std::function<double(const std::vector<double>& x)> evaluate;  // Π; thread-safe
  std::int64_t pulse = 0;
};
struct SearchOutcome {
  std::vector<double> x;
  double f = 0;
  std::uint64_t evaluations = 0;
};
using PulseSearch = std::function<SearchOutcome(const PulseProblem&)>;

class OptimizedController final : public Controller {
 public:
  // search_radius_m: half-width of the search box around the vehicle (the map's lateral extent
  // is a natural choice).
  OptimizedController(PulseSearch search, double search_radius_m, bool warm_start = false);
  std::string name() const override { return "optimized"; }
  Decision decide(const PulseContext& c) override;

 private:
  PulseSearch search_;
  double radius_;
  bool warm_start_;
  std::vector<double> previous_{0.0, 0.0};
};

// ---- the flight ----
struct PulseRecord {
  std::int64_t pulse = 0;
  double t_s = 0;
  dynamics::State state;  // at the pulse, before it
  double lateral_offset_m = 0;
  double angular_offset_rad = 0;
  Aim aim;
  double objective = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t evaluations = 0;
  double decay_factor = 1;
  bool captured = true;
};

struct FlightSummary {
  Termination termination = Termination::duration;
  std::int64_t pulses = 0;  // pulses fired and captured
  double flight_time_s = 0;
  dynamics::State final_state;
  double max_altitude_m = 0;
  double max_lateral_offset_m = 0;
  double max_angular_offset_rad = 0;
  std::uint64_t evaluations = 0;
};

struct FlightCallbacks {
  std::function<void(const PulseRecord&)> on_pulse;
  std::function<bool()> stop_requested;  // checked every pulse: ends with Termination::interrupted
};

dynamics::State launch_state(const FlightSetup& setup, const Eigen::Vector3d& initial_position_m,
                             double spin_radps, double initial_tilt_rad = 0.0);

FlightSummary fly(const FlightSetup& setup, const dynamics::State& initial, Controller& controller,
                  const FlightCallbacks& callbacks = {});

}  // namespace beamride::flight

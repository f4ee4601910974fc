#include "core/flight/flight.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/dynamics/atmosphere.hpp"

namespace beamride::flight {

const char* to_string(Termination t) {
  switch (t) {
    case Termination::duration:
      return "duration";
    case Termination::altitude:
      return "altitude";
    case Termination::ground:
      return "ground";
    case Termination::beam_lost:
      return "beam_lost";
    case Termination::pulses:
      return "pulses";
    case Termination::atmosphere_top:
      return "atmosphere_top";
    case Termination::altitude_table:
      return "altitude_table";
    case Termination::interrupted:
      return "interrupted";
  }
  return "unknown";
}

double objective_value(const ObjectiveOptions& o, double r_pre, double r_next, double alpha_rad) {
  const double alpha = o.alpha_in_degrees ? alpha_rad * 180.0 / std::numbers::pi : alpha_rad;
  if (o.kind == ObjectiveKind::smooth) return alpha + o.lateral_weight * r_next / o.threshold_base_m;
  // Eqs. 12–13: the vehicle crossed a threshold ring outwards during this interval.
  for (int i = 1; i <= o.threshold_count; ++i) {
    const double threshold = (1.0 + o.threshold_step * (i - 1)) * o.threshold_base_m;
    if (r_pre < threshold && r_next >= threshold) return r_next;
  }
  return alpha;
}

double thrust_penalty(const ObjectiveOptions& o, double axial, double axial_on_axis) {
  if (!(axial_on_axis > 0)) return 0.0;
  return o.thrust_weight * std::max(0.0, 1.0 - axial / axial_on_axis);
}

void FlightSetup::validate() const {
  model.validate();
  map.validate();
  if (!(frequency_Hz > 0) || !std::isfinite(frequency_Hz))
    throw std::invalid_argument("flight: pulse frequency must be > 0 Hz");
  if (!(stop.duration_s > 0)) throw std::invalid_argument("flight: stop duration must be > 0 s");
  if (!(objective.threshold_base_m > 0)) throw std::invalid_argument("flight: threshold base must be > 0 m");
  if (!(objective.thrust_weight >= 0)) throw std::invalid_argument("flight: thrust weight must be >= 0");
  if (!(decay.wavelength_m > 0) || !std::isfinite(decay.wavelength_m))
    throw std::invalid_argument("flight: the beam's wavelength must be a finite number > 0 m");
  if (decay.altitude == impulse::AltitudeFactor::computed) decay.table.validate();
}

FlightSetup make_setup(const vehicle::Vehicle& v, const impulse::DataMap& map) {
  FlightSetup f;
  f.model.mass_kg = v.mass_kg;
  f.model.inertia_kgm2 = {v.inertia_kgm2[0], v.inertia_kgm2[1], v.inertia_kgm2[2]};
  f.model.aero.reference_area_m2 = v.reference_area_m2;
  f.model.aero.reference_length_m = 2.0 * v.reference_radius_m;
  f.model.aero.drag_coefficient = v.drag_coefficient;
  f.frequency_Hz = v.pulse.frequency_Hz;
  f.decay.waist_m = v.beam.radius_m;
  f.decay.wavelength_m = v.beam.wavelength_m;
  f.decay.catch_radius_m = v.reference_radius_m;
  f.model.spin_friction.radius_m = v.reference_radius_m;
  // The split integrator is exact for the spin and needs steps only for drag and gravity (4 per
  // interval at 26 Hz; docs/flight.md shows the step study). Non-axisymmetric inertia: RK4.
  if (std::abs(v.inertia_kgm2[1] - v.inertia_kgm2[2]) <= 1e-12 * v.inertia_kgm2[1]) {
    f.integration.method = dynamics::Method::split;
    f.integration.max_step_s = 1.0e-2;
  }
  // The map's own vehicle flies it as it is; another is similar to it or extrapolated
  // (impulse::scale_map). The decay refers the density to the air the map was computed in.
  f.map = impulse::scale_map(map, {v.mass_kg, v.pulse.energy_J, v.reference_radius_m, v.inertia_kgm2});
  f.decay.density0_kgm3 = map.ambient_density_kgm3;
  return f;
}

double lateral_offset_m(const dynamics::State& s) {
  return std::hypot(s.position_m.y(), s.position_m.z());
}

double angular_offset_rad(const dynamics::State& s) {
  const Eigen::Vector3d a = s.axis_E();
  return std::atan2(std::hypot(a.y(), a.z()), a.x());
}

BeamIncidence beam_incidence(const dynamics::State& s, const Aim& aim) {
  BeamIncidence out;
  const Eigen::Matrix3d c = s.attitude.toRotationMatrix();
  const Eigen::Vector3d axis = c.col(0);
  if (!(axis.x() > 1e-9)) {
    out.captured = false;
    return out;
  }
  // Where the beam line (X, aim.y, aim.z) crosses the plane through the CoM normal to the body axis.
  const Eigen::Vector3d& r = s.position_m;
  const double x = r.x() + ((r.y() - aim.y_m) * axis.y() + (r.z() - aim.z_m) * axis.z()) / axis.x();
  const Eigen::Vector3d offset_b = c.transpose() * (Eigen::Vector3d(x, aim.y_m, aim.z_m) - r);
  const Eigen::Vector3d dir_b = c.row(0).transpose();  // +X_E in body axes
  out.incidence = impulse::incidence_from_body({dir_b.x(), dir_b.y(), dir_b.z()}, offset_b.y(), offset_b.z());
  return out;
}

PulseEffect apply_pulse(const FlightSetup& setup, dynamics::State& s, const Aim& aim) {
  PulseEffect e;
  const BeamIncidence bi = beam_incidence(s, aim);
  e.incidence = bi.incidence;
  if (!bi.captured) return e;
  const auto inc = impulse::interpolate(setup.map, bi.incidence.y_m, bi.incidence.z_m, bi.incidence.tilt_rad);
  if (!inc) return e;
  e.captured = true;
  const double h = s.position_m.x();
  const double rho = setup.model.atmosphere ? dynamics::ussa1976_density_kgm3(h) : setup.decay.density0_kgm3;
  e.decay_factor = impulse::decay_factor(setup.decay, h, rho);
  impulse::Increment b = impulse::to_body(*inc, bi.incidence.roll_rad);
  for (int k = 0; k < 3; ++k) {
    b.dU_mps[k] *= e.decay_factor;
    b.dOmega_radps[k] *= e.decay_factor;
  }
  if (setup.keep_axial_spin) b.dOmega_radps[0] = 0.0;
  e.applied_body = b;
  // Eqs. 8–11: U_e = U_ec + ΔU_e and Ω_e = Ω_ec + ΔΩ_e in reference axes. At the instant of the
  // pulse the attitude is fixed, so adding C ΔU_b to C U_b is adding ΔU_b in body axes.
  s.velocity_b_mps += Eigen::Vector3d(b.dU_mps[0], b.dU_mps[1], b.dU_mps[2]);
  s.rates_b_radps += Eigen::Vector3d(b.dOmega_radps[0], b.dOmega_radps[1], b.dOmega_radps[2]);
  return e;
}

CandidateOutcome evaluate_candidate(const FlightSetup& setup, const dynamics::State& at_pulse, double t_s,
                                    const Aim& aim) {
  CandidateOutcome out;
  dynamics::State s = at_pulse;
  const PulseEffect e = apply_pulse(setup, s, aim);
  out.captured = e.captured;
  if (!e.captured) {
    out.objective = setup.objective.lost_penalty;
    out.next = at_pulse;
    return out;
  }
  const double period = 1.0 / setup.frequency_Hz;
  const dynamics::IntegrationResult r =
      dynamics::integrate(setup.model, s, t_s, t_s + period, setup.integration);
  out.next = r.state;
  out.ground = r.hit_ground;
  // A candidate that does not keep the vehicle off the ground (too little axial impulse where this
  // aim puts the beam) is as bad as one that misses the map: Π alone only sees the attitude.
  if (r.hit_ground) {
    out.objective = setup.objective.lost_penalty;
    return out;
  }
  out.objective = objective_value(setup.objective, lateral_offset_m(at_pulse), lateral_offset_m(r.state),
                                  angular_offset_rad(r.state));
  if (setup.objective.thrust_weight > 0) {
    // The on-axis increment under the same decay: what a centred, aligned beam would give here.
    const auto axis = impulse::interpolate(setup.map, 0.0, 0.0, 0.0);
    if (axis)
      out.objective +=
          thrust_penalty(setup.objective, e.applied_body.dU_mps[0], axis->dU_mps[0] * e.decay_factor);
  }
  return out;
}

Decision TrackingController::decide(const PulseContext& c) {
  Decision d;
  d.aim = {c.state.position_m.y(), c.state.position_m.z()};
  return d;
}

OptimizedController::OptimizedController(PulseSearch search, double radius, bool warm_start)
    : search_(std::move(search)), radius_(radius), warm_start_(warm_start) {
  if (!search_) throw std::invalid_argument("optimized controller: no search given");
  if (!(radius_ > 0)) throw std::invalid_argument("optimized controller: search radius must be > 0 m");
}

Decision OptimizedController::decide(const PulseContext& c) {
  const double y0 = c.state.position_m.y(), z0 = c.state.position_m.z();
  PulseProblem p;
  p.lower = {-radius_, -radius_};
  p.upper = {radius_, radius_};
  p.start = warm_start_ ? previous_ : std::vector<double>{0.0, 0.0};
  p.pulse = c.pulse;
  const FlightSetup& setup = c.setup;
  const dynamics::State& state = c.state;
  const double t = c.t_s;
  // The controller fires the best candidate evaluated, whatever point the optimizer reports (an
  // interior-point method may end on a worse iterate than one it tried).
  struct Best {
    std::mutex mutex;
    double f = std::numeric_limits<double>::infinity();
    std::vector<double> x;
  } best;
  p.evaluate = [&setup, &state, t, y0, z0, &best](const std::vector<double>& x) {
    const double f = evaluate_candidate(setup, state, t, Aim{y0 + x[0], z0 + x[1]}).objective;
    std::lock_guard lock(best.mutex);
    if (f < best.f || (f == best.f && best.x.empty())) {
      best.f = f;
      best.x = x;
    }
    return f;
  };
  SearchOutcome o = search_(p);
  if (!best.x.empty() && !(o.f <= best.f)) {
    o.x = best.x;
    o.f = best.f;
  }
  if (o.x.size() != 2) throw std::runtime_error("optimized controller: the search returned no point");
  previous_ = o.x;
  Decision d;
  d.aim = {y0 + o.x[0], z0 + o.x[1]};
  d.objective = o.f;
  d.evaluations = o.evaluations;
  return d;
}

dynamics::State launch_state(const FlightSetup&, const Eigen::Vector3d& position, double spin_radps,
                             double tilt_rad) {
  dynamics::State s;
  s.position_m = position;
  // Initial tilt about body z: the nose leans towards +Y_E.
  s.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitZ()));
  s.rates_b_radps = {spin_radps, 0.0, 0.0};
  return s;
}

FlightSummary fly(const FlightSetup& setup, const dynamics::State& initial, Controller& controller,
                  const FlightCallbacks& cb) {
  setup.validate();
  FlightSummary sum;
  dynamics::State s = initial;
  const double period = 1.0 / setup.frequency_Hz;
  const std::int64_t max_pulses =
      setup.stop.max_pulses > 0 ? setup.stop.max_pulses : std::numeric_limits<std::int64_t>::max();
  auto track = [&sum](const dynamics::State& st) {
    sum.max_altitude_m = std::max(sum.max_altitude_m, st.position_m.x());
    sum.max_lateral_offset_m = std::max(sum.max_lateral_offset_m, lateral_offset_m(st));
    sum.max_angular_offset_rad = std::max(sum.max_angular_offset_rad, angular_offset_rad(st));
  };
  track(s);
  for (std::int64_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * period;
    sum.flight_time_s = t;
    sum.final_state = s;
    if (s.position_m.x() >= setup.stop.altitude_m) {
      sum.termination = Termination::altitude;
      break;
    }
    if (t >= setup.stop.duration_s - 1e-9 * period) {
      sum.termination = Termination::duration;
      break;
    }
    if (k >= max_pulses) {
      sum.termination = Termination::pulses;
      break;
    }
    if (s.position_m.x() > dynamics::ussa_top_altitude_m - 1000.0) {
      sum.termination = Termination::atmosphere_top;
      break;
    }
    if (setup.decay.altitude == impulse::AltitudeFactor::computed &&
        setup.decay.model != impulse::DecayModel::none && !setup.decay.table.covers(s.position_m.x())) {
      sum.termination = Termination::altitude_table;
      break;
    }
    if (cb.stop_requested && cb.stop_requested()) {
      sum.termination = Termination::interrupted;
      break;
    }
    PulseRecord rec;
    rec.pulse = k;
    rec.t_s = t;
    rec.state = s;
    rec.lateral_offset_m = lateral_offset_m(s);
    rec.angular_offset_rad = angular_offset_rad(s);
    const Decision d = controller.decide(PulseContext{setup, s, t, k});
    rec.aim = d.aim;
    rec.objective = d.objective;
    rec.evaluations = d.evaluations;
    sum.evaluations += d.evaluations;
    const PulseEffect e = apply_pulse(setup, s, d.aim);
    rec.captured = e.captured;
    rec.decay_factor = e.decay_factor;
    if (cb.on_pulse) cb.on_pulse(rec);
    if (!e.captured) {
      sum.termination = Termination::beam_lost;
      break;
    }
    ++sum.pulses;
    const double t_next = std::min(t + period, setup.stop.duration_s);
    const dynamics::IntegrationResult r = dynamics::integrate(setup.model, s, t, t_next, setup.integration);
    s = r.state;
    track(s);
    if (r.hit_ground) {
      sum.flight_time_s = r.t_s;
      sum.final_state = s;
      sum.termination = Termination::ground;
      break;
    }
    if (t_next < t + period) {  // the duration ends between two pulses
      sum.flight_time_s = t_next;
      sum.final_state = s;
      sum.termination = Termination::duration;
      break;
    }
  }
  return sum;
}

}  // namespace beamride::flight

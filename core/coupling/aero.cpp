#include "core/coupling/aero.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <numbers>
#include <stdexcept>

#include "core/coupling/pulse_grid.hpp"

namespace beamride::coupling {

const char* to_string(AeroMethod m) {
  return m == AeroMethod::steady ? "steady" : "time-accurate";
}

AeroMethod aero_method_from_string(const std::string& s) {
  if (s == "steady") return AeroMethod::steady;
  if (s == "time-accurate") return AeroMethod::time_accurate;
  throw std::invalid_argument("unknown aero method '" + s + "' (expected steady or time-accurate)");
}

void AeroSetup::validate() const {
  auto bad = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument(field + ": " + what);
  };
  if (body) {
    if (!(body->x_max_m > body->x_min_m && body->radius_m > 0.0))
      bad("body", "an axial range and a positive radius");
  } else {
    geometry.validate();
  }
  if (!(vehicle.reference_radius_m > 0.0)) bad("reference_radius_m", "must be positive");
  if (!(vehicle.reference_area_m2 > 0.0)) bad("reference_area_m2", "must be positive");
  if (!(mach > 0.0 && mach < 5.0)) bad("mach", "in (0, 5)");
  if (!(alpha_rad >= 0.0 && alpha_rad <= 0.5 * std::numbers::pi)) bad("alpha_deg", "in [0, 90]");
  if (mode == PulseMode::axisymmetric && alpha_rad != 0.0) bad("mode", "axisymmetric needs alpha_deg = 0");
  if (cells_per_radius < 2) bad("resolution", "at least 2 cells per radius");
  for (double m : {margins.lateral, margins.upstream, margins.downstream})
    if (!(m > 0.0)) bad("domain", "margins must be positive");
  if (!(ambient_density_kgm3 > 0.0) || !(ambient_pressure_Pa > 0.0))
    bad("altitude_m", "an atmosphere with air");
  if (turbulence && !viscous) bad("turbulence", "needs viscous flow");
  if (viscous && solver.walls == cfd::WallModel::cut_cell)
    bad("walls", "staircase with viscous flow (cut-cell walls are inviscid only, docs/cfd.md)");
  if (average_iterations < 1) bad("average_iterations", "at least 1");
  if (method == AeroMethod::time_accurate &&
      !(duration_lengths > 0.0 && average_lengths > 0.0 && average_lengths < duration_lengths))
    bad("average_lengths", "in (0, duration_lengths)");
  if (max_steps < 1) bad("max_steps", "at least 1");
  if (!(steady.tolerance > 0.0 && steady.tolerance < 1.0) || steady.max_iterations < 1)
    bad("steady", "tolerance in (0, 1) and max_iterations >= 1");
}

double minimum_aero_steps(const AeroSetup& s, const PulseEstimate& e) {
  if (s.method == AeroMethod::steady) return double(s.steady.max_iterations);
  const double c0 = std::sqrt(s.solver.gamma * s.ambient_pressure_Pa / s.ambient_density_kgm3);
  const double speed = s.mach * c0, length = 2.0 * s.vehicle.reference_radius_m;
  return s.duration_lengths * (length / speed) * (speed + c0) / (s.solver.cfl * e.spacing_m);
}

PulseEstimate estimate_aero(const AeroSetup& s) {
  s.validate();
  const PulseMode mode = s.mode == PulseMode::automatic
                             ? (s.alpha_rad == 0.0 ? PulseMode::axisymmetric : PulseMode::three_d)
                             : s.mode;
  const vehicle::LightcraftGeometry& g = s.geometry;
  const double r = s.vehicle.reference_radius_m;
  const double body_lo = s.body ? s.body->x_min_m : g.body_x(g.spike_tip_station_m());
  const double body_hi = s.body ? s.body->x_max_m : g.body_x(g.nose_station_m);
  const double body_r = s.body ? s.body->radius_m : g.shroud_outer_radius_m;
  // the stream lies in the x-y plane: z -> -z is a symmetry
  return detail::block_layout(mode, mode == PulseMode::three_d && s.symmetry_plane,
                              body_lo - s.margins.downstream * r, body_hi + s.margins.upstream * r,
                              body_r + s.margins.lateral * r, r / s.cells_per_radius);
}

cfd::Primitive aero_freestream(const AeroSetup& s) {
  const double a = std::sqrt(s.solver.gamma * s.ambient_pressure_Pa / s.ambient_density_kgm3);
  const double v = s.mach * a;
  return {s.ambient_density_kgm3,
          {-v * std::cos(s.alpha_rad), -v * std::sin(s.alpha_rad), 0.0},
          s.ambient_pressure_Pa};
}

AeroCoefficients aero_coefficients(const Eigen::Vector3d& f, const Eigen::Vector3d& m, double alpha,
                                   double qs, double qsl) {
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  AeroCoefficients c;
  c.drag = -(f.x() * ca + f.y() * sa) / qs;
  c.lift = (f.x() * sa - f.y() * ca) / qs;
  c.axial = -f.x() / qs;
  c.normal = -f.y() / qs;
  c.pitching_moment = -m.z() / qsl;
  return c;
}

AeroResult run_aero(const AeroSetup& s, const std::function<bool()>& should_stop) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  AeroResult res;
  res.grid = estimate_aero(s);
  const PulseEstimate& plan = res.grid;
  detail::check_memory(plan, s.max_memory_bytes);
  const bool axisym = plan.mode == PulseMode::axisymmetric;
  const cfd::Primitive stream = aero_freestream(s);
  cfd::SolverOptions sopt = s.solver;
  sopt.viscous = s.viscous;
  cfd::Solver solver(detail::make_grid(plan), sopt, detail::make_boundaries(plan, stream));
  solver.initialize([&](const cfd::Vec3&) { return stream; });
  if (s.body)  // no-slip walls at rest when viscous
    solver.set_body(axisym ? s.body->shape_meridian : s.body->shape_3d);
  else
    solver.set_body(detail::vehicle_shape(s.geometry, axisym));
  const double t_inf = stream.p / (stream.rho * sopt.gas.gas_constant);
  const double mu = sopt.gas.viscosity(t_inf);
  if (s.turbulence)
    solver.set_turbulence(cfd::SaVariant::sa_neg, 3.0 * mu / stream.rho, 3.0 * mu / stream.rho);

  const double r = s.vehicle.reference_radius_m;
  res.speed_mps = cfd::norm(stream.velocity);
  res.dynamic_pressure_Pa = 0.5 * stream.rho * res.speed_mps * res.speed_mps;
  res.reference_area_m2 = s.vehicle.reference_area_m2;
  res.reference_length_m = 2.0 * r;
  res.reynolds = stream.rho * res.speed_mps * res.reference_length_m / mu;
  const double qs = res.dynamic_pressure_Pa * res.reference_area_m2, qsl = qs * res.reference_length_m;

  // the whole vehicle's load of each iterate (steady) or step (time accurate)
  struct Load {
    long n;         // iteration or step
    double weight;  // 1 or the step's dt
    Eigen::Vector3d f, m;
  };
  std::deque<Load> window;
  auto whole = [&](const cfd::Vec3& force, const cfd::Vec3& moment) {
    const cfd::ForceMoment w = detail::whole_vehicle_load({force, moment}, plan);
    return std::pair<Eigen::Vector3d, Eigen::Vector3d>{{w.force[0], w.force[1], w.force[2]},
                                                       {w.moment[0], w.moment[1], w.moment[2]}};
  };
  const double fluid = double(plan.cell_count - solver.body()->solid_cells());
  if (s.method == AeroMethod::steady) {
    // A converged march's last iterate is the steady state; otherwise the mean over the last
    // average_iterations, never reaching into the march's first half (the start-up transient).
    const auto monitor = [&](const cfd::ResidualRecord& rec) {
      const auto [f, m] = whole(rec.wall_force, rec.wall_moment);
      res.history.push_back(
          {rec.iteration, double(rec.iteration), rec.density, aero_coefficients(f, m, s.alpha_rad, qs, qsl)});
      window.push_back({rec.iteration, 1.0, f, m});
      const long keep_from = std::max(rec.iteration - s.average_iterations + 1, rec.iteration / 2);
      while (window.size() > 1 && window.front().n < keep_from) window.pop_front();
      if (should_stop && should_stop()) throw PulseStopped();
    };
    res.march = solver.solve_steady(s.steady, monitor);
    if (window.empty()) throw std::logic_error("run_aero: the march recorded no iterate");
    if (res.march.converged) window.erase(window.begin(), window.end() - 1);
    res.cell_updates_per_s =
        res.march.wall_s > 0.0 ? fluid * double(res.march.iterations) / res.march.wall_s : 0.0;
  } else {
    // Time accurate from the impulsive start: the loads of every step, averaged in time over the last
    // average_lengths of travel (L/V each).
    const double t_ref = res.reference_length_m / res.speed_mps;
    const double t_end = s.duration_lengths * t_ref, t_avg = t_end - s.average_lengths * t_ref;
    const auto tf = Clock::now();
    solver.advance(t_end, s.max_steps, [&] {
      const auto [f, m] = whole(solver.wall_load().force, solver.wall_load().moment);
      res.history.push_back(
          {solver.steps(), solver.time(), 0.0, aero_coefficients(f, m, s.alpha_rad, qs, qsl)});
      if (solver.time() > t_avg) window.push_back({solver.steps(), solver.last_dt(), f, m});
      if (should_stop && should_stop()) throw PulseStopped();
    });
    res.steps = solver.steps();
    res.time_s = solver.time();
    res.reached_end = solver.time() >= t_end;
    if (!res.reached_end)
      throw std::runtime_error("max_steps: the flow took " + std::to_string(res.steps) + " steps to " +
                               std::to_string(solver.time() / t_ref) + " passage times L/V of its " +
                               std::to_string(s.duration_lengths) + " (duration_lengths)");
    if (window.empty()) throw std::logic_error("run_aero: no step in the averaging window");
    res.march.wall_s = std::chrono::duration<double>(Clock::now() - tf).count();
    res.cell_updates_per_s = res.march.wall_s > 0.0 ? fluid * double(res.steps) / res.march.wall_s : 0.0;
  }

  Eigen::Vector3d f = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero();
  double weights = 0.0;
  AeroCoefficients lo, hi;
  bool first = true;
  for (const Load& l : window) {
    f += l.weight * l.f, m += l.weight * l.m, weights += l.weight;
    const AeroCoefficients c = aero_coefficients(l.f, l.m, s.alpha_rad, qs, qsl);
    for (auto member : {&AeroCoefficients::drag, &AeroCoefficients::lift, &AeroCoefficients::axial,
                        &AeroCoefficients::normal, &AeroCoefficients::pitching_moment}) {
      lo.*member = first ? c.*member : std::min(lo.*member, c.*member);
      hi.*member = first ? c.*member : std::max(hi.*member, c.*member);
    }
    first = false;
  }
  res.averaged_iterations = long(window.size());
  if (s.method == AeroMethod::time_accurate) res.averaged_time_s = weights;  // the steps' dt
  res.force_N = f / weights;
  res.moment_Nm = m / weights;
  res.mean = aero_coefficients(res.force_N, res.moment_Nm, s.alpha_rad, qs, qsl);
  res.spread = {hi.drag - lo.drag, hi.lift - lo.lift, hi.axial - lo.axial, hi.normal - lo.normal,
                hi.pitching_moment - lo.pitching_moment};
  res.last = res.history.back().c;
  res.solid_cells = solver.body()->solid_cells();
  res.wall_faces = solver.body()->wall_faces();
  if (const cfd::CutCellGeometry* cut = solver.body()->cut_cells()) res.cut_cells = cut->cells().size();
  res.threads = solver.threads();
  res.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return res;
}

}  // namespace beamride::coupling

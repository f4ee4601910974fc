// The coupled pulse's parts that the uniform block (pulse.cpp) and the forest (pulse_forest.cpp) share:
// the traced beam, the rigid body, the time loop with its end criteria, and the result fields that
// follow from the history (core/coupling/pulse.hpp, docs/coupling.md). Internal to core/coupling.
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

#include "core/coupling/coupled_body.hpp"
#include "core/coupling/pulse.hpp"
#include "core/coupling/pulse_grid.hpp"
#include "core/optics/ray_tracer.hpp"

namespace beamride::coupling::detail {

// The beam traced through the case's optics into res (beam and absorbed energy, t*); throws
// std::invalid_argument ("placement: ...") when it deposits nothing.
optics::TraceResult trace_beam(const PulseSetup& setup, PulseResult& res);
// The vehicle as a rigid body (mass, inertia, gravity, the spin's gyroscopic term).
RigidBody rigid_body(const PulseSetup& setup);
// A step's sample into the history, the peak force; true when the force has stayed below
// end_force_fraction of the peak for end_quiet_tstar (end_reason "force").
bool end_of_pulse(const PulseSetup& setup, const CoupledStep& s, const RigidBody& body, double* quiet_since,
                  PulseResult& res);
// The result fields of the body's end state and the history (dU, rates, body axes, interaction times,
// k_b); cell_updates: the cells the steps updated (their sum over the steps).
void finish_pulse(const PulseSetup& setup, const RigidBody& body, double t, double cell_updates,
                  PulseResult& res);

// The ambient air at rest in the solver, the vehicle's solids with their wall parts (the surface part
// nearest the point just off each wall: docs/coupling.md, "Impulse by part"; with setup.wall_bins each
// part's bins, wall_profile.hpp); returns each wall part's load of the air at rest (whole vehicle),
// which the parts' impulses leave out.
template <class FlowSolver>
std::vector<Eigen::Vector3d> vehicle_in_still_air(FlowSolver& solver, const PulseSetup& setup,
                                                  const PulseEstimate& plan, const cfd::SolidShape& shape) {
  const bool axisym = plan.mode == PulseMode::axisymmetric;
  const cfd::Primitive ambient{setup.ambient_density_kgm3, {0, 0, 0}, setup.ambient_pressure_Pa};
  solver.initialize([&](const cfd::Vec3&) { return ambient; });
  solver.set_body(shape);
  const int bins = std::max(1, setup.wall_bins);
  solver.set_wall_parts(vehicle::kSurfaceParts * bins, wall_part_of(setup.geometry, axisym, bins));
  std::vector<Eigen::Vector3d> ambient_part_N;
  for (const cfd::ForceMoment& l : solver.current_wall_load_by_part()) {
    const cfd::Vec3 f = whole_vehicle_load(l, plan).force;
    ambient_part_N.emplace_back(f[0], f[1], f[2]);
  }
  return ambient_part_N;
}

// When the pictures of FlowSnapshots are due: the returned function, called with the flow's time at the
// start, after each step and at the end (run_coupled's pictures), calls take(solver, t_s, index) after
// the step that reaches the next time (res.tstar_s read at each call), once for several times passed
// within one step, and at the end for the final flow if a time is left. A no-op without take; solver
// and take must outlive the returned function.
template <class FlowSolver>
std::function<void(double t_s, bool at_end)> picture_clock(
    const std::vector<double>& times_tstar, const PulseResult& res, FlowSolver& solver,
    const std::function<void(FlowSolver&, double t_s, int index)>& take) {
  if (!take) return [](double, bool) {};
  return [&times_tstar, &res, &solver, &take, next = std::size_t(0), last = -1.0](double now,
                                                                                  bool at_end) mutable {
    if (next >= times_tstar.size() || now <= last) return;
    if (!at_end && now < times_tstar[next] * res.tstar_s) return;
    take(solver, now, int(next));
    last = now;
    while (++next < times_tstar.size() && now >= times_tstar[next] * res.tstar_s) {
    }
    if (at_end) next = times_tstar.size();
  };
}

// Flow and body together until the force criterion, max_tstar or max_steps, on either solver:
// the impulses (total and by part, the ambient parts' loads taken out), the history and the end fields
// into res (res.grid is the plan); pictures(t, at_end) at the start, after each step and at the end;
// cells() before each step the cells it will update. Throws PulseStopped when should_stop says so.
template <class FlowSolver>
void run_coupled(FlowSolver& solver, const PulseSetup& setup,
                 const std::vector<Eigen::Vector3d>& ambient_part_N, PulseResult& res,
                 const std::function<bool()>& should_stop,
                 const std::function<void(double t_s, bool at_end)>& pictures,
                 const std::function<double()>& cells) {
  const PulseEstimate& plan = res.grid;
  CoupledBody<FlowSolver> coupled(
      solver, rigid_body(setup), [&](const cfd::ForceMoment& l) { return whole_vehicle_load(l, plan); },
      plan.mode != PulseMode::axisymmetric && setup.rotation_feedback);
  const auto tf = std::chrono::steady_clock::now();
  const double t_max = setup.max_tstar * res.tstar_s;
  double quiet_since = -1.0, cell_updates = 0.0;
  const int bins = std::max(1, setup.wall_bins);
  const bool profile = setup.wall_bins > 0;
  if (profile)
    res.wall_impulse_Ns.assign(std::size_t(vehicle::kSurfaceParts * bins), Eigen::Vector3d::Zero());
  res.history.push_back({});
  res.end_reason = "time_limit";
  pictures(coupled.time(), false);
  while (coupled.time() < t_max && res.steps < setup.max_steps) {
    cell_updates += cells();
    const CoupledStep s = coupled.step(t_max);
    ++res.steps;
    pictures(coupled.time(), false);
    res.impulse_Ns += s.dt_s * s.force_N;
    res.angular_impulse_Nms += s.dt_s * s.moment_Nm;
    const std::vector<cfd::ForceMoment>& parts = solver.wall_load_by_part();
    for (int q = 0; q < vehicle::kSurfaceParts; ++q) {
      Eigen::Vector3d part = Eigen::Vector3d::Zero();
      for (int b = 0; b < bins; ++b) {
        const std::size_t w = std::size_t(q * bins + b);
        const cfd::Vec3 f = whole_vehicle_load(parts[w], plan).force;
        const Eigen::Vector3d load = Eigen::Vector3d(f[0], f[1], f[2]) - ambient_part_N[w];
        if (profile) res.wall_impulse_Ns[w] += s.dt_s * load;
        part += load;
      }
      res.part_impulse_Ns[q] += s.dt_s * part;
    }
    if (end_of_pulse(setup, s, coupled.body(), &quiet_since, res)) break;
    if (should_stop && res.steps % 8 == 0 && should_stop()) throw PulseStopped();
  }
  if (res.end_reason != "force" && coupled.time() < t_max) res.end_reason = "max_steps";
  pictures(coupled.time(), true);
  res.flow_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tf).count();
  finish_pulse(setup, coupled.body(), coupled.time(), cell_updates, res);
}

}  // namespace beamride::coupling::detail

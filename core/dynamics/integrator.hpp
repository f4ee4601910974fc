// Time integration of the 6-DOF equations: classical RK4 with a fixed maximum step; each call
// covers [t0, t1] in equal steps so that it stops exactly at t1 (the next pulse time). The quaternion
// is renormalised after every step.
#pragma once

#include "core/dynamics/rigid_body.hpp"

namespace beamride::dynamics {

struct IntegrationOptions {
  double max_step_s = 2.0e-4;  // see docs/flight.md for the step study at 10,000 rpm
  bool stop_at_ground = true;  // end when the altitude becomes negative after t0
};

struct IntegrationResult {
  State state;
  double t_s = 0;
  bool hit_ground = false;  // the state is then at the crossing (linear within the last step)
  int steps = 0;
};

// One RK4 step of size dt.
StateVector rk4_step(const Model& model, const StateVector& y, double dt);

IntegrationResult integrate(const Model& model, const State& start, double t0_s, double t1_s,
                            const IntegrationOptions& options = {});

}  // namespace beamride::dynamics

// Time integration of the 6-DOF equations. Each call covers [t0, t1] in equal steps so that it
// stops exactly at t1 (the next pulse time).
//
// rk4:   classical RK4 on the 13 body-axis state variables of Eqs. 2–7; the quaternion is
//        renormalised after every step. General (any inertia); the 10,000-rpm spin sets the step
//        (P dt ≈ 0.2 at 2e-4 s).
// split: Strang splitting for an axisymmetric body (Iyy = Izz) — translation (RK4 on r_E, v_E
//        with the attitude frozen) for h/2, torque half-kick, the exact torque-free rotation
//        of an axisymmetric rigid body for h (rotation about the fixed angular momentum at |H|/It
//        composed with the body roll at P (It − Ia)/It), torque half-kick, translation for h/2.
//        Second order in the torques and in the attitude–translation coupling, exact for the
//        gyroscopic motion, so the step is set by the aerodynamics and gravity, not by the spin.
//        With drag only (no C_N/C_m/C_mq tables) translation does not depend on the attitude and
//        the only torque is the gravity gradient (~1e-11 N m), so steps of a few ms are accurate.
#pragma once

#include "core/dynamics/rigid_body.hpp"

namespace beamride::dynamics {

enum class Method { rk4, split };
const char* to_string(Method m);
Method method_from_string(const char* s);  // throws std::invalid_argument

struct IntegrationOptions {
  Method method = Method::rk4;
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

// One split step of size h (Iyy must equal Izz). Exposed for tests.
State split_step(const Model& model, const State& s, double h);

// Exact torque-free rotation of an axisymmetric body (Iyy = Izz) over time h: attitude and body rates.
void free_rotation(const Eigen::Vector3d& inertia_kgm2, Eigen::Quaterniond& attitude,
                   Eigen::Vector3d& rates_b, double h);

IntegrationResult integrate(const Model& model, const State& start, double t0_s, double t1_s,
                            const IntegrationOptions& options = {});

}  // namespace beamride::dynamics

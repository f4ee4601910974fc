// A rigid body coupled to the flow solver, step by step (core/coupling/pulse.hpp, docs/coupling.md):
// the flow is solved in the frame that translates with the body's centre of mass; after each flow
// step the body takes the step's wall load (plus gravity) and the gas is shifted by the body's
// velocity change (the exact integral of the frame's inertial force −ρ dV/dt); the body's rotation
// about the transverse axes becomes the walls' velocity Ω × r. Kept apart from the lightcraft so the
// verification cases (a free slab in a shock tube, a free body in a periodic box) run the same code.
#pragma once

#include <Eigen/Dense>

#include <functional>
#include <stdexcept>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::coupling {

// The rigid body during the pulse, in the non-spinning frame of its initial body axes: translation
// by the load and gravity, the transverse rates by the moment (Euler's equations, with the gyroscopic
// term of a constant axial spin when `spin` is non-zero). Explicit per flow step: the step's load is
// the exact average of the wall momentum flux over the step, so ΔU = ∫F dt / m + g t exactly.
struct RigidBody {
  double mass = 1.0;
  Eigen::Vector3d inertia = Eigen::Vector3d::Ones();
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // m/s², frame axes
  double spin = 0.0;                                  // rad/s, in the gyroscopic term only
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d rates = Eigen::Vector3d::Zero();   // x: the axial change (reported, not applied)
  Eigen::Vector3d turned = Eigen::Vector3d::Zero();  // ∫ (0, q, r) dt

  // Advances by dt under the load; returns the velocity change.
  Eigen::Vector3d advance(const Eigen::Vector3d& force, const Eigen::Vector3d& moment, double dt);
};

struct CoupledStep {
  double t_s = 0, dt_s = 0;
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();    // on the whole body
  Eigen::Vector3d moment_Nm = Eigen::Vector3d::Zero();  // about the centre of mass
};

// Shifts the gas velocity of every fluid cell by dv, keeping its internal energy: the frame that
// moves with the centre of mass changed velocity by -dv. On the forest: every leaf cell with fluid
// (kappa > 0), each cell's arithmetic the block's (shift_cell).
void shift_gas_velocity(cfd::Solver& solver, const cfd::Vec3& dv);
void shift_gas_velocity(cfd::AmrSolver& solver, const cfd::Vec3& dv);  // in the forest's library

// One cell's shift, weighted by f (the block's fluid mask: 1, or 0 for a solid cell): E' = E - f (ρ u·dv
// - ρ|dv|²/2) (internal energy unchanged), ρu' = ρu - f ρ dv.
inline void shift_cell(double& rho_u, double& rho_v, double& rho_w, double& energy, double rho, double f,
                       const cfd::Vec3& dv, double half_dv2) {
  energy -= f * (rho_u * dv[0] + rho_v * dv[1] + rho_w * dv[2] - rho * half_dv2);
  rho_u -= f * rho * dv[0];
  rho_v -= f * rho * dv[1];
  rho_w -= f * rho * dv[2];
}

inline bool has_body(const cfd::Solver& s) {
  return s.body() != nullptr;
}
inline const cfd::RigidMotion& wall_motion(const cfd::Solver& s) {
  return s.body()->motion();
}
inline bool has_body(const cfd::AmrSolver& s) {
  return s.has_body();
}
inline const cfd::RigidMotion& wall_motion(const cfd::AmrSolver& s) {
  return s.wall_motion();
}

// On either flow solver: the uniform block (cfd::Solver) or the forest (cfd::AmrSolver). A template
// rather than an interface over the two: both already expose the calls the coupling makes under the
// same names (stable_dt, step, wall_load, set_wall_motion), so the step is written once and each
// solver keeps its own concrete type (the forest's library links the block's, not the other way, so a
// common base class would have to live in the block's core and wrap the forest from outside); only the
// frame shift and the body's queries differ, as the overloads below.
template <class FlowSolver>
class CoupledBody {
 public:
  // whole_body: from the block's wall load to the whole body's (symmetry planes, axisymmetry);
  // rotate_walls: give the walls the body's transverse rotation (3-D blocks).
  CoupledBody(FlowSolver& solver, RigidBody body,
              std::function<cfd::ForceMoment(const cfd::ForceMoment&)> whole_body, bool rotate_walls)
      : solver_(solver), body_(body), whole_(std::move(whole_body)), rotate_walls_(rotate_walls) {
    if (!has_body(solver_)) throw std::invalid_argument("CoupledBody: the solver has no immersed body");
  }
  // One flow step of at most t_limit - time(), then the body.
  CoupledStep step(double t_limit) {
    double dt = solver_.stable_dt();
    if (t_ + dt > t_limit) dt = t_limit - t_;
    solver_.step(dt);
    t_ += dt;
    const cfd::ForceMoment load = whole_ ? whole_(solver_.wall_load()) : solver_.wall_load();
    const Eigen::Vector3d force(load.force[0], load.force[1], load.force[2]);
    const Eigen::Vector3d moment(load.moment[0], load.moment[1], load.moment[2]);
    const Eigen::Vector3d dv = body_.advance(force, moment, dt);
    shift_gas_velocity(solver_, {dv.x(), dv.y(), dv.z()});
    if (rotate_walls_) {
      cfd::RigidMotion m = wall_motion(solver_);
      m.velocity = {0, 0, 0};
      m.omega = {m.omega[0], body_.rates.y(), body_.rates.z()};  // the walls' axial spin (viscous) kept
      solver_.set_wall_motion(m);
    }
    return {t_, dt, force, moment};
  }
  double time() const { return t_; }
  const RigidBody& body() const { return body_; }

 private:
  FlowSolver& solver_;
  RigidBody body_;
  std::function<cfd::ForceMoment(const cfd::ForceMoment&)> whole_;
  bool rotate_walls_;
  double t_ = 0.0;
};

}  // namespace beamride::coupling

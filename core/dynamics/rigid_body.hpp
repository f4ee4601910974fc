// 6-DOF rigid body in body axes (docs/models.md#frames-state-and-units, paper Eqs. 2–7):
//   m (U' + QW − RV) = X_g + X_a        Ixx P' + (Izz − Iyy) QR = L_g + L_a
//   m (V' + RU − PW) = Y_g + Y_a        Iyy Q' + (Ixx − Izz) RP = M_g + M_a
//   m (W' + PV − QU) = Z_g + Z_a        Izz R' + (Iyy − Ixx) PQ = N_g + N_a
// with the position r_E' = C(q) (U, V, W) and the attitude quaternion q' = ½ q ⊗ (0, ω_b), q taking
// body to reference axes. Frame E: X_E up (altitude), origin at the launch point on the ground.
// Gravity g(h) along −X_E, gravity-gradient torque, US Standard Atmosphere 1976, aerodynamics.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "core/dynamics/aerodynamics.hpp"
#include "core/dynamics/gravity.hpp"
#include "core/dynamics/spin_friction.hpp"

namespace beamride::dynamics {

struct State {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();          // r_E; x = altitude
  Eigen::Vector3d velocity_b_mps = Eigen::Vector3d::Zero();      // (U, V, W)
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // body -> E
  Eigen::Vector3d rates_b_radps = Eigen::Vector3d::Zero();       // (P, Q, R)

  Eigen::Vector3d velocity_E_mps() const { return attitude * velocity_b_mps; }
  Eigen::Vector3d axis_E() const { return attitude * Eigen::Vector3d::UnitX(); }
};

struct Model {
  double mass_kg = 0.0325;
  Eigen::Vector3d inertia_kgm2{4.65e-5, 6.03e-5, 6.03e-5};  // principal, body axes
  Aerodynamics aero;
  Earth earth;
  bool gravity = true;
  bool gravity_gradient = true;
  bool atmosphere = true;      // false: vacuum (no aerodynamic loads)
  SpinFriction spin_friction;  // axial friction torque (off by default: the paper keeps the spin)
  // Throws std::invalid_argument with the offending field.
  void validate() const;
};

// Time derivative of the state, packed as 13 numbers: r_E' (3), (U,V,W)' (3), q' (w,x,y,z), ω' (3).
using StateVector = Eigen::Matrix<double, 13, 1>;
StateVector pack(const State& s);
State unpack(const StateVector& y);  // normalises the quaternion
StateVector derivative(const Model& model, const StateVector& y);

// Total loads in body axes at a state (for tests and diagnostics).
struct Loads {
  Eigen::Vector3d force_N, moment_Nm;
};
// moments_without_spin_friction: the split integrator decays the spin exactly instead.
enum class LoadParts { all, forces, moments, moments_without_spin_friction };
Loads loads(const Model& model, const State& s, LoadParts parts = LoadParts::all);
// The same with the rotation matrix C (body -> E) of s.attitude already at hand.
Loads loads(const Model& model, const Eigen::Matrix3d& c, const State& s, LoadParts parts);

// Rotational kinetic energy and angular momentum in reference axes (conservation checks).
double rotational_energy_J(const Model& model, const State& s);
Eigen::Vector3d angular_momentum_E(const Model& model, const State& s);

}  // namespace beamride::dynamics

// Aerodynamics of the non-spinning vehicle (paper Section II.C; docs/models.md#the-reference-vehicle): drag
// C_D on the reference area S opposite to the air-relative velocity, and optional tables against the total
// angle of attack α (angle between body x and the air-relative velocity) of
//   C_N(α)  normal force, pushing against the lateral velocity,
//   C_m(α)  pitching moment on S·L (negative: the nose turns into the wind, i.e. statically stable),
//   C_mq(α) pitch damping, moment q̄ S L C_mq (L/2V) ω_transverse.
// Tables are interpolated linearly and held constant beyond their ends. No Magnus terms: the paper
// uses the coefficients of the non-spinning lightcraft.
#pragma once

#include <Eigen/Dense>

#include <vector>

namespace beamride::dynamics {

struct CoefficientTable {
  std::vector<double> alpha_rad;  // strictly increasing
  std::vector<double> value;
  bool empty() const { return alpha_rad.empty(); }
  double operator()(double alpha_rad) const;  // 0 when empty
};

struct Aerodynamics {
  double reference_area_m2 = 0.011767;  // S
  double reference_length_m = 0.1224;   // L for moments (the diameter 2r by default)
  double drag_coefficient = 0.731;      // C_D on S
  CoefficientTable normal_force;        // C_N(α)
  CoefficientTable pitching_moment;     // C_m(α)
  CoefficientTable pitch_damping;       // C_mq(α)
  // Throws std::invalid_argument for a negative area/length, mismatched or unsorted tables.
  void validate() const;
  bool has_moments() const { return !pitching_moment.empty() || !pitch_damping.empty(); }
};

struct AeroLoads {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();    // body axes
  Eigen::Vector3d moment_Nm = Eigen::Vector3d::Zero();  // body axes, about the centre of mass
};

// v_air_b: air-relative velocity in body axes (the vehicle velocity: still air); omega_b: body rates.
AeroLoads aero_loads(const Aerodynamics& aero, double density_kgm3, const Eigen::Vector3d& v_air_b,
                     const Eigen::Vector3d& omega_b);

}  // namespace beamride::dynamics

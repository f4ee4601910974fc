// Gravity of a spherical Earth (docs/models.md#frames-state-and-units): g(h) = g0 (R_E/(R_E+h))² along -X_E,
// and the gravity-gradient torque τ = (3 μ_E/|r|⁵) r_b × (J r_b)
// (docs/models.md#beam-optics-and-thrust-decay), r the position of the centre of mass from the Earth's
// centre.
#pragma once

#include <Eigen/Dense>

namespace beamride::dynamics {

struct Earth {
  double g0_mps2 = 9.80665;
  double radius_m = 6.371e6;         // mean radius
  double mu_m3ps2 = 3.986004418e14;  // μ_E
};

double gravity_mps2(const Earth& earth, double altitude_m);

// r_b: position of the centre of mass from the Earth's centre, in body axes; inertia: principal
// moments (Ixx, Iyy, Izz) in body axes.
Eigen::Vector3d gravity_gradient_torque(const Earth& earth, const Eigen::Vector3d& r_b,
                                        const Eigen::Vector3d& inertia_kgm2);

}  // namespace beamride::dynamics

#include "core/dynamics/rigid_body.hpp"

#include <cmath>
#include <stdexcept>

#include "core/dynamics/atmosphere.hpp"

namespace beamride::dynamics {

void Model::validate() const {
  if (!(mass_kg > 0) || !std::isfinite(mass_kg))
    throw std::invalid_argument("6-DOF model: mass must be > 0 kg");
  for (int i = 0; i < 3; ++i)
    if (!(inertia_kgm2[i] > 0) || !std::isfinite(inertia_kgm2[i]))
      throw std::invalid_argument("6-DOF model: principal inertias must be > 0 kg m^2");
  aero.validate();
  spin_friction.validate();
}

StateVector pack(const State& s) {
  StateVector y;
  y.segment<3>(0) = s.position_m;
  y.segment<3>(3) = s.velocity_b_mps;
  y(6) = s.attitude.w();
  y(7) = s.attitude.x();
  y(8) = s.attitude.y();
  y(9) = s.attitude.z();
  y.segment<3>(10) = s.rates_b_radps;
  return y;
}

State unpack(const StateVector& y) {
  State s;
  s.position_m = y.segment<3>(0);
  s.velocity_b_mps = y.segment<3>(3);
  s.attitude = Eigen::Quaterniond(y(6), y(7), y(8), y(9)).normalized();
  s.rates_b_radps = y.segment<3>(10);
  return s;
}

namespace {

// Loads in body axes given the rotation matrix C (body -> E); shared by derivative() and loads().
Loads body_loads(const Model& m, const Eigen::Matrix3d& c, const Eigen::Vector3d& r, const Eigen::Vector3d& v,
                 const Eigen::Vector3d& w, LoadParts parts) {
  Loads l{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const double h = r.x();
  const bool forces = parts == LoadParts::all || parts == LoadParts::forces;
  const bool moments = parts != LoadParts::forces;
  const bool friction = moments && parts != LoadParts::moments_without_spin_friction && m.atmosphere &&
                        m.spin_friction.model != SpinFrictionModel::off;
  if (forces && m.gravity) {
    // −X_E expressed in body axes is −(first row of C).
    l.force_N = (-m.mass_kg * gravity_mps2(m.earth, h)) * c.row(0).transpose();
  }
  if (moments && m.gravity_gradient) {
    const Eigen::Vector3d from_centre(m.earth.radius_m + h, r.y(), r.z());
    l.moment_Nm += gravity_gradient_torque(m.earth, c.transpose() * from_centre, m.inertia_kgm2);
  }
  if (m.atmosphere && (forces || m.aero.has_moments())) {
    const AeroLoads a = aero_loads(m.aero, ussa1976_density_kgm3(h), v, w);
    if (forces) l.force_N += a.force_N;
    if (moments) l.moment_Nm += a.moment_Nm;
  }
  if (friction) {
    const AtmosphereState air = ussa1976(h);
    l.moment_Nm.x() -= std::copysign(
        spin_friction_torque_Nm(m.spin_friction, air.density_kgm3, air.viscosity_Pas, w.x()), w.x());
  }
  return l;
}

}  // namespace

StateVector derivative(const Model& m, const StateVector& y) {
  const Eigen::Quaterniond q(y(6), y(7), y(8), y(9));
  const double n2 = q.squaredNorm();
  // Rotation matrix of the (not exactly unit) RK stage quaternion, normalised.
  const Eigen::Matrix3d c = (Eigen::Quaterniond(q.coeffs() / std::sqrt(n2))).toRotationMatrix();
  const Eigen::Vector3d r = y.segment<3>(0);
  const Eigen::Vector3d v = y.segment<3>(3);
  const Eigen::Vector3d w = y.segment<3>(10);
  const Loads l = body_loads(m, c, r, v, w, LoadParts::all);

  StateVector dy;
  dy.segment<3>(0) = c * v;
  dy.segment<3>(3) = l.force_N / m.mass_kg - w.cross(v);  // Eqs. 2–4
  const Eigen::Vector3d& in = m.inertia_kgm2;
  dy.segment<3>(10) = (l.moment_Nm - w.cross(in.cwiseProduct(w))).cwiseQuotient(in);  // Eqs. 5–7
  // q' = ½ q ⊗ (0, ω)
  dy(6) = -0.5 * (q.x() * w.x() + q.y() * w.y() + q.z() * w.z());
  dy(7) = 0.5 * (q.w() * w.x() + q.y() * w.z() - q.z() * w.y());
  dy(8) = 0.5 * (q.w() * w.y() + q.z() * w.x() - q.x() * w.z());
  dy(9) = 0.5 * (q.w() * w.z() + q.x() * w.y() - q.y() * w.x());
  return dy;
}

Loads loads(const Model& m, const State& s, LoadParts parts) {
  return body_loads(m, s.attitude.toRotationMatrix(), s.position_m, s.velocity_b_mps, s.rates_b_radps, parts);
}

Loads loads(const Model& m, const Eigen::Matrix3d& c, const State& s, LoadParts parts) {
  return body_loads(m, c, s.position_m, s.velocity_b_mps, s.rates_b_radps, parts);
}

double rotational_energy_J(const Model& m, const State& s) {
  return 0.5 * s.rates_b_radps.dot(m.inertia_kgm2.cwiseProduct(s.rates_b_radps));
}

Eigen::Vector3d angular_momentum_E(const Model& m, const State& s) {
  return s.attitude * m.inertia_kgm2.cwiseProduct(s.rates_b_radps);
}

}  // namespace beamride::dynamics

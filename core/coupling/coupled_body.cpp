#include "core/coupling/coupled_body.hpp"

namespace beamride::coupling {

Eigen::Vector3d RigidBody::advance(const Eigen::Vector3d& force, const Eigen::Vector3d& moment, double dt) {
  const Eigen::Vector3d dv = dt * (force / mass + gravity);
  velocity += dv;
  const Eigen::Vector3d w(spin, rates.y(), rates.z());
  const Eigen::Vector3d gyro = w.cross(inertia.cwiseProduct(w));
  const Eigen::Vector3d dw = dt * (moment - gyro).cwiseQuotient(inertia);
  rates.x() += dt * moment.x() / inertia.x();  // the axial spin itself is kept (Section II.E)
  rates.y() += dw.y();
  rates.z() += dw.z();
  turned += dt * Eigen::Vector3d(0.0, rates.y(), rates.z());
  return dv;
}

CoupledBody::CoupledBody(cfd::Solver& solver, RigidBody body,
                         std::function<cfd::ForceMoment(const cfd::ForceMoment&)> whole_body,
                         bool rotate_walls)
    : solver_(solver), body_(body), whole_(std::move(whole_body)), rotate_walls_(rotate_walls) {
  if (!solver_.body()) throw std::invalid_argument("CoupledBody: the solver has no immersed body");
}

CoupledStep CoupledBody::step(double t_limit) {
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
    cfd::RigidMotion m = solver_.body()->motion();
    m.velocity = {0, 0, 0};
    m.omega = {m.omega[0], body_.rates.y(), body_.rates.z()};  // the walls' axial spin (viscous) kept
    solver_.set_wall_motion(m);
  }
  return {t_, dt, force, moment};
}

void shift_gas_velocity(cfd::Solver& solver, const cfd::Vec3& dv) {
  const cfd::Extent& e = solver.grid().extent();
  cfd::Field& u = solver.conserved();
  const double* mask = solver.body() ? solver.body()->fluid_mask().data() : nullptr;
  const double half_dv2 = 0.5 * cfd::dot(dv, dv);
  double* rho = u.var(cfd::IDN);
  double* m1 = u.var(cfd::IM1);
  double* m2 = u.var(cfd::IM2);
  double* m3 = u.var(cfd::IM3);
  double* en = u.var(cfd::IEN);
  const int threads = solver.threads();
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j) {
      const std::size_t o = e.index(0, j, k);
#pragma omp simd
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = o + i;
        const double f = mask ? mask[c] : 1.0;
        const double r = rho[c];
        // E' = E - ρ u·dv + ρ|dv|²/2 (internal energy unchanged), ρu' = ρu - ρ dv
        en[c] -= f * (m1[c] * dv[0] + m2[c] * dv[1] + m3[c] * dv[2] - r * half_dv2);
        m1[c] -= f * r * dv[0];
        m2[c] -= f * r * dv[1];
        m3[c] -= f * r * dv[2];
      }
    }
}

}  // namespace beamride::coupling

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
        shift_cell(m1[c], m2[c], m3[c], en[c], rho[c], mask ? mask[c] : 1.0, dv, half_dv2);
      }
    }
}

}  // namespace beamride::coupling

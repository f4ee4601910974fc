#include "core/dynamics/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/dynamics/atmosphere.hpp"

namespace beamride::dynamics {

StateVector rk4_step(const Model& m, const StateVector& y, double dt) {
  const StateVector k1 = derivative(m, y);
  const StateVector k2 = derivative(m, y + (0.5 * dt) * k1);
  const StateVector k3 = derivative(m, y + (0.5 * dt) * k2);
  const StateVector k4 = derivative(m, y + dt * k3);
  StateVector out = y + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  out.segment<4>(6).normalize();
  return out;
}

const char* to_string(Method m) {
  return m == Method::split ? "split" : "rk4";
}

Method method_from_string(const char* s) {
  const std::string v = s;
  if (v == "rk4") return Method::rk4;
  if (v == "split") return Method::split;
  throw std::invalid_argument("integrator: method must be rk4 or split, got '" + v + "'");
}

void free_rotation(const Eigen::Vector3d& in, Eigen::Quaterniond& q, Eigen::Vector3d& w, double h) {
  const double ia = in.x(), it = in.y();
  const Eigen::Vector3d h_e = q * Eigen::Vector3d(ia * w.x(), it * w.y(), it * w.z());
  const double h_norm = h_e.norm();
  const double lambda = w.x() * (it - ia) / it;  // body roll rate relative to the precessing frame
  const double roll = lambda * h;
  Eigen::Quaterniond about_h = Eigen::Quaterniond::Identity();
  if (h_norm > 0.0) about_h = Eigen::Quaterniond(Eigen::AngleAxisd(h_norm * h / it, h_e / h_norm));
  const Eigen::Quaterniond about_x(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  q = (about_h * q * about_x).normalized();
  // Body-axis transverse rates turn by −λh (Eqs. 6–7 with Iyy = Izz and no torque).
  const double c = std::cos(roll), sn = std::sin(roll);
  const double qy = w.y(), rz = w.z();
  w.y() = c * qy + sn * rz;
  w.z() = c * rz - sn * qy;
}

namespace {

// Translation with the attitude frozen: y = (r_E, v_E).
using Translation = Eigen::Matrix<double, 6, 1>;

Translation translation_rate(const Model& m, const Eigen::Matrix3d& c, const State& s, const Translation& y) {
  State at = s;
  at.position_m = y.head<3>();
  at.velocity_b_mps = c.transpose() * y.tail<3>();
  const Loads l = loads(m, c, at, LoadParts::forces);
  Translation d;
  d.head<3>() = y.tail<3>();
  d.tail<3>() = c * (l.force_N / m.mass_kg);
  return d;
}

void translate(const Model& m, State& s, double h) {
  const Eigen::Matrix3d c = s.attitude.toRotationMatrix();
  Translation y;
  y.head<3>() = s.position_m;
  y.tail<3>() = c * s.velocity_b_mps;
  const Translation k1 = translation_rate(m, c, s, y);
  const Translation k2 = translation_rate(m, c, s, y + (0.5 * h) * k1);
  const Translation k3 = translation_rate(m, c, s, y + (0.5 * h) * k2);
  const Translation k4 = translation_rate(m, c, s, y + h * k3);
  y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  s.position_m = y.head<3>();
  s.velocity_b_mps = c.transpose() * y.tail<3>();
}

// The torques over h, and the axial friction's exact decay of the spin over h (ρ and ν of the
// altitude at the start of the kick; an axisymmetric body's axial rate feels no gyroscopic term).
void kick(const Model& m, State& s, double h) {
  const Loads l = loads(m, s, LoadParts::moments_without_spin_friction);
  s.rates_b_radps += h * l.moment_Nm.cwiseQuotient(m.inertia_kgm2);
  if (m.atmosphere && m.spin_friction.model != SpinFrictionModel::off) {
    const AtmosphereState air = ussa1976(s.position_m.x());
    s.rates_b_radps.x() = decayed_spin_radps(m.spin_friction, air.density_kgm3, air.viscosity_Pas,
                                             m.inertia_kgm2.x(), s.rates_b_radps.x(), h);
  }
}

}  // namespace

State split_step(const Model& m, const State& start, double h) {
  if (std::abs(m.inertia_kgm2.y() - m.inertia_kgm2.z()) > 1e-12 * m.inertia_kgm2.y())
    throw std::invalid_argument("integrator: the split method needs an axisymmetric body (Iyy = Izz)");
  State s = start;
  translate(m, s, 0.5 * h);
  // The attitude changes in the rotation: keep the reference-axis velocity across it.
  const Eigen::Vector3d v_e = s.attitude * s.velocity_b_mps;
  kick(m, s, 0.5 * h);
  free_rotation(m.inertia_kgm2, s.attitude, s.rates_b_radps, h);
  s.velocity_b_mps = s.attitude.conjugate() * v_e;
  kick(m, s, 0.5 * h);
  translate(m, s, 0.5 * h);
  return s;
}

IntegrationResult integrate(const Model& m, const State& start, double t0, double t1,
                            const IntegrationOptions& o) {
  if (!(o.max_step_s > 0) || !std::isfinite(o.max_step_s))
    throw std::invalid_argument("integrator: max_step_s must be > 0, got " + std::to_string(o.max_step_s));
  if (!(t1 >= t0)) throw std::invalid_argument("integrator: end time before start time");
  IntegrationResult res;
  const int n = std::max(1, static_cast<int>(std::ceil((t1 - t0) / o.max_step_s - 1e-9)));
  const double dt = (t1 - t0) / n;
  if (o.method == Method::split) {
    State s = start;
    for (int i = 0; i < n; ++i) {
      const State next = split_step(m, s, dt);
      ++res.steps;
      if (!pack(next).allFinite())
        throw std::runtime_error(
            "integrator: the state became non-finite at t = " + std::to_string(t0 + (i + 1) * dt) + " s");
      if (o.stop_at_ground && next.position_m.x() < 0.0 && s.position_m.x() >= 0.0) {
        const double f = s.position_m.x() / (s.position_m.x() - next.position_m.x());
        State at = next;
        at.position_m = s.position_m + f * (next.position_m - s.position_m);
        at.velocity_b_mps = s.velocity_b_mps + f * (next.velocity_b_mps - s.velocity_b_mps);
        at.attitude = s.attitude.slerp(f, next.attitude);
        at.rates_b_radps = s.rates_b_radps + f * (next.rates_b_radps - s.rates_b_radps);
        res.state = at;
        res.t_s = t0 + (i + f) * dt;
        res.hit_ground = true;
        return res;
      }
      s = next;
    }
    res.state = s;
    res.t_s = t1;
    return res;
  }
  StateVector y = pack(start);
  for (int i = 0; i < n; ++i) {
    const StateVector next = rk4_step(m, y, dt);
    ++res.steps;
    if (!next.allFinite())
      throw std::runtime_error(
          "integrator: the state became non-finite at t = " + std::to_string(t0 + (i + 1) * dt) + " s");
    if (o.stop_at_ground && next(0) < 0.0 && y(0) >= 0.0) {
      const double s = y(0) / (y(0) - next(0));  // linear position of the crossing in the step
      StateVector at = y + s * (next - y);
      at.segment<4>(6).normalize();
      res.state = unpack(at);
      res.t_s = t0 + (i + s) * dt;
      res.hit_ground = true;
      return res;
    }
    y = next;
  }
  res.state = unpack(y);
  res.t_s = t1;
  return res;
}

}  // namespace beamride::dynamics

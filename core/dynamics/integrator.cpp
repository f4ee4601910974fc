#include "core/dynamics/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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

IntegrationResult integrate(const Model& m, const State& start, double t0, double t1,
                            const IntegrationOptions& o) {
  if (!(o.max_step_s > 0) || !std::isfinite(o.max_step_s))
    throw std::invalid_argument("integrator: max_step_s must be > 0, got " + std::to_string(o.max_step_s));
  if (!(t1 >= t0)) throw std::invalid_argument("integrator: end time before start time");
  IntegrationResult res;
  StateVector y = pack(start);
  const int n = std::max(1, static_cast<int>(std::ceil((t1 - t0) / o.max_step_s - 1e-9)));
  const double dt = (t1 - t0) / n;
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

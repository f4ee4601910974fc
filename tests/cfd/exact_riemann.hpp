// Exact solution of the Riemann problem of the 1-D Euler equations for an ideal gas
// (Toro, "Riemann Solvers and Numerical Methods for Fluid Dynamics", 3rd ed., Ch. 4: pressure
// function, Newton iteration for p*, sampling of the wave pattern). Written for the verification tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace beamride::cfd::test {

struct State1D {
  double rho, u, p;
};

class ExactRiemann {
 public:
  ExactRiemann(State1D left, State1D right, double gamma) : l_(left), r_(right), g_(gamma) {
    cl_ = std::sqrt(g_ * l_.p / l_.rho);
    cr_ = std::sqrt(g_ * r_.p / r_.rho);
    if (2.0 / (g_ - 1.0) * (cl_ + cr_) <= r_.u - l_.u) throw std::invalid_argument("vacuum is generated");
    solve();
  }
  double p_star() const { return ps_; }
  double u_star() const { return us_; }

  // State at similarity coordinate s = (x - x0)/t (Toro §4.5).
  State1D sample(double s) const {
    const double g = g_;
    if (s <= us_) {      // left of the contact
      if (ps_ > l_.p) {  // left shock
        const double pr = ps_ / l_.p;
        const double sl = l_.u - cl_ * std::sqrt((g + 1) / (2 * g) * pr + (g - 1) / (2 * g));
        if (s <= sl) return l_;
        return {l_.rho * (pr + (g - 1) / (g + 1)) / (pr * (g - 1) / (g + 1) + 1), us_, ps_};
      }
      const double shl = l_.u - cl_;  // left rarefaction
      const double cml = cl_ * std::pow(ps_ / l_.p, (g - 1) / (2 * g));
      const double stl = us_ - cml;
      if (s <= shl) return l_;
      if (s >= stl) return {l_.rho * std::pow(ps_ / l_.p, 1 / g), us_, ps_};
      const double u = 2 / (g + 1) * (cl_ + (g - 1) / 2 * l_.u + s);
      const double c = 2 / (g + 1) * (cl_ + (g - 1) / 2 * (l_.u - s));
      return {l_.rho * std::pow(c / cl_, 2 / (g - 1)), u, l_.p * std::pow(c / cl_, 2 * g / (g - 1))};
    }
    if (ps_ > r_.p) {  // right shock
      const double pr = ps_ / r_.p;
      const double sr = r_.u + cr_ * std::sqrt((g + 1) / (2 * g) * pr + (g - 1) / (2 * g));
      if (s >= sr) return r_;
      return {r_.rho * (pr + (g - 1) / (g + 1)) / (pr * (g - 1) / (g + 1) + 1), us_, ps_};
    }
    const double shr = r_.u + cr_;  // right rarefaction
    const double cmr = cr_ * std::pow(ps_ / r_.p, (g - 1) / (2 * g));
    const double str = us_ + cmr;
    if (s >= shr) return r_;
    if (s <= str) return {r_.rho * std::pow(ps_ / r_.p, 1 / g), us_, ps_};
    const double u = 2 / (g + 1) * (-cr_ + (g - 1) / 2 * r_.u + s);
    const double c = 2 / (g + 1) * (cr_ - (g - 1) / 2 * (r_.u - s));
    return {r_.rho * std::pow(c / cr_, 2 / (g - 1)), u, r_.p * std::pow(c / cr_, 2 * g / (g - 1))};
  }

 private:
  // f_K(p) and its derivative (Toro eqs. 4.6, 4.7, 4.37).
  void f(double p, const State1D& k, double c, double& fk, double& dfk) const {
    const double g = g_;
    if (p <= k.p) {
      const double pr = p / k.p;
      fk = 2 * c / (g - 1) * (std::pow(pr, (g - 1) / (2 * g)) - 1);
      dfk = 1 / (k.rho * c) * std::pow(pr, -(g + 1) / (2 * g));
    } else {
      const double a = 2 / ((g + 1) * k.rho), b = (g - 1) / (g + 1) * k.p;
      const double q = std::sqrt(a / (p + b));
      fk = (p - k.p) * q;
      dfk = (1 - (p - k.p) / (2 * (b + p))) * q;
    }
  }
  void solve() {
    // two-rarefaction initial guess (Toro eq. 4.46), then Newton to 1e-14 relative change
    const double g = g_, z = (g - 1) / (2 * g);
    double p = std::pow(
        (cl_ + cr_ - 0.5 * (g - 1) * (r_.u - l_.u)) / (cl_ / std::pow(l_.p, z) + cr_ / std::pow(r_.p, z)),
        1 / z);
    p = std::max(p, 1e-12);
    for (int it = 0; it < 200; ++it) {
      double fl, dl, fr, dr;
      f(p, l_, cl_, fl, dl);
      f(p, r_, cr_, fr, dr);
      const double pn = std::max(p - (fl + fr + r_.u - l_.u) / (dl + dr), 1e-14);
      const double change = 2 * std::fabs(pn - p) / (pn + p);
      p = pn;
      if (change < 1e-14) break;
    }
    ps_ = p;
    double fl, dl, fr, dr;
    f(p, l_, cl_, fl, dl);
    f(p, r_, cr_, fr, dr);
    us_ = 0.5 * (l_.u + r_.u) + 0.5 * (fr - fl);
  }
  State1D l_, r_;
  double g_, cl_, cr_, ps_ = 0, us_ = 0;
};

}  // namespace beamride::cfd::test

#include "core/cfd/blast.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace beamride::cfd {

double sedov_radius(double energy_J, double rho0, double t, double xi0) {
  return xi0 * std::pow(energy_J * t * t / rho0, 0.2);
}

double measured_shock_radius(const Solver& solver, const Vec3& center, double ambient_rho) {
  const Grid& g = solver.grid();
  const Extent& e = g.extent();
  double h = 0.0;
  for (int d = 0; d < 3; ++d)
    if (e.n(d) > 1) h = std::max(h, g.is_uniform() ? g.spacing(d) : 0.0);
  if (!(h > 0.0)) throw std::invalid_argument("measured_shock_radius: needs a uniform block");
  const double bin = 0.5 * h;
  std::vector<double> sum, cnt, rsum;
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (solver.body() && !solver.body()->is_fluid(c)) continue;
        const double rc = norm(g.center(i, j, k) - center);
        const std::size_t b = std::size_t(rc / bin);
        if (b >= sum.size()) sum.resize(b + 1, 0.0), cnt.resize(b + 1, 0.0), rsum.resize(b + 1, 0.0);
        // radial velocity
        const Vec3 dr = g.center(i, j, k) - center;
        const Field& u = solver.conserved();
        const double vr = rc > 0.0 ? (u.var(IM1)[c] * dr[0] + u.var(IM2)[c] * dr[1] + u.var(IM3)[c] * dr[2]) /
                                         (rc * u.var(IDN)[c])
                                   : 0.0;
        sum[b] += vr;
        rsum[b] += rc;
        cnt[b] += 1.0;
      }
  // non-empty shells only, at the mean radius of their cells
  std::vector<double> mean, r;
  for (std::size_t b = 0; b < sum.size(); ++b)
    if (cnt[b] > 0) mean.push_back(sum[b] / cnt[b]), r.push_back(rsum[b] / cnt[b]);
  (void)ambient_rho;
  // steepest descent of the shell-mean density outward of its peak: for a jump smeared by a symmetric
  // numerical kernel, the steepest point is the jump's position
  const std::size_t peak = std::max_element(mean.begin(), mean.end()) - mean.begin();
  std::size_t best = 0;
  double slope = 0.0;
  for (std::size_t b = std::max<std::size_t>(peak, 1); b + 1 < mean.size(); ++b) {
    const double d = (mean[b + 1] - mean[b - 1]) / (r[b + 1] - r[b - 1]);
    if (d < slope) slope = d, best = b;
  }
  if (best > 0 && best + 2 < mean.size()) {
    // parabola through the three central differences around the steepest one
    const double dm = (mean[best] - mean[best - 2]) / (r[best] - r[best - 2]), d0 = slope,
                 dp = (mean[best + 2] - mean[best]) / (r[best + 2] - r[best]);
    const double den = dm - 2.0 * d0 + dp;
    const double shift = den > 0.0 ? 0.5 * (dm - dp) / den : 0.0;  // in shells
    const double sc = std::clamp(shift, -1.0, 1.0);
    return sc >= 0.0 ? r[best] + sc * (r[best + 1] - r[best]) : r[best] + sc * (r[best] - r[best - 1]);
  }
  throw std::runtime_error("measured_shock_radius: no shock front found (has the blast left the block?)");
}

}  // namespace beamride::cfd

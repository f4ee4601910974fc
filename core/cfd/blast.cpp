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
  std::vector<ShellSample> samples;
  samples.reserve(e.interior_cells());
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (solver.body() && !solver.body()->is_fluid(c)) continue;
        samples.push_back({norm(g.center(i, j, k) - center), solver.conserved().var(IDN)[c], 1.0});
      }
  return shell_peak_radius(samples, 0.5 * h, ambient_rho);
}

double shell_peak_radius(const std::vector<ShellSample>& samples, double bin, double ambient_rho) {
  std::vector<double> sum, cnt, rsum;
  for (const ShellSample& s : samples) {
    const std::size_t b = std::size_t(s.r / bin);
    if (b >= sum.size()) sum.resize(b + 1, 0.0), cnt.resize(b + 1, 0.0), rsum.resize(b + 1, 0.0);
    sum[b] += s.weight * s.rho;
    rsum[b] += s.weight * s.r;
    cnt[b] += s.weight;
  }
  // non-empty shells only, at the mean radius of their cells
  std::vector<double> mean, r;
  for (std::size_t b = 0; b < sum.size(); ++b)
    if (cnt[b] > 0) mean.push_back(sum[b] / cnt[b]), r.push_back(rsum[b] / cnt[b]);
  // the outermost shell holding the density maximum, refined by a parabola through its neighbours
  std::size_t peak = 0;
  for (std::size_t b = 0; b < mean.size(); ++b)
    if (mean[b] >= mean[peak]) peak = b;
  if (!(mean[peak] > ambient_rho * (1.0 + 1e-3)))
    throw std::runtime_error(
        "measured_shock_radius: no compressed shell found (no blast, or it left the block)");
  if (peak == 0 || peak + 1 >= mean.size()) return r[peak];
  const double ym = mean[peak - 1], y0 = mean[peak], yp = mean[peak + 1];
  const double hm = r[peak] - r[peak - 1], hp = r[peak + 1] - r[peak];
  // Vertex of the parabola y = y0 + b x + c x^2 through (-hm, ym), (0, y0), (hp, yp):
  //   b = [hm^2 (yp - y0) - hp^2 (ym - y0)] / [hm hp (hm + hp)],
  //   c = [hm (yp - y0) + hp (ym - y0)] / [hm hp (hm + hp)],  x* = -b / (2c).
  // y0 is the largest of the three, so c < 0 (or the profile is flat) and x* lies in [-hm/2, hp/2];
  // the clamp only guards against round-off.
  const double dp = yp - y0, dm = ym - y0;
  const double den = hm * dp + hp * dm;
  const double shift = den < 0.0 ? -0.5 * (hm * hm * dp - hp * hp * dm) / den : 0.0;
  return r[peak] + std::clamp(shift, -0.5 * hm, 0.5 * hp);
}

}  // namespace beamride::cfd

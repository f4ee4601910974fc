// MUSCL on characteristic variables with the minmod limiter (docs/models.md#the-flow-solvers-numerics; the
// paper's scheme). The one-sided differences of the primitive variables are projected on the left
// eigenvectors of the cell's own state in the sweep direction, limited wave by wave, and projected back:
//   dw1 = (dp - rho a du)/(2a^2)  (u - a),  dw2 = drho - dp/a^2  (entropy),  dw3 = dv, dw4 = dw  (shear),
//   dw5 = (dp + rho a du)/(2a^2)  (u + a);
//   drho = s1 + s2 + s5,  du = (a/rho)(s5 - s1),  dv = s3,  dw = s4,  dp = a^2 (s1 + s5).
// Face values W_i -/+ 0.5 dW (the kappa = -1, b = 1 form), then bounded by the cell and its neighbour
// on that side (Stone et al., ApJS 178:137, 2008, §4.2, Athena's PLM step "ensure the states lie between
// neighbouring cell-centred values"): characteristic limiting alone is not monotone in the primitive
// variables and in near-vacuum (Toro test 2) overshoots to face states of tiny density, whose
// enthalpy p/rho then drives AUSM-DV's energy flux to a negative cell energy.
#include <cmath>

#include "core/cfd/reconstruct/limiters.hpp"
#include "core/cfd/reconstruct/reconstruct.hpp"

namespace beamride::cfd {

namespace {
// x clamped to the interval spanned by a and b
inline double bounded(double x, double a, double b) {
  return min2(max2(x, min2(a, b)), max2(a, b));
}
}  // namespace

void reconstruct_muscl_characteristic(const ConstRow& wm, const ConstRow& w0, const ConstRow& wp, int n,
                                      double gamma, const Row& lo, const Row& hi) {
  BEAMRIDE_RESTRICT_ROW(wm, rm, um, vm, zm, pm);
  BEAMRIDE_RESTRICT_ROW(w0, r0, u0, v0, z0, p0);
  BEAMRIDE_RESTRICT_ROW(wp, rp, up, vp, zp, pp);
  BEAMRIDE_RESTRICT_ROW(lo, lr, lu, lv, lz, lp);
  BEAMRIDE_RESTRICT_ROW(hi, hr, hu, hv, hz, hp);
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const double rho = r0[i];
    const double a2 = gamma * p0[i] / rho;
    const double a = std::sqrt(a2);
    const double inv_a2 = 1.0 / a2;
    const double ra = rho * a;
    // one-sided differences
    const double drm = r0[i] - rm[i], dum = u0[i] - um[i], dpm = p0[i] - pm[i];
    const double drp = rp[i] - r0[i], dup = up[i] - u0[i], dpp = pp[i] - p0[i];
    // characteristic projections (the common factor 1/(2a^2) of waves 1 and 5 is applied after limiting,
    // which minmod commutes with since it is positive)
    const double c1m = dpm - ra * dum, c1p = dpp - ra * dup;
    const double c5m = dpm + ra * dum, c5p = dpp + ra * dup;
    const double c2m = drm - dpm * inv_a2, c2p = drp - dpp * inv_a2;
    const double s1 = 0.5 * inv_a2 * minmod(c1m, c1p);
    const double s5 = 0.5 * inv_a2 * minmod(c5m, c5p);
    const double s2 = minmod(c2m, c2p);
    const double s3 = minmod(v0[i] - vm[i], vp[i] - v0[i]);
    const double s4 = minmod(z0[i] - zm[i], zp[i] - z0[i]);
    const double dr = s1 + s2 + s5;
    const double du = (a / rho) * (s5 - s1);
    const double dp = a2 * (s1 + s5);
    lr[i] = bounded(rho - 0.5 * dr, rho, rm[i]);
    hr[i] = bounded(rho + 0.5 * dr, rho, rp[i]);
    lu[i] = bounded(u0[i] - 0.5 * du, u0[i], um[i]);
    hu[i] = bounded(u0[i] + 0.5 * du, u0[i], up[i]);
    lv[i] = v0[i] - 0.5 * s3;  // shear waves are the primitive differences themselves: already bounded
    hv[i] = v0[i] + 0.5 * s3;
    lz[i] = z0[i] - 0.5 * s4;
    hz[i] = z0[i] + 0.5 * s4;
    lp[i] = bounded(p0[i] - 0.5 * dp, p0[i], pm[i]);
    hp[i] = bounded(p0[i] + 0.5 * dp, p0[i], pp[i]);
  }
}

}  // namespace beamride::cfd

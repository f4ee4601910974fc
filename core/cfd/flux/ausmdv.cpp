// AUSM-DV, transcribed from docs/models.md#the-flow-solvers-numerics (after gdtk/Eilmer's ausmdv(), P. A.
// Jacobs, which cites Wada & Liou AIAA-94-0083; equation numbers of that paper in parentheses).
#include <cmath>

#include "core/cfd/flux/flux.hpp"
#include "core/cfd/reconstruct/limiters.hpp"

namespace beamride::cfd {

namespace {
constexpr double kBlendK = 10.0;       // s-parameter gain of the AUSM-V/AUSM-D momentum blend (eq. 37)
constexpr double kEntropyFix = 0.125;  // C_EFIX of the entropy fix (section 3.5)
}  // namespace

void flux_ausmdv(const ConstRow& wl, const ConstRow& wr, int n, double gamma, const Row& flux) {
  BEAMRIDE_RESTRICT_ROW(wl, rl_, ul_, vl_, zl_, pl_);
  BEAMRIDE_RESTRICT_ROW(wr, rr_, ur_, vr_, zr_, pr_);
  BEAMRIDE_RESTRICT_ROW(flux, f0, f1, f2, f3, f4);
  const double gm1_inv = gamma / (gamma - 1.0);
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const double rl = rl_[i], ul = ul_[i], vl = vl_[i], zl = zl_[i], pl = pl_[i];
    const double rr = rr_[i], ur = ur_[i], vr = vr_[i], zr = zr_[i], pr = pr_[i];
    const double pol = pl / rl, por = pr / rr;
    const double hl = gm1_inv * pol + 0.5 * (ul * ul + vl * vl + zl * zl);
    const double hr = gm1_inv * por + 0.5 * (ur * ur + vr * vr + zr * zr);
    const double cl = std::sqrt(gamma * pol), cr = std::sqrt(gamma * por);
    const double cm = max2(cl, cr);  // eq. 33
    const double inv_cm = 1.0 / cm;
    const double inv_sum = 1.0 / (pol + por);
    const double alpl = 2.0 * pol * inv_sum, alpr = 2.0 * por * inv_sum;  // eq. 32
    const double ml = ul * inv_cm, mr = ur * inv_cm;
    const double ulp_s = 0.5 * (ul + std::fabs(ul));
    const double urm_s = 0.5 * (ur - std::fabs(ur));
    const bool subl = std::fabs(ml) <= 1.0, subr = std::fabs(mr) <= 1.0;
    // velocity splitting (eqs. 30, 31)
    const double ulp = subl ? alpl * (0.25 * (ul + cm) * (ul + cm) * inv_cm - ulp_s) + ulp_s : ulp_s;
    const double urm = subr ? alpr * (-0.25 * (ur - cm) * (ur - cm) * inv_cm - urm_s) + urm_s : urm_s;
    const double mdot = ulp * rl + urm * rr;  // eq. 29
    // pressure splitting (eq. 34)
    const double plp_sup = ul > 0.0 ? pl : 0.0, prm_sup = ur < 0.0 ? pr : 0.0;
    const double plp = subl ? 0.25 * pl * (ml + 1.0) * (ml + 1.0) * (2.0 - ml) : plp_sup;
    const double prm = subr ? 0.25 * pr * (mr - 1.0) * (mr - 1.0) * (2.0 + mr) : prm_sup;
    // normal momentum: AUSM-V / AUSM-D blend (eqs. 21, 36, 37)
    const double amd = std::fabs(mdot);
    const double ru2v = ulp * rl * ul + urm * rr * ur;
    const double ru2d = 0.5 * (mdot * (ul + ur) - amd * (ur - ul));
    const double s = 0.5 * min2(1.0, kBlendK * std::fabs(pl - pr) / min2(pl, pr));
    double fm = mdot;
    double fn = (0.5 + s) * ru2v + (0.5 - s) * ru2d + plp + prm;
    double ft1 = 0.5 * (mdot * (vl + vr) - amd * (vr - vl));
    double ft2 = 0.5 * (mdot * (zl + zr) - amd * (zr - zl));
    double fe = 0.5 * (mdot * (hl + hr) - amd * (hr - hl));
    // entropy fix at sonic expansions (section 3.5)
    // (bitwise & on the comparisons: no short-circuit branches, so that the loop vectorizes without masks)
    const bool case_a = (ul - cl < 0.0) & (ur - cr > 0.0);
    const bool case_b = (ul + cl < 0.0) & (ur + cr > 0.0);
    const double da = kEntropyFix * ((ur - cr) - (ul - cl)), db = kEntropyFix * ((ur + cr) - (ul + cl));
    const double d = (case_a & !case_b) ? da : ((case_b & !case_a) ? db : 0.0);
    fm -= d * (rr - rl);
    fn -= d * (rr * ur - rl * ul);
    ft1 -= d * (rr * vr - rl * vl);
    ft2 -= d * (rr * zr - rl * zl);
    fe -= d * (rr * hr - rl * hl);
    f0[i] = fm;
    f1[i] = fn;
    f2[i] = ft1;
    f3[i] = ft2;
    f4[i] = fe;
  }
}

}  // namespace beamride::cfd

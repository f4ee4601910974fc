// HLLC approximate Riemann solver (Toro, Spruce & Speares 1994; Toro, "Riemann Solvers and Numerical
// Methods for Fluid Dynamics", 3rd ed., §10.4), wave speeds of Einfeldt (SIAM J. Numer. Anal. 25, 1988):
// S_L = min(u_L - c_L, u~ - c~), S_R = max(u_R + c_R, u~ + c~) with Roe averages.
#include <cmath>

#include "core/cfd/flux/flux.hpp"
#include "core/cfd/reconstruct/limiters.hpp"

namespace beamride::cfd {

void flux_hllc(const ConstRow& wl, const ConstRow& wr, int n, double gamma, const Row& flux) {
  BEAMRIDE_RESTRICT_ROW(wl, rl_, ul_, vl_, zl_, pl_);
  BEAMRIDE_RESTRICT_ROW(wr, rr_, ur_, vr_, zr_, pr_);
  BEAMRIDE_RESTRICT_ROW(flux, f0, f1, f2, f3, f4);
  const double gm1 = gamma - 1.0;
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const double rl = rl_[i], ul = ul_[i], vl = vl_[i], zl = zl_[i], pl = pl_[i];
    const double rr = rr_[i], ur = ur_[i], vr = vr_[i], zr = zr_[i], pr = pr_[i];
    const double el = pl / gm1 + 0.5 * rl * (ul * ul + vl * vl + zl * zl);
    const double er = pr / gm1 + 0.5 * rr * (ur * ur + vr * vr + zr * zr);
    const double cl = std::sqrt(gamma * pl / rl), cr = std::sqrt(gamma * pr / rr);
    // Roe averages
    const double sl_ = std::sqrt(rl), sr_ = std::sqrt(rr);
    const double wsum = 1.0 / (sl_ + sr_);
    const double ut = (sl_ * ul + sr_ * ur) * wsum;
    const double vt = (sl_ * vl + sr_ * vr) * wsum;
    const double zt = (sl_ * zl + sr_ * zr) * wsum;
    const double ht = (sl_ * (el + pl) / rl + sr_ * (er + pr) / rr) * wsum;
    const double ct = std::sqrt(max2(gm1 * (ht - 0.5 * (ut * ut + vt * vt + zt * zt)), 0.0));
    const double sl = min2(ul - cl, ut - ct);
    const double sr = max2(ur + cr, ut + ct);
    const double ml = rl * (sl - ul), mr = rr * (sr - ur);
    const double ss = (pr - pl + ul * ml - ur * mr) / (ml - mr);
    // physical fluxes
    const double fl0 = rl * ul, fl1 = rl * ul * ul + pl, fl2 = rl * ul * vl, fl3 = rl * ul * zl,
                 fl4 = (el + pl) * ul;
    const double fr0 = rr * ur, fr1 = rr * ur * ur + pr, fr2 = rr * ur * vr, fr3 = rr * ur * zr,
                 fr4 = (er + pr) * ur;
    // star states: U*_K = m_K/(S_K - S*) (1, S*, v, w, E/rho + (S* - u)(S* + p/m_K))
    const double kl = ml / (sl - ss), kr = mr / (sr - ss);
    const double sl0 = kl, sl1 = kl * ss, sl2 = kl * vl, sl3 = kl * zl,
                 sl4 = kl * (el / rl + (ss - ul) * (ss + pl / ml));
    const double sr0 = kr, sr1 = kr * ss, sr2 = kr * vr, sr3 = kr * zr,
                 sr4 = kr * (er / rr + (ss - ur) * (ss + pr / mr));
    const double ql0 = fl0 + sl * (sl0 - rl), ql1 = fl1 + sl * (sl1 - rl * ul),
                 ql2 = fl2 + sl * (sl2 - rl * vl), ql3 = fl3 + sl * (sl3 - rl * zl),
                 ql4 = fl4 + sl * (sl4 - el);
    const double qr0 = fr0 + sr * (sr0 - rr), qr1 = fr1 + sr * (sr1 - rr * ur),
                 qr2 = fr2 + sr * (sr2 - rr * vr), qr3 = fr3 + sr * (sr3 - rr * zr),
                 qr4 = fr4 + sr * (sr4 - er);
    const bool left = sl >= 0.0, right = sr <= 0.0, star_left = ss >= 0.0;
    f0[i] = left ? fl0 : right ? fr0 : star_left ? ql0 : qr0;
    f1[i] = left ? fl1 : right ? fr1 : star_left ? ql1 : qr1;
    f2[i] = left ? fl2 : right ? fr2 : star_left ? ql2 : qr2;
    f3[i] = left ? fl3 : right ? fr3 : star_left ? ql3 : qr3;
    f4[i] = left ? fl4 : right ? fr4 : star_left ? ql4 : qr4;
  }
}

}  // namespace beamride::cfd

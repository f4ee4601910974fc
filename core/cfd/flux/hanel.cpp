// Haenel's flux-vector splitting: van Leer's Mach-number splitting of the mass flux and pressure,
// with the energy flux carried by the total enthalpy H, so that F^+/- = m^+/- (1, u, v, w, H) + (0, p^+/-, 0,
// 0, 0). Used by AUSM-DV's shock fix (docs/models.md#the-flow-solvers-numerics).
#include <cmath>

#include "core/cfd/flux/flux.hpp"

namespace beamride::cfd {

namespace {
struct Split {
  double m, p;
};
// mass flux and pressure carried towards +n (sign = +1) or -n (sign = -1)
inline Split van_leer(double rho, double u, double p, double c, double sign) {
  const double mach = u / c;
  if (sign * mach >= 1.0) return {rho * u, p};
  if (sign * mach <= -1.0) return {0.0, 0.0};
  const double q = mach + sign;
  return {sign * 0.25 * rho * c * q * q, 0.25 * p * q * q * (2.0 - sign * mach)};
}
}  // namespace

void flux_hanel_face(const double wl[kNumVars], const double wr[kNumVars], double gamma, double f[kNumVars]) {
  const double g1 = gamma / (gamma - 1.0);
  const double cl = std::sqrt(gamma * wl[4] / wl[0]), cr = std::sqrt(gamma * wr[4] / wr[0]);
  const double hl = g1 * wl[4] / wl[0] + 0.5 * (wl[1] * wl[1] + wl[2] * wl[2] + wl[3] * wl[3]);
  const double hr = g1 * wr[4] / wr[0] + 0.5 * (wr[1] * wr[1] + wr[2] * wr[2] + wr[3] * wr[3]);
  const Split sp = van_leer(wl[0], wl[1], wl[4], cl, 1.0);
  const Split sm = van_leer(wr[0], wr[1], wr[4], cr, -1.0);
  f[0] = sp.m + sm.m;
  f[1] = sp.m * wl[1] + sm.m * wr[1] + sp.p + sm.p;
  f[2] = sp.m * wl[2] + sm.m * wr[2];
  f[3] = sp.m * wl[3] + sm.m * wr[3];
  f[4] = sp.m * hl + sm.m * hr;
}

}  // namespace beamride::cfd

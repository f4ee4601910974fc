// Numerical fluxes through a face, in the face-normal frame (docs/cfd.md). One file per scheme.
#pragma once

#include <string>

#include "core/cfd/row.hpp"

namespace beamride::cfd {

enum class Flux { ausmdv, hllc };

// AUSM-DV (Wada & Liou, SIAM J. Sci. Comput. 18(3):633-657, 1997) with its entropy fix
// (docs/models.md#the-flow-solvers-numerics).
void flux_ausmdv(const ConstRow& wl, const ConstRow& wr, int n, double gamma, const Row& flux);
// HLLC (Toro, Spruce & Speares, Shock Waves 4:25-34, 1994) with Einfeldt's wave-speed estimates.
void flux_hllc(const ConstRow& wl, const ConstRow& wr, int n, double gamma, const Row& flux);
// Haenel's flux-vector splitting (van Leer Mach splitting, energy flux carried by H; Haenel, Schwane &
// Seider, AIAA-87-1105, 1987): AUSM-DV's shock fix on faces transverse to a detected shock.
void flux_hanel_face(const double wl[kNumVars], const double wr[kNumVars], double gamma,
                     double flux[kNumVars]);

FluxRowFn flux_row(Flux f);
Flux parse_flux(const std::string& name);  // "ausmdv", "hllc"
std::string to_string(Flux f);

}  // namespace beamride::cfd

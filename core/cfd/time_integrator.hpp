// Explicit time integrators as weight tables (STYLE: low-storage RK stages, not one class per method).
// Stage s: U_s = a_s U_0 + b_s U_{s-1} + c_s dt L(U_{s-1}).
// SSP-RK2 and SSP-RK3: Shu & Osher, J. Comput. Phys. 77:439-471, 1988 (Gottlieb & Shu, Math. Comp. 1998).
#pragma once

#include <stdexcept>
#include <string>

namespace beamride::cfd {

enum class TimeScheme { euler, ssp_rk2, ssp_rk3 };

struct RkTable {
  int stages;
  double a[3], b[3], c[3];
};

inline RkTable rk_table(TimeScheme s) {
  switch (s) {
    case TimeScheme::euler:
      return {1, {0.0}, {1.0}, {1.0}};
    case TimeScheme::ssp_rk2:
      return {2, {0.0, 0.5}, {1.0, 0.5}, {1.0, 0.5}};
    case TimeScheme::ssp_rk3:
      return {3, {0.0, 0.75, 1.0 / 3.0}, {1.0, 0.25, 2.0 / 3.0}, {1.0, 0.25, 2.0 / 3.0}};
  }
  throw std::invalid_argument("unknown time scheme");
}

inline TimeScheme parse_time_scheme(const std::string& name) {
  if (name == "euler") return TimeScheme::euler;
  if (name == "ssp-rk2") return TimeScheme::ssp_rk2;
  if (name == "ssp-rk3") return TimeScheme::ssp_rk3;
  throw std::invalid_argument("unknown time scheme '" + name + "' (expected euler, ssp-rk2 or ssp-rk3)");
}

inline std::string to_string(TimeScheme s) {
  return s == TimeScheme::euler ? "euler" : s == TimeScheme::ssp_rk2 ? "ssp-rk2" : "ssp-rk3";
}

}  // namespace beamride::cfd

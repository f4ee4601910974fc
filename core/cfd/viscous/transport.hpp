// Molecular transport of an ideal gas (docs/models.md#the-flow-solvers-numerics): viscosity by Sutherland's
// law in the USSA-1976 form mu = beta T^{3/2} / (T + S), beta = 1.458e-6 kg m^-1 s^-1 K^-1/2, S = 110.4 K
// (equivalently mu_ref = 1.716e-5 Pa s at 273.15 K), or a constant viscosity (exact verification
// cases); heat conductivity k = c_p mu / Pr with a constant Prandtl number, Pr = 0.72, and the eddy
// conductivity c_p mu_t / Pr_t, Pr_t = 0.9 (NASA Turbulence Modeling Resource, "Implementing
// Turbulence Models into the Compressible RANS Equations").
// Sutherland's law is a fit for air below ~2000 K; in the >10^4 K laser plasma it is extrapolated (no
// clipping: the blast's time step is acoustic there, the viscous one is not binding).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

namespace beamride::cfd {

enum class ViscosityLaw { sutherland, constant };

struct GasTransport {
  double gas_constant = 287.05;  // J kg^-1 K^-1 (dry air)
  ViscosityLaw law = ViscosityLaw::sutherland;
  double sutherland_beta = 1.458e-6;  // kg m^-1 s^-1 K^-1/2
  double sutherland_s_K = 110.4;
  double viscosity_Pa_s = 1.8e-5;  // constant
  double prandtl = 0.72;
  double prandtl_turbulent = 0.9;

  double viscosity(double temperature_K) const {
    if (law == ViscosityLaw::constant) return viscosity_Pa_s;
    return sutherland_beta * temperature_K * std::sqrt(temperature_K) / (temperature_K + sutherland_s_K);
  }
  double cp(double gamma) const { return gamma * gas_constant / (gamma - 1.0); }
  // Throws std::invalid_argument naming the bad constant.
  void validate() const {
    auto positive = [](double v, const char* name) {
      if (!(v > 0.0) || !std::isfinite(v))
        throw std::invalid_argument(std::string("GasTransport: ") + name + " must be positive");
    };
    positive(gas_constant, "gas_constant");
    positive(prandtl, "prandtl");
    positive(prandtl_turbulent, "prandtl_turbulent");
    if (law == ViscosityLaw::constant)
      positive(viscosity_Pa_s, "viscosity_Pa_s");
    else
      positive(sutherland_beta, "sutherland_beta"), positive(sutherland_s_K, "sutherland_s_K");
  }
};

inline std::string to_string(ViscosityLaw l) {
  return l == ViscosityLaw::sutherland ? "sutherland" : "constant";
}

}  // namespace beamride::cfd

// Run-time choice of the flux: a function pointer per row.
#include <stdexcept>

#include "core/cfd/flux/flux.hpp"

namespace beamride::cfd {

FluxRowFn flux_row(Flux f) {
  switch (f) {
    case Flux::ausmdv:
      return &flux_ausmdv;
    case Flux::hllc:
      return &flux_hllc;
  }
  throw std::invalid_argument("unknown flux");
}

Flux parse_flux(const std::string& name) {
  if (name == "ausmdv") return Flux::ausmdv;
  if (name == "hllc") return Flux::hllc;
  throw std::invalid_argument("unknown flux '" + name + "' (expected ausmdv or hllc)");
}

std::string to_string(Flux f) {
  return f == Flux::ausmdv ? "ausmdv" : "hllc";
}

}  // namespace beamride::cfd

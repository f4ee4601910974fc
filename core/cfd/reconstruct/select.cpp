// Run-time choice of the reconstruction: a function pointer per row.
#include <stdexcept>

#include "core/cfd/reconstruct/reconstruct.hpp"

namespace beamride::cfd {

ReconstructRowFn reconstruction_row(Reconstruction r) {
  switch (r) {
    case Reconstruction::first_order:
      return &reconstruct_first_order;
    case Reconstruction::muscl_primitive:
      return &reconstruct_muscl_primitive;
    case Reconstruction::muscl_characteristic:
      return &reconstruct_muscl_characteristic;
  }
  throw std::invalid_argument("unknown reconstruction");
}

Reconstruction parse_reconstruction(const std::string& name) {
  if (name == "first-order") return Reconstruction::first_order;
  if (name == "muscl-primitive") return Reconstruction::muscl_primitive;
  if (name == "muscl-characteristic") return Reconstruction::muscl_characteristic;
  throw std::invalid_argument("unknown reconstruction '" + name +
                              "' (expected first-order, muscl-primitive or muscl-characteristic)");
}

std::string to_string(Reconstruction r) {
  switch (r) {
    case Reconstruction::first_order:
      return "first-order";
    case Reconstruction::muscl_primitive:
      return "muscl-primitive";
    case Reconstruction::muscl_characteristic:
      return "muscl-characteristic";
  }
  return "?";
}

}  // namespace beamride::cfd

// Run-time choice of the reconstruction: a function pointer per row.
#include <stdexcept>

#include "core/cfd/reconstruct/reconstruct.hpp"

namespace beamride::cfd {

ReconstructRowFn reconstruction_row(Reconstruction r) {
  switch (r) {
    case Reconstruction::kFirstOrder:
      return &reconstruct_first_order;
    case Reconstruction::kMusclPrimitive:
      return &reconstruct_muscl_primitive;
    case Reconstruction::kMusclCharacteristic:
      return &reconstruct_muscl_characteristic;
  }
  throw std::invalid_argument("unknown reconstruction");
}

Reconstruction parse_reconstruction(const std::string& name) {
  if (name == "first-order") return Reconstruction::kFirstOrder;
  if (name == "muscl-primitive") return Reconstruction::kMusclPrimitive;
  if (name == "muscl-characteristic") return Reconstruction::kMusclCharacteristic;
  throw std::invalid_argument("unknown reconstruction '" + name +
                              "' (expected first-order, muscl-primitive or muscl-characteristic)");
}

std::string to_string(Reconstruction r) {
  switch (r) {
    case Reconstruction::kFirstOrder:
      return "first-order";
    case Reconstruction::kMusclPrimitive:
      return "muscl-primitive";
    case Reconstruction::kMusclCharacteristic:
      return "muscl-characteristic";
  }
  return "?";
}

}  // namespace beamride::cfd

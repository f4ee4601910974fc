// The 3-D forest: octrees (p8est), the 2-D source compiled in p8est's names. See forest_impl.hpp.
#include <p4est_to_p8est.h>
#include <p8est_communication.h>
#include <p8est_extended.h>
#include <p8est_ghost.h>
#include <p8est_mesh.h>

#include "core/cfd/amr/forest_impl.hpp"

namespace beamride::cfd {

std::unique_ptr<AmrForest> make_forest_3d(const AmrOptions& amr, const SolverOptions& options,
                                          const Boundaries& boundaries, bool world) {
  amr_init_library();
  return std::make_unique<Forest>(amr, options, boundaries, world);
}

}  // namespace beamride::cfd

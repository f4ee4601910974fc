// The 2-D forest: quadtrees (p4est). See forest_impl.hpp.
#include <p4est_communication.h>
#include <p4est_extended.h>
#include <p4est_ghost.h>
#include <p4est_mesh.h>

#include "core/cfd/amr/forest_impl.hpp"

namespace beamride::cfd {

std::unique_ptr<AmrForest> make_forest_2d(const AmrOptions& amr, const SolverOptions& options,
                                          const Boundaries& boundaries, bool world) {
  amr_init_library();
  return std::make_unique<Forest>(amr, options, boundaries, world);
}

}  // namespace beamride::cfd

// Energy deposition at an instant (docs/models.md#blast-waves, docs/models.md#beam-optics-and-thrust-decay):
// a given energy field, e.g. from ray tracing, is added to the flow with an internal:kinetic split, the
// kinetic part as a velocity directed away from the source (a point, or a line through a point). Each cell's
// total energy rises by exactly its deposited energy, so the total is conserved to round-off whatever the
// split.
#pragma once

#include <functional>
#include <vector>

#include "core/cfd/solver.hpp"

namespace beamride::cfd {

struct DepositionSource {
  Vec3 point{0, 0, 0};
  Vec3 direction{0, 0, 0};  // zero: a point source (spherical); else a line through `point`
  // > 0 (with a direction): a ring of this radius about the line, centred on `point` (the focal ring):
  // the kinetic share points away from the nearest point of the ring.
  double ring_radius = 0.0;
};

// energy_J[Extent::index(i,j,k)] for interior cells (other entries ignored), J per cell: the energy
// density of a cell rises by energy_J / V, and with cut-cell walls by energy_J / (kappa V), its fluid
// volume (energy on a covered cell, kappa = 0, is not deposited).
// internal_fraction in [0, 1]. Returns the deposited total, J. Cells on the source get it all as heat.
double deposit_energy(Solver& solver, const std::vector<double>& energy_J, double internal_fraction,
                      const DepositionSource& source);

// One cell's share of deposit_energy: q J into the conserved values u[v * plane] of a cell of (fluid)
// volume `volume` centred at x, with deposit_energy's split and arithmetic (the forest's coupled pulse
// deposits through it too).
void deposit_in_cell(double* u, std::size_t plane, double q, double volume, const Vec3& x,
                     double internal_fraction, const DepositionSource& source);

// Energy field of total energy_J spread uniformly by volume over the interior cells whose centre lies
// within `radius` of the source (point or line); throws if no cell is inside.
std::vector<double> uniform_energy_field(const Grid& grid, double energy_J, double radius,
                                         const DepositionSource& source);

}  // namespace beamride::cfd

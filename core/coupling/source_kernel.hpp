// The laser energy on the flow cells as a field of fixed physical width (docs/coupling.md#the-source-model).
//
// Every deposition point (a ray-traced focal cell's energy, or a max_point source) is spread by the
// same smooth compact kernel, a product over the axes of the profile k(t): a Gaussian of full width
// at half maximum `width` (σ = width / (2 sqrt(2 ln 2))) truncated at |t| = 4σ and made C² there by
// subtracting its second-order Taylor polynomial in t² about the cutoff (1.4 % of the peak at t = 0,
// so the product is isotropic to that level). Its energy goes to the gas inside the kernel's support only:
// each point's kernel is integrated over the fluid part of the block (the solver's fluid cells, and in the
// cells the surface cuts only the quadrature nodes outside the solids by the signed distance; with
// cut-cell walls those nodes weigh the cell's fluid volume kappa V together) and
// normalised by that integral, so the block receives exactly the points' energy (to round-off), none
// of it on a solid cell, and the share of the kernel that the solids cover goes to the rest of the
// same kernel's gas (reported as `in_solid_J`).
//
// The integral is a midpoint quadrature on a lattice of n × n (× n) nodes per cell, n = max(2,
// ceil(3 h / σ)) so that the node spacing s = h/n is at most σ/3 and falls with h: each point is put
// on the nodes around it by linear (cloud-in-cell) weights, which keep its energy and its centroid,
// and the kernel acts from node to node as a separable sum along each axis. On an axisymmetric block
// (x along the axis, y the radius, per radian) a point (x, r) stands for the ring of radius r about
// the axis, and its kernel is the azimuthal mean of the 3-D Gaussian about the ring's points:
// k(x - x0) k(r - r0) I0(r r0 / σ^2) e^(-r r0 / σ^2) (exact for the untapered Gaussian), with the volume
// element r dr dx of the annular cells (smooth through the axis, a torus for r0 >> σ, a sphere on
// the axis). With the z -> -z symmetry plane the block's mirror image is part of the lattice, so the
// kernels of points near the plane reach across it as they would in the whole box, and the half
// block gets the z >= 0 half of the field.
#pragma once

#include <functional>
#include <vector>

#include "core/cfd/grid.hpp"

namespace beamride::coupling {

// The kernel's σ for a width (full width at half maximum) and its truncation, 4σ along each axis.
double kernel_sigma(double width_m);
inline double kernel_cutoff(double width_m) {
  return 4.0 * kernel_sigma(width_m);
}
// The profile k(t) (peak 1 - 41 e^-8 at t = 0, zero with its first two derivatives at |t| = 4σ).
double kernel_profile(double t, double sigma);

struct KernelPoint {
  cfd::Vec3 position{0, 0, 0};  // 3-D: (x, y, z); axisymmetric: (x, r, 0)
  double energy_J = 0;          // axisymmetric: per radian (the ring's energy / 2π)
};

struct KernelBlock {
  const cfd::Grid* grid = nullptr;  // a uniform or axisymmetric block
  // 1 for a fluid cell, 0 for a solid one (Extent::index, ghosts included); empty: all fluid.
  std::vector<double> fluid;
  // Signed distance of the solids (negative inside); empty: the fluid cells are all gas.
  std::function<double(const cfd::Vec3&)> distance;
  // Cut-cell walls (core/cfd/cut_cell.hpp): the fluid fraction of each cell (Extent::index, ghosts
  // included), whose conserved variables are densities per fluid volume kappa V. Given, the gas nodes
  // of a cell with 0 < kappa < 1 weigh kappa V together (the nodes outside the solids by the signed
  // distance, scaled; all nodes alike where none is outside), so that the kernel integrates over the
  // cells' fluid volumes. Empty: the fluid cells' gas nodes weigh their volume (staircase walls).
  std::vector<double> kappa;
  // The block is the half z >= 0 of a box symmetric under z -> -z (its lower z face at 0).
  bool mirror_z = false;
};

struct KernelDeposit {
  std::vector<double> energy_J;  // per cell (Extent::index, ghosts 0), J (axisymmetric: per radian)
  double deposited_J = 0;        // the sum over the block's cells
  double in_solid_J = 0;         // the kernels' weight over the solids, given to their gas
  int nodes_per_cell = 0;        // n
};

// Throws std::invalid_argument for a width that is not positive and finite, a point that is not
// finite or whose energy is negative, and a point whose kernel holds no gas.
KernelDeposit deposit_with_kernel(const KernelBlock& block, const std::vector<KernelPoint>& points,
                                  double width_m);

// e^(-z) I0(z), z >= 0 (the modified Bessel function of order 0, scaled): the power series below 50,
// the asymptotic series above (relative error below 1e-12 on both sides).
double bessel_i0_scaled(double z);

}  // namespace beamride::coupling

// Reconstructions of face states from cell averages (docs/models.md#the-flow-solvers-numerics). One file per
// scheme.
#pragma once

#include <string>

#include "core/cfd/row.hpp"

namespace beamride::cfd {

enum class Reconstruction { first_order, muscl_primitive, muscl_characteristic };

// Godunov's first-order: face values equal the cell average.
void reconstruct_first_order(const ConstRow& wm, const ConstRow& w0, const ConstRow& wp, int n, double gamma,
                             const Row& lo, const Row& hi);
// MUSCL (van Leer 1979) on primitive variables, minmod slope limiter (Roe 1986).
void reconstruct_muscl_primitive(const ConstRow& wm, const ConstRow& w0, const ConstRow& wp, int n,
                                 double gamma, const Row& lo, const Row& hi);
// MUSCL on characteristic variables of the cell's state, minmod limited
// (docs/models.md#the-flow-solvers-numerics).
void reconstruct_muscl_characteristic(const ConstRow& wm, const ConstRow& w0, const ConstRow& wp, int n,
                                      double gamma, const Row& lo, const Row& hi);

ReconstructRowFn reconstruction_row(Reconstruction r);
Reconstruction parse_reconstruction(const std::string& name);  // "first-order", "muscl-primitive", ...
std::string to_string(Reconstruction r);

}  // namespace beamride::cfd

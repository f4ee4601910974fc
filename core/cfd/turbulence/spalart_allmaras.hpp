// The Spalart-Allmaras one-equation model, version "SA-neg" of the NASA Turbulence Modeling Resource
// (https://turbmodels.larc.nasa.gov/spalart.html; Allmaras, Johnson & Spalart, ICCFD7-1902, 2012),
// optionally without the f_t2 term ("SA-noft2" in the positive branch: fully turbulent, no laminar
// suppression). Non-conservative form of the TMR page (the standard one for compressible flow too):
//   D nu~/Dt = c_b1 (1 - f_t2) S~ nu~ - (c_w1 f_w - c_b1 f_t2 / kappa^2) (nu~/d)^2
//            + (1/sigma) [div((nu + nu~) grad nu~) + c_b2 |grad nu~|^2],
//   mu_t = rho nu~ f_v1,  f_v1 = chi^3 / (chi^3 + c_v1^3),  chi = nu~/nu,
//   S~ = Omega + S_bar, S_bar = nu~ f_v2 / (kappa^2 d^2), f_v2 = 1 - chi / (1 + chi f_v1),
//        replaced by Omega + Omega (c_2^2 Omega + c_3 S_bar) / ((c_3 - 2 c_2) Omega - S_bar) when
//        S_bar < -c_2 Omega (TMR Note 1(c), standard for SA-neg; c_2 = 0.7, c_3 = 0.9),
//   r = min(nu~ / (S~ kappa^2 d^2), 10) (r = 10 where S~ = 0), g = r + c_w2 (r^6 - r),
//   f_w = g [(1 + c_w3^6) / (g^6 + c_w3^6)]^{1/6},  f_t2 = c_t3 exp(-c_t4 chi^2).
// For nu~ < 0 (SA-neg): production c_b1 (1 - c_t3) Omega nu~, destruction term + c_w1 (nu~/d)^2,
// diffusion coefficient nu + nu~ f_n with f_n = (c_n1 + chi^3) / (c_n1 - chi^3), and mu_t = 0.
// Constants (TMR): c_b1 = 0.1355, sigma = 2/3, c_b2 = 0.622, kappa = 0.41, c_w2 = 0.3, c_w3 = 2,
// c_v1 = 7.1, c_t3 = 1.2, c_t4 = 0.5, c_n1 = 16, c_w1 = c_b1/kappa^2 + (1 + c_b2)/sigma = 3.2391.
// Boundary values: nu~ = 0 at walls, nu~_farfield = 3 nu_inf (TMR; 3 to 5).
//
// Discretisation: nu~ is an extra cell-centred scalar advanced after (segregated from) the mean flow,
// with first-order upwind advection (as CFL3D and FUN3D do for the TMR verification cases), central
// diffusion with the face gradient of gradient.hpp, Omega and |grad nu~|^2 from cell gradients.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/cfd/boundary.hpp"
#include "core/cfd/field.hpp"
#include "core/cfd/grid.hpp"
#include "core/cfd/viscous/viscous.hpp"

namespace beamride::cfd {

struct SaConstants {
  double cb1 = 0.1355, cb2 = 0.622, sigma = 2.0 / 3.0, kappa = 0.41;
  double cw2 = 0.3, cw3 = 2.0, cv1 = 7.1, ct3 = 1.2, ct4 = 0.5, cn1 = 16.0;
  double c2 = 0.7, c3 = 0.9;  // Note 1(c) of the TMR page
  double cw1() const { return cb1 / (kappa * kappa) + (1.0 + cb2) / sigma; }
};

enum class SaVariant { sa_neg, sa_neg_noft2 };
std::string to_string(SaVariant v);

// Source terms of one cell: s = production - destruction (the right-hand side without transport),
// and the implicit diagonal max(0, -ds/dnu~) (destruction and negative production only).
struct SaSource {
  double production = 0.0, destruction = 0.0, source = 0.0, jacobian_diag = 0.0;
};
SaSource sa_source(const SaConstants& k, bool ft2, double nu_tilde, double nu, double vorticity, double d);

// The grid is passed to every call (the solver that owns the model is movable).
class SpalartAllmaras {
 public:
  // wall_distance: one value per cell (Extent::index), positive in the fluid.
  SpalartAllmaras(const Grid& grid, SaVariant variant, std::vector<double> wall_distance);

  // nu~ per cell, ghosts included (m^2/s).
  std::vector<double>& nu_tilde() { return nt_; }
  const std::vector<double>& nu_tilde() const { return nt_; }
  const std::vector<double>& wall_distance() const { return d_; }
  void set_freestream(double nu_tilde_inf) { nt_inf_ = nu_tilde_inf; }
  double freestream() const { return nt_inf_; }
  SaVariant variant() const { return variant_; }

  // Boundary ghosts of nu~ (after the primitive ghosts are filled).
  void fill_ghosts(const Grid& grid, const Boundaries& b, const Field& w);
  // mu_t = rho nu~ f_v1 (0 for nu~ < 0) at every cell, ghosts included; mu: molecular viscosity.
  void eddy_viscosity(const Field& w, const std::vector<double>& mu, double* mu_t) const;

  // Residual R = V dnu~/dt of the interior fluid cells (mask: 1 fluid, 0 solid, or nullptr), after
  // fill_ghosts and ViscousTerms::prepare (velocity gradients, molecular viscosity). Also stores the
  // implicit diagonal (without V/dt) and the face coefficients used by implicit_update.
  void residual(const Grid& grid, const Field& w, const ViscousTerms& vt, const double* mask, int threads);
  const std::vector<double>& residual_values() const { return res_; }
  const std::vector<double>& source_diagonal() const { return src_diag_; }

  // nu~ += dnu~ from the linearised implicit Euler step (V/dt + A) dnu~ = R with A the upwind
  // advection + diffusion + source Jacobian, by symmetric Gauss-Seidel (one forward and one backward
  // sweep in the same order as the mean-flow LU-SGS). dt: per cell. Returns the L2 norm of R/V.
  double implicit_update(const Grid& grid, const std::vector<double>& dt, const double* mask);
  // Explicit Euler with the source point-implicit: nu~ += dt R/V / (1 + dt A_src).
  void explicit_update(const Grid& grid, double dt, const double* mask);

  std::size_t memory_bytes() const;

 private:
  SaVariant variant_;
  SaConstants k_{};
  std::vector<double> d_, nt_, res_, diag_, src_diag_, delta_;
  std::vector<double> coef_[3][2];  // coefficient of the lower/upper neighbour in direction d
  Field grad_;                      // grad nu~
  double nt_inf_ = 0.0;
};

}  // namespace beamride::cfd

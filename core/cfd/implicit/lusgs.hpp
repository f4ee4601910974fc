// LU-SSOR (LU-SGS) implicit relaxation for steady states (Yoon & Jameson, AIAA J. 26(9):1025, 1988;
// docs/models.md#the-flow-solvers-numerics), matrix-free in delta form:
//   (D + L) D^-1 (D + U) dU = R,   R = V dU/dt = sum_faces (F_lower - F_upper) . S  (the residual)
// with the Jacobian split A^+- = (A +- beta rho_A I)/2, rho_A = |V . S| + c |S|, so that
//   D = V/dt + (beta/2) sum_f rho_A(U_c, S_f) + sum_f rho_v,f                (a scalar per cell),
//   forward  (cells in i + j + k order): dU*_c = D^-1 [R_c + sum_lower (dF_nb(S_f) + beta rho_nb dU*_nb)/2],
//   backward:                            dU_c = dU*_c - D^-1 sum_upper (dF_nb(S_f) - beta rho_nb dU_nb)/2,
// dF_nb(S) = F(U_nb + dU_nb) . S - F(U_nb) . S the Euler flux difference (no Jacobian matrix formed).
// Viscous Jacobians are dropped as in the paper; stabilisation: their spectral radius
// rho_v,f = nu_f |S_f|^2 / V_f (nu_f = max(4/3, gamma/Pr) (mu + mu_t)/rho averaged over the face, V_f
// the mean of the two volumes) is added to the diagonal, which keeps D dominant at any dt near walls
// (the option `viscous_offdiagonal` also adds rho_v,f dU_nb to the sweeps: the scalar viscous Jacobian).
// Ghost and solid neighbours have dU = 0 (explicit boundary conditions).
// The sweeps run over hyperplanes of rows (j + k = const; i in order inside a row): the rows of a
// hyperplane are independent, so threads share them, and every cell sees the same arithmetic in the
// same order whatever the thread count.
#pragma once

#include <vector>

#include "core/cfd/field.hpp"
#include "core/cfd/grid.hpp"

namespace beamride::cfd {

struct LuSgsSettings {
  double beta = 1.5;  // >= 1: spectral-radius factor of the Jacobian split (see steady.hpp)
  bool viscous_offdiagonal = false;
};

class LuSgs {
 public:
  LuSgs(const Grid& grid, double gamma, const LuSgsSettings& settings);
  // u: conserved, w: primitive (ghosts filled), residual: R per interior cell (volume-integrated),
  // dt: local time step per cell, nu: viscous diffusivity nu_max per cell or nullptr (inviscid),
  // mask: 1 fluid / 0 solid or nullptr. Writes dU at interior fluid cells (0 elsewhere).
  void solve(const Field& u, const Field& w, const Field& residual, const std::vector<double>& dt,
             const double* nu, const double* mask, Field& du, int threads);
  const LuSgsSettings& settings() const { return settings_; }
  std::size_t memory_bytes() const { return diag_.size() * sizeof(double); }

 private:
  const Grid* grid_;
  double gamma_;
  LuSgsSettings settings_;
  std::vector<double> diag_;
};

// Euler flux through the area vector s of conserved state q: (rho V, rho u V + p s, ..., (E + p) V),
// V = u . s.
void euler_flux(const double q[5], const double s[3], double gamma, double f[5]);

}  // namespace beamride::cfd

// Steady-state marching (paper Section II.A: the steady flow around the spinning vehicle, LU-SSOR):
// local time stepping, either the explicit scheme's Runge-Kutta stages with a per-cell time step or the
// LU-SGS implicit relaxation (implicit/lusgs.hpp) with a CFL number ramped from cfl_start to cfl;
// the residual history is recorded and the march stops when the L2 norms of the mass, momentum and
// energy residuals (and the turbulence variable's) have each fallen by `tolerance` relative to their
// largest value so far (a norm that has stayed zero, e.g. the mass residual of a fully developed
// channel, counts as converged), or when the density residual is below `absolute_tolerance`.
// Stabilisation of LU-SGS: the spectral-radius factor beta (default 1; Blazek, Computational Fluid
// Dynamics, §6.2.4, gives 1 < beta <= 2: with AUSM-DV, whose numerical flux is not the split
// (A +- rho_A)/2 it is linearised as, beta = 1 can let an acoustic mode grow at CFL 1e3, and the
// immersed spinning cylinder of test_viscous_axisymmetric converges only with 1.5, while the pulse's
// spinning vehicle stalls less with 1: drop 0.13 against 0.67 after 20,000 iterations), the viscous
// spectral radius on the diagonal, the CFL ramp, and a rejected iteration (a non-physical state)
// retried from the same state with half the CFL number.
// Limitation: the scalar dissipation beta rho_A acts on every equation, so modes that only diffuse
// (tangential momentum in a low-Mach, low-Reynolds channel: cell Reynolds number c dy / nu >> 1)
// converge in ~ n^2 c dy / nu iterations, no faster than the explicit scheme.
#pragma once

#include <string>
#include <vector>

#include "core/cfd/state.hpp"

namespace beamride::cfd {

enum class SteadyMethod { explicit_rk, lu_sgs };  // to_string: "explicit" (a C++ keyword), "lu-sgs"
std::string to_string(SteadyMethod m);

struct SteadyOptions {
  SteadyMethod method = SteadyMethod::lu_sgs;
  double cfl = 1e3;        // final CFL number of the local time step (explicit: the scheme's stable CFL)
  double cfl_start = 5.0;  // LU-SGS: first iteration's CFL, multiplied by cfl_growth per iteration
  double cfl_growth = 1.1;
  double beta = 1.0;                 // LU-SGS spectral-radius factor (>= 1)
  bool viscous_offdiagonal = false;  // LU-SGS: scalar viscous Jacobian in the sweeps (default: dropped)
  long max_iterations = 100000;
  double tolerance = 1e-8;          // relative drop of the L2 density residual
  double absolute_tolerance = 0.0;  // or this absolute value of the L2 density residual (kg m^-3 s^-1)
  int history_every = 1;
};

// The LU-SGS march the vehicle's flows start from (core/coupling: the spinning vehicle before a
// pulse, the aero coefficients): the CFL number ramped from 2 by 5 % an iteration up to `cfl`.
inline SteadyOptions lusgs_ramp(double cfl, double tolerance, long max_iterations, int history_every,
                                double beta = 1.0) {
  SteadyOptions o;
  o.method = SteadyMethod::lu_sgs;
  o.beta = beta;
  o.cfl = cfl;
  o.cfl_start = 2.0;
  o.cfl_growth = 1.05;
  o.tolerance = tolerance;
  o.max_iterations = max_iterations;
  o.history_every = history_every;
  return o;
}

struct ResidualRecord {
  long iteration = 0;
  double wall_s = 0.0;
  double density = 0.0;     // L2 over fluid cells of (dU/dt)_rho, kg m^-3 s^-1
  double momentum = 0.0;    // L2 of |(dU/dt)_rho u|
  double energy = 0.0;      // L2 of (dU/dt)_E
  double turbulence = 0.0;  // L2 of dnu~/dt (0 without a turbulence model)
  double cfl = 0.0;
  // The load on the immersed solids of this iterate (the residual's wall-face momentum fluxes, about
  // the wall motion's centre; axisymmetric blocks: per radian); zero without solids.
  Vec3 wall_force{0, 0, 0}, wall_moment{0, 0, 0};
};

struct SteadyResult {
  bool converged = false;
  long iterations = 0;
  long rejected = 0;  // LU-SGS iterations retried with half the CFL
  double wall_s = 0.0;
  double initial_density_residual = 0.0, final_density_residual = 0.0;
  double drop = 0.0;  // the largest of the norms' ratios to their maxima at the last iteration
  std::vector<ResidualRecord> history;
};

}  // namespace beamride::cfd

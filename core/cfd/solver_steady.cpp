// Steady-state marching of the solver (steady.hpp): local time stepping with the explicit stages or
// LU-SGS, residual history, convergence on the density residual.
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/cfd/implicit/lusgs.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::cfd {

std::string to_string(SteadyMethod m) {
  return m == SteadyMethod::explicit_rk ? "explicit" : "lu-sgs";
}

namespace {

// L2 over the interior fluid cells of |R_v0..v1| / V.
double residual_norm(const Grid& g, const Field& r, int v0, int v1, const double* mask) {
  const Extent& e = g.extent();
  double sum = 0.0;
  std::size_t n = 0;
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (mask && mask[c] == 0.0) continue;
        const double inv = 1.0 / g.volume(i, j, k);
        for (int v = v0; v <= v1; ++v) sum += (r.var(v)[c] * inv) * (r.var(v)[c] * inv);
        ++n;
      }
  return n ? std::sqrt(sum / double(n)) : 0.0;
}

double sa_residual_norm(const Grid& g, const SpalartAllmaras& sa, const double* mask) {
  const Extent& e = g.extent();
  double sum = 0.0;
  std::size_t n = 0;
  for (int k = 0; k < e.nk; ++k)
    for (int j = 0; j < e.nj; ++j)
      for (int i = 0; i < e.ni; ++i) {
        const std::size_t c = e.index(i, j, k);
        if (mask && mask[c] == 0.0) continue;
        const double x = sa.residual_values()[c] / g.volume(i, j, k);
        sum += x * x;
        ++n;
      }
  return n ? std::sqrt(sum / double(n)) : 0.0;
}

}  // namespace

SteadyResult Solver::solve_steady(const SteadyOptions& o,
                                  const std::function<void(const ResidualRecord&)>& monitor) {
  if (!(o.cfl > 0.0) || !(o.cfl_start > 0.0) || !(o.cfl_growth >= 1.0) || !(o.tolerance >= 0.0) ||
      !(o.absolute_tolerance >= 0.0) || o.max_iterations < 1 || o.history_every < 1)
    throw std::invalid_argument(
        "Solver::solve_steady: cfl, cfl_start > 0, cfl_growth >= 1, tolerances >= 0 and "
        "max_iterations, history_every >= 1 required");
  if (o.method == SteadyMethod::explicit_rk && o.cfl > 1.0)
    throw std::invalid_argument("Solver::solve_steady: the explicit scheme needs cfl <= 1");
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const Extent& e = grid_.extent();
  const double gm1 = options_.gamma - 1.0;
  const double* mask = body_ ? body_->fluid_mask().data() : nullptr;
  Field r(e, kNumVars), du(e, kNumVars);
  std::vector<double> rate, dt(e.cells_with_ghosts(), 0.0), nu;
  LuSgs lusgs(grid_, options_.gamma, {o.beta, o.viscous_offdiagonal});
  const RkTable tab = rk_table(options_.time);
  SteadyResult res;
  double cfl = o.method == SteadyMethod::lu_sgs ? std::min(o.cfl_start, o.cfl) : o.cfl;
  double peak[4] = {0.0, 0.0, 0.0, 0.0};
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - t0).count(); };
  auto for_fluid = [&](auto&& fn) {
    for (int k = 0; k < e.nk; ++k)
      for (int j = 0; j < e.nj; ++j)
        for (int i = 0; i < e.ni; ++i) {
          const std::size_t c = e.index(i, j, k);
          if (!mask || mask[c] != 0.0) fn(i, j, k, c);
        }
  };
  for (long it = 0;; ++it) {
    evaluate_residual(u_, r, nullptr, -1, 0);
    if (sa_) sa_->residual(grid_, w_, *viscous_, mask, threads_);
    ResidualRecord rec;
    rec.iteration = it;
    rec.wall_s = elapsed();
    rec.density = residual_norm(grid_, r, IDN, IDN, mask);
    rec.momentum = residual_norm(grid_, r, IM1, IM3, mask);
    rec.energy = residual_norm(grid_, r, IEN, IEN, mask);
    rec.turbulence = sa_ ? sa_residual_norm(grid_, *sa_, mask) : 0.0;
    rec.cfl = cfl;
    if (body_)
      for (const ForceMoment& l : stage_loads_)
        rec.wall_force = rec.wall_force + l.force, rec.wall_moment = rec.wall_moment + l.moment;
    if (!std::isfinite(rec.density) || !std::isfinite(rec.energy))
      throw SolverError("steady march: residual not finite", {-1, -1, -1}, {0, 0, 0}, time_, it,
                        {rec.density, rec.energy, 0, 0, 0});
    if (it == 0) res.initial_density_residual = rec.density;
    res.final_density_residual = rec.density;
    const double norms[4] = {rec.density, rec.momentum, rec.energy, rec.turbulence};
    double drop = 0.0;
    for (int q = 0; q < 4; ++q) {
      peak[q] = std::max(peak[q], norms[q]);
      if (peak[q] > 0.0) drop = std::max(drop, norms[q] / peak[q]);
    }
    res.drop = drop;
    const bool converged =
        drop <= o.tolerance || (o.absolute_tolerance > 0.0 && rec.density <= o.absolute_tolerance);
    if (it % o.history_every == 0 || converged || it == o.max_iterations) {
      res.history.push_back(rec);
      if (monitor) monitor(rec);
    }
    res.iterations = it;
    if (converged) {
      res.converged = true;
      break;
    }
    if (it == o.max_iterations) break;
    local_rates(rate);
    if (o.method == SteadyMethod::explicit_rk) {
      for_fluid([&](int, int, int, std::size_t c) { dt[c] = cfl / rate[c]; });
      // Runge-Kutta stages with the per-cell step: U_s = a U_0 + b U_{s-1} + c dt_c R(U_{s-1}) / V
      Field u0 = u_;
      for (int s = 0; s < tab.stages; ++s) {
        if (s > 0) evaluate_residual(stage_, r, nullptr, -1, 0);
        const Field& uin = s == 0 ? u0 : stage_;
        Field& uout = s == tab.stages - 1 ? u_ : stage_;
        for_fluid([&](int i, int j, int k, std::size_t c) {
          const double f = tab.c[s] * dt[c] / grid_.volume(i, j, k);
          for (int v = 0; v < kNumVars; ++v)
            uout.var(v)[c] = tab.a[s] * u0.var(v)[c] + tab.b[s] * uin.var(v)[c] + f * r.var(v)[c];
        });
      }
      if (sa_) {
        // the SA step from the iteration's initial state (residual stored above), point-implicit source
        for_fluid([&](int i, int j, int k, std::size_t c) {
          (void)i, (void)j, (void)k;
          const double dtc = dt[c];
          sa_->nu_tilde()[c] += dtc * sa_->residual_values()[c] / grid_.volume(i, j, k) /
                                (1.0 + dtc * sa_->source_diagonal()[c]);
        });
      }
    } else {
      if (viscous_) {
        nu.assign(e.cells_with_ghosts(), 0.0);
        for (std::size_t c = 0; c < nu.size(); ++c) nu[c] = viscous_->diffusivity(c, w_);
      }
      // a non-physical trial state is retried from the same state with half the CFL number
      for (int attempt = 0;; ++attempt) {
        for_fluid([&](int, int, int, std::size_t c) { dt[c] = cfl / rate[c]; });
        lusgs.solve(u_, w_, r, dt, viscous_ ? nu.data() : nullptr, mask, du, threads_);
        std::size_t bad = std::numeric_limits<std::size_t>::max();
        for_fluid([&](int, int, int, std::size_t c) {
          double q[kNumVars];
          for (int v = 0; v < kNumVars; ++v) q[v] = u_.var(v)[c] + du.var(v)[c];
          const double eint = q[4] - 0.5 * (q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) / q[0];
          if (!(q[0] > 0.0 && eint > 0.0 && std::isfinite(eint * gm1)) &&
              bad == std::numeric_limits<std::size_t>::max())
            bad = c;
        });
        if (bad == std::numeric_limits<std::size_t>::max()) break;
        ++res.rejected;
        cfl *= 0.5;
        if (attempt >= 30) {
          Field trial = u_;
          for_fluid([&](int, int, int, std::size_t c) {
            for (int v = 0; v < kNumVars; ++v) trial.var(v)[c] += du.var(v)[c];
          });
          throw_bad_cell("LU-SGS: non-physical state after 30 CFL halvings", trial, bad);
        }
      }
      for_fluid([&](int, int, int, std::size_t c) {
        for (int v = 0; v < kNumVars; ++v) u_.var(v)[c] += du.var(v)[c];
      });
      if (sa_) sa_->implicit_update(grid_, dt, mask);
      cfl = std::min(o.cfl, cfl * o.cfl_growth);
    }
    prim_current_ = false;
    prepared_ = false;
  }
  prim_current_ = false;
  prepared_ = false;
  res.wall_s = elapsed();
  return res;
}

}  // namespace beamride::cfd

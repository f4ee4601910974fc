// Flow-solver throughput: cell updates per second (one update = one full time step of the scheme on one
// cell) for the Sedov blast of the issue at 64^3 and 128^3, 1 and 2 threads, per scheme; the same
// update with the Navier-Stokes terms (laminar, and with Spalart-Allmaras) on a boundary layer; and one
// LU-SGS steady iteration (residual + implicit sweeps) per cell.
//   build/bench/bench_cfd --benchmark_filter=Sedov
//   build/bench/bench_cfd --benchmark_filter='Viscous|LuSgs'
// Real time is the timer (threads share the work); the `cpu_updates_per_s` counter divides by the
// process CPU time instead, which is what a loaded machine still measures fairly per core.
#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>

#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/solver.hpp"
#include "tests/bench/step_timer.hpp"

namespace {

using namespace beamride::cfd;
using beamride::bench::time_steps;

struct Scheme {
  Flux flux;
  Reconstruction rec;
  TimeScheme time;
};

const Scheme kSchemes[] = {
    {Flux::ausmdv, Reconstruction::muscl_characteristic, TimeScheme::ssp_rk2},  // the paper's, target
    {Flux::ausmdv, Reconstruction::muscl_primitive, TimeScheme::ssp_rk2},
    {Flux::ausmdv, Reconstruction::first_order, TimeScheme::ssp_rk2},
    {Flux::hllc, Reconstruction::muscl_characteristic, TimeScheme::ssp_rk2},
    {Flux::ausmdv, Reconstruction::muscl_characteristic, TimeScheme::euler},
    {Flux::ausmdv, Reconstruction::muscl_characteristic, TimeScheme::ssp_rk3},
};

// args: cells per side, threads, scheme index
void Sedov(benchmark::State& state) {
  const int n = int(state.range(0));
  const int threads = int(state.range(1));
  const Scheme& sc = kSchemes[state.range(2)];
  SolverOptions o;
  o.flux = sc.flux;
  o.reconstruction = sc.rec;
  o.time = sc.time;
  o.cfl = 0.4;
  o.threads = threads;
  Solver s(Grid::uniform({n, n, n}, {{{-0.5, 0.5}, {-0.5, 0.5}, {-0.5, 0.5}}}), o,
           Boundaries::all(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e-5}; });
  const DepositionSource src{{0, 0, 0}, {0, 0, 0}};
  deposit_energy(s, uniform_energy_field(s.grid(), 1.0, 3.5 / n, src), 1.0, src);
  s.advance(1.0, 3);  // first steps (allocation of scratch, blast formed)
  const double cells = double(n) * n * n;
  time_steps(state, s, cells);
  state.counters["bytes_per_cell"] = double(s.memory_bytes()) / cells;
  state.SetLabel(to_string(sc.flux) + "/" + to_string(sc.rec) + "/" + to_string(sc.time));
}

void args(benchmark::internal::Benchmark* b) {
  for (int n : {64, 128})
    for (int t : {1, 2})
      for (int s = 0; s < int(std::size(kSchemes)); ++s) {
        if (n == 128 && s > 0 && s != 3) continue;  // 128^3: the target scheme and HLLC only
        b->Args({n, t, s});
      }
}

BENCHMARK(Sedov)->Apply(args)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Mach 2 past a sphere of radius 0.3 in a 64^3 box (the target scheme, SSP-RK2): walls 0 no body
// (the uniform block's step), 1 staircase, 2 cut cells (docs/cfd.md, "Cut-cell walls").
//   build/bench/bench_cfd --benchmark_filter=SphereWalls
void SphereWalls(benchmark::State& state) {
  const int n = int(state.range(0)), threads = int(state.range(1)), walls = int(state.range(2));
  SolverOptions o;
  o.threads = threads;
  o.cfl = 0.5;
  const Primitive inf{1.0, {2.0 * std::sqrt(1.4), 0.0, 0.0}, 1.0};
  Boundaries b = Boundaries::all(BoundaryKind::outflow);
  b.side[0][0] = BoundarySide(BoundaryKind::inflow);
  b.side[0][0].inflow = inf;
  Solver s(Grid::uniform({n, n, n}, {{{-1, 1}, {-1, 1}, {-1, 1}}}), o, b);
  s.initialize([&](const Vec3&) { return inf; });
  if (walls > 0)
    s.set_body({[](const Vec3& p) {
                  return norm(p - Vec3{0.013, 0.021, -0.017}) - 0.3;
                },
                {}},
               walls == 1 ? WallModel::staircase : WallModel::cut_cell);
  s.advance(1.0, 20);  // the bow shock forms
  time_steps(state, s, double(n) * n * n);
  state.SetLabel(walls == 0 ? "no body" : walls == 1 ? "staircase" : "cut cells");
}
BENCHMARK(SphereWalls)
    ->ArgsProduct({{64}, {1}, {0, 1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// A boundary layer over a no-slip wall at y = 0 in a 64^3 box (u = 60 m/s, air at 300 K, farfield in x
// and on top): the target scheme with the viscous fluxes (model 1) and Spalart-Allmaras (model 2);
// model 0 is the same flow inviscid (slip wall), the reference for the cost ratio.
Solver boundary_layer(int n, int threads, int model) {
  SolverOptions o;
  o.threads = threads;
  o.viscous = model > 0;
  const Primitive inf{1.16, {60.0, 0.0, 0.0}, 1e5};
  Boundaries b = Boundaries::all(BoundaryKind::far_field);
  for (auto& d : b.side)
    for (auto& s : d) s.inflow = inf;
  b.side[1][0] = BoundarySide(model > 0 ? BoundaryKind::no_slip_wall : BoundaryKind::slip_wall);
  b.side[2][0] = BoundarySide(BoundaryKind::symmetry);
  b.side[2][1] = BoundarySide(BoundaryKind::symmetry);
  Solver s(Grid::uniform({n, n, n}, {{{0.0, 0.1}, {0.0, 0.1}, {0.0, 0.1}}}), o, b);
  s.initialize([&](const Vec3& x) {
    Primitive q = inf;
    q.velocity[0] = 60.0 * std::tanh(x[1] / 0.01) * (1.0 + 0.1 * std::sin(60.0 * x[2]));
    return q;
  });
  if (model == 2) s.set_turbulence(SaVariant::sa_neg, 3.0 * 1.6e-5, 3.0 * 1.6e-5);
  return s;
}

// args: cells per side, threads, model (0 Euler, 1 Navier-Stokes, 2 + Spalart-Allmaras)
void Viscous(benchmark::State& state) {
  const int n = int(state.range(0)), threads = int(state.range(1)), model = int(state.range(2));
  Solver s = boundary_layer(n, threads, model);
  s.advance(1.0, 3);
  const double cells = double(n) * n * n;
  time_steps(state, s, cells);
  state.counters["bytes_per_cell"] = double(s.memory_bytes()) / cells;
  state.SetLabel(model == 0 ? "euler" : model == 1 ? "navier-stokes" : "navier-stokes + sa-neg");
}
BENCHMARK(Viscous)
    ->ArgsProduct({{64}, {1, 2}, {0, 1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// One LU-SGS iteration of the same boundary layer (residual, local time steps, forward and backward
// sweeps, update; SA: its residual and implicit update too): 10 iterations per benchmark iteration.
void LuSgs(benchmark::State& state) {
  const int n = int(state.range(0)), threads = int(state.range(1)), model = int(state.range(2));
  Solver s = boundary_layer(n, threads, model);
  SteadyOptions o;
  o.cfl = 100.0;
  o.cfl_start = 100.0;
  o.max_iterations = 10;
  o.tolerance = 0.0;
  o.history_every = 1000;
  const std::clock_t c0 = std::clock();
  for (auto _ : state) s.solve_steady(o);
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  const double cells = 10.0 * double(n) * n * n;
  state.counters["cell_iterations_per_s"] =
      benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["cpu_cell_iterations_per_s"] = cpu > 0 ? cells * double(state.iterations()) / cpu : 0.0;
  state.SetLabel(model == 0 ? "euler" : model == 1 ? "navier-stokes" : "navier-stokes + sa-neg");
}
BENCHMARK(LuSgs)
    ->ArgsProduct({{64}, {1, 2}, {0, 1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace

// Patch throughput against the uniform block (docs/cfd.md, "Adaptive refinement"): cell updates per
// second of the Sedov blast of bench_cfd (64^3, and 256^2 in 2-D) on a forest refined uniformly to the
// same cells (patches of 8 or 16 cells a side) and on the uniform block, on 1 and 2 threads (OpenMP over
// planes on the block, over patches on the forest), AUSM-DV's shock fix off and on (the last argument) on
// both. The ratio of the two is the patches' overhead: ghost filling, refluxing, the shorter rows; with
// the fix, also the patches' flag pass and the exchange of their face ghosts' flags.
//   build/bench/bench_amr
#include <benchmark/benchmark.h>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/solver.hpp"
#include "tests/bench/step_timer.hpp"

namespace {

using namespace beamride::cfd;
using beamride::bench::time_steps;

SolverOptions options(int threads, bool shock_fix) {
  SolverOptions o;
  o.cfl = 0.4;
  o.threads = threads;
  o.shock_fix = shock_fix;
  return o;
}

// args: dim, cells per side, threads, shock fix
void UniformBlock(benchmark::State& state) {
  const int dim = int(state.range(0)), n = int(state.range(1)), threads = int(state.range(2));
  const bool fix = state.range(3) != 0;
  Solver s(Grid::uniform({n, n, dim == 3 ? n : 1}, {{{-0.5, 0.5}, {-0.5, 0.5}, {-0.5, 0.5}}}),
           options(threads, fix), Boundaries::all(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e-5}; });
  const DepositionSource src{{0, 0, 0}, {0, 0, 0}};
  deposit_energy(s, uniform_energy_field(s.grid(), 1.0, 3.5 / n, src), 1.0, src);
  s.advance(1.0, 3);
  time_steps(state, s, dim == 3 ? double(n) * n * n : double(n) * n);
}

// args: dim, cells per side, patch, threads, shock fix: every leaf at the level that gives n cells a
// side, no regrids
void Patches(benchmark::State& state) {
  const int dim = int(state.range(0)), n = int(state.range(1)), patch = int(state.range(2)),
            threads = int(state.range(3));
  const bool fix = state.range(4) != 0;
  AmrOptions a;
  a.dim = dim;
  a.box = {{{-0.5, 0.5}, {-0.5, 0.5}, {-0.5, 0.5}}};
  a.patch = patch;
  int level = 0;
  while ((patch << level) < n) ++level;
  a.min_level = a.max_level = level;
  a.regrid_every = 0;
  AmrSolver s(a, options(threads, fix), Boundaries::all(BoundaryKind::outflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e-5}; });
  s.deposit_energy({0, 0, 0}, 3.5 / n, 1.0);
  for (int i = 0; i < 3; ++i) s.step(s.stable_dt());
  time_steps(state, s, double(s.stats().cells));
  state.counters["leaves"] = double(s.stats().leaves);
}

BENCHMARK(UniformBlock)
    ->ArgsProduct({{3}, {64}, {1, 2}, {0, 1}})
    ->ArgsProduct({{2}, {256}, {1, 2}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(Patches)
    ->ArgsProduct({{3}, {64}, {8, 16, 32}, {1, 2}, {0, 1}})
    ->ArgsProduct({{2}, {256}, {8, 16}, {1, 2}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace

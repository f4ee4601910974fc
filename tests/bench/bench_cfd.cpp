// Flow-solver throughput: cell updates per second (one update = one full time step of the scheme on one
// cell) for the Sedov blast of the issue at 64^3 and 128^3, 1 and 2 threads, per scheme.
//   build/bench/bench_cfd --benchmark_filter=Sedov
// Real time is the timer (threads share the work); the `cpu_updates_per_s` counter divides by the
// process CPU time instead, which is what a loaded machine still measures fairly per core.
#include <benchmark/benchmark.h>

#include <ctime>

#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/solver.hpp"

namespace {

using namespace beamride::cfd;

struct Scheme {
  Flux flux;
  Reconstruction rec;
  TimeScheme time;
};

const Scheme kSchemes[] = {
    {Flux::kAusmdv, Reconstruction::kMusclCharacteristic, TimeScheme::kSspRk2},  // the paper's, target
    {Flux::kAusmdv, Reconstruction::kMusclPrimitive, TimeScheme::kSspRk2},
    {Flux::kAusmdv, Reconstruction::kFirstOrder, TimeScheme::kSspRk2},
    {Flux::kHllc, Reconstruction::kMusclCharacteristic, TimeScheme::kSspRk2},
    {Flux::kAusmdv, Reconstruction::kMusclCharacteristic, TimeScheme::kEuler},
    {Flux::kAusmdv, Reconstruction::kMusclCharacteristic, TimeScheme::kSspRk3},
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
           Boundaries::all(BoundaryKind::kOutflow));
  s.initialize([](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1e-5}; });
  const DepositionSource src{{0, 0, 0}, {0, 0, 0}};
  deposit_energy(s, uniform_energy_field(s.grid(), 1.0, 3.5 / n, src), 1.0, src);
  s.advance(1.0, 3);  // first steps (allocation of scratch, blast formed)
  const std::clock_t c0 = std::clock();
  for (auto _ : state) s.step(s.stable_dt());
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  const double cells = double(n) * n * n;
  state.counters["cell_updates_per_s"] = benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["cpu_updates_per_s"] = cpu > 0 ? cells * double(state.iterations()) / cpu : 0.0;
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

}  // namespace

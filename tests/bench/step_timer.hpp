// The step timer of the flow-solver benchmarks (bench_cfd, bench_amr).
#pragma once

#include <benchmark/benchmark.h>

#include <ctime>

namespace beamride::bench {

// Times the CFL steps of the benchmark's iterations on a solver s (anything with step and stable_dt):
// cell updates per second of wall time and of CPU time (the second is what a machine shared with other
// work can still measure).
template <class S>
void time_steps(benchmark::State& state, S& s, double cells) {
  const std::clock_t c0 = std::clock();
  for (auto _ : state) s.step(s.stable_dt());
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  state.counters["cell_updates_per_s"] =
      benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["cpu_updates_per_s"] = cpu > 0 ? cells * double(state.iterations()) / cpu : 0.0;
}

}  // namespace beamride::bench

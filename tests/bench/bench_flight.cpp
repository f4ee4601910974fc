// Flight benchmarks: one per-pulse candidate (a laser position simulated to the next pulse: pulse
// lookup, decay, integration over 1/26 s), with the default split integrator and with RK4, and one
// whole GA pulse with the paper's settings (population 20, 40 children, 100 generations).
#include <benchmark/benchmark.h>

#include <numbers>

#include "core/flight/flight.hpp"
#include "core/impulse/table_builder.hpp"
#include "optimizers/ga.hpp"

namespace {

using namespace beamride;

struct Case {
  flight::FlightSetup setup;
  dynamics::State state;
};

Case make_case() {
  const vehicle::Vehicle v;
  const impulse::LinearImpulseModel m;
  Case c{flight::make_setup(v, impulse::build_table_map(m, v, impulse::linear_model_axes(m))), {}};
  c.state = flight::launch_state(c.setup, {50.0, 0.004, -0.002}, 10000.0 * 2 * std::numbers::pi / 60, 0.01);
  c.state.velocity_b_mps = {12.0, 0.01, 0.0};
  return c;
}

void BM_CandidateSplit(benchmark::State& st) {
  const Case c = make_case();
  double y = 0.0;
  for (auto _ : st) {
    y = y > 0.01 ? -0.01 : y + 1e-4;
    benchmark::DoNotOptimize(flight::evaluate_candidate(c.setup, c.state, 1.0, {y, 0.001}).objective);
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_CandidateSplit);

void BM_CandidateRK4(benchmark::State& st) {
  Case c = make_case();
  c.setup.integration.method = dynamics::Method::rk4;
  c.setup.integration.max_step_s = 2e-4;
  double y = 0.0;
  for (auto _ : st) {
    y = y > 0.01 ? -0.01 : y + 1e-4;
    benchmark::DoNotOptimize(flight::evaluate_candidate(c.setup, c.state, 1.0, {y, 0.001}).objective);
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_CandidateRK4);

void BM_GaPulse(benchmark::State& st) {
  const Case c = make_case();
  opt::Rng rng(1);
  std::uint64_t evaluations = 0;
  for (auto _ : st) {
    opt::GeneticAlgorithm ga;
    opt::Problem p;
    p.dimension = 2;
    p.lower = {-0.03, -0.03};
    p.upper = {0.03, 0.03};
    p.evaluate = [&](const opt::Vector& x) {
      opt::Evaluation e;
      e.f = flight::evaluate_candidate(c.setup, c.state, 1.0,
                                       {c.state.position_m.y() + x[0], c.state.position_m.z() + x[1]})
                .objective;
      return e;
    };
    const opt::Result r = ga.minimize(p, {}, rng);
    evaluations += r.evaluations;
    benchmark::DoNotOptimize(r.f);
  }
  st.counters["evaluations_per_s"] =
      benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GaPulse)->Unit(benchmark::kMillisecond);

}  // namespace

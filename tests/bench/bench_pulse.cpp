// The coupled pulse's cost (docs/coupling.md): a whole on-axis pulse in the axisymmetric mode at the
// coarse and standard presets, and the flow solver's cell-update rate inside a 3-D coupled pulse
// (coarse, beam 3 cm off the axis and tilted 2 deg, symmetry plane) against the bare Sedov rate of
// bench_cfd, over the pulse's first 40 steps (the blast is formed: the walls and the deposition's
// hot cells are in play); and the whole on-axis pulse with cut-cell walls on the uniform block against
// the same pulse on the adaptive forest (levels 0-2, docs/coupling.md "The pulse on the forest"), both
// with AUSM-DV's shock fix (the block's scheme, on the forest's patches too), the forest's rate over its
// leaf cells.
//   build/bench/bench_pulse
#include <benchmark/benchmark.h>

#include "core/coupling/pulse.hpp"
#include "core/coupling/pulse_forest.hpp"
#include "core/vehicle/scaling.hpp"

namespace {

using namespace beamride;

coupling::PulseSetup type200(int cells_per_radius) {
  coupling::PulseSetup s;
  const vehicle::Vehicle v;
  s.vehicle = v;
  s.geometry = vehicle::LightcraftGeometry{};
  s.cells_per_radius = cells_per_radius;
  return s;
}

// args: cells per radius
void AxisymmetricPulse(benchmark::State& state) {
  coupling::PulseSetup s = type200(int(state.range(0)));
  coupling::PulseResult r;
  for (auto _ : state) r = coupling::run_pulse(s);
  state.counters["steps"] = double(r.steps);
  state.counters["cells"] = double(r.grid.cell_count);
  state.counters["cell_updates_per_s"] = r.cell_updates_per_s;
  state.counters["kb_NsJ"] = r.kb_NsJ;
}

// args: cells per radius, threads
void ThreeDPulseSteps(benchmark::State& state) {
  coupling::PulseSetup s = type200(int(state.range(0)));
  s.placement = {0.03, 0.0, 2.0 * M_PI / 180.0};
  s.max_steps = 40;
  s.solver.threads = int(state.range(1));
  coupling::PulseResult r;
  for (auto _ : state) r = coupling::run_pulse(s);
  state.counters["cells"] = double(r.grid.cell_count);
  state.counters["flow_s"] = r.flow_wall_s;
  state.counters["setup_s"] = r.setup_wall_s;
  state.counters["cell_updates_per_s"] = r.cell_updates_per_s;
}

// The on-axis pulse with cut-cell walls, the shipped scheme (AUSM-DV with its shock fix).
coupling::PulseSetup cut_cell_axis(int cells_per_radius) {
  coupling::PulseSetup s = type200(cells_per_radius);
  s.mode = coupling::PulseMode::axisymmetric;
  s.solver.walls = cfd::WallModel::cut_cell;
  s.solver.threads = 1;
  return s;
}

void count(benchmark::State& state, const coupling::PulseResult& r) {
  state.counters["steps"] = double(r.steps);
  state.counters["cells"] = double(r.grid.cell_count);  // the forest: its mean leaf cells
  state.counters["cell_updates_per_s"] = r.cell_updates_per_s;
  state.counters["dU_x_mps"] = r.dU_mps.x();
}

// args: cells per radius
void AxisymmetricPulseCutCell(benchmark::State& state) {
  const coupling::PulseSetup s = cut_cell_axis(int(state.range(0)));
  coupling::PulseResult r;
  for (auto _ : state) r = coupling::run_pulse(s);
  count(state, r);
}

// args: cells per radius (the finest level's), cells per patch side
void AxisymmetricPulseForest(benchmark::State& state) {
  const coupling::PulseSetup s = cut_cell_axis(int(state.range(0)));
  coupling::PulseRefinement levels;
  levels.max_level = 2;
  levels.patch = int(state.range(1));
  coupling::PulseResult r;
  for (auto _ : state) r = coupling::run_pulse_forest(s, levels);
  count(state, r);
}

}  // namespace

BENCHMARK(AxisymmetricPulse)->Arg(16)->Arg(24)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(ThreeDPulseSteps)->Args({16, 1})->Args({16, 2})->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(AxisymmetricPulseCutCell)->Arg(32)->Arg(64)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(AxisymmetricPulseForest)
    ->Args({32, 8})
    ->Args({64, 8})
    ->Args({64, 16})
    ->Args({128, 8})
    ->Args({128, 16})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

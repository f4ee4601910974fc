// Optics benchmarks: rays traced per second (on axis, and offset + tilted), one ray-impulse node,
// and the build of the shipped map (studies/vehicles/type200-ray.map.json: default axes, defaults).
#include <benchmark/benchmark.h>

#include "core/impulse/ray_impulse.hpp"
#include "core/optics/ray_tracer.hpp"

using namespace beamride;

static void BM_TraceOnAxis(benchmark::State& state) {
  const vehicle::LightcraftGeometry g;
  const optics::BeamSpec beam = optics::BeamSpec::from_vehicle(vehicle::Vehicle{});
  std::int64_t rays = 0;
  for (auto _ : state) {
    const auto r = optics::trace(g, beam, {});
    rays += r.rays;
    benchmark::DoNotOptimize(r.deposited_J);
  }
  state.SetItemsProcessed(rays);  // items/s = rays/s
}
BENCHMARK(BM_TraceOnAxis)->Unit(benchmark::kMillisecond);

static void BM_TraceOffsetTilted(benchmark::State& state) {
  const vehicle::LightcraftGeometry g;
  const optics::BeamSpec beam = optics::BeamSpec::from_vehicle(vehicle::Vehicle{});
  std::int64_t rays = 0;
  for (auto _ : state) {
    const auto r = optics::trace(g, beam, {0.02, 0.01, 0.1});
    rays += r.rays;
    benchmark::DoNotOptimize(r.deposited_J);
  }
  state.SetItemsProcessed(rays);
}
BENCHMARK(BM_TraceOffsetTilted)->Unit(benchmark::kMillisecond);

static void BM_RayImpulseNode(benchmark::State& state) {
  const impulse::RayImpulseModel model(vehicle::Vehicle{}, vehicle::LightcraftGeometry{});
  for (auto _ : state) benchmark::DoNotOptimize(model.increment(0.02, 0.01, 0.1));
}
BENCHMARK(BM_RayImpulseNode)->Unit(benchmark::kMillisecond);

static void BM_BuildShippedMap(benchmark::State& state) {
  const vehicle::Vehicle v;
  const vehicle::LightcraftGeometry g;
  const auto axes = impulse::ray_impulse_axes(v, g);
  for (auto _ : state) benchmark::DoNotOptimize(impulse::build_ray_impulse_map(v, g, axes).values.size());
  state.counters["nodes"] = static_cast<double>(axes.y_m.size() * axes.z_m.size() * axes.tilt_rad.size());
}
BENCHMARK(BM_BuildShippedMap)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

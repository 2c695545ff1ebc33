// Micro-benchmarks of house generation, loading, navigation and rendering.
//   build/release/bench/sim_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include "nmc/core/file_io.h"
#include "nmc/core/json_util.h"
#include "nmc/env/env.h"
#include "nmc/render/renderer.h"
#include "nmc/render/scene.h"
#include "nmc/sim/generator.h"
#include "nmc/sim/house_io.h"
#include "nmc/sim/nav.h"

namespace {

using namespace nmc;

void BM_GenerateHouse(benchmark::State& state) {
  uint64_t seed = 1;
  for (auto _ : state) benchmark::DoNotOptimize(sim::GenerateHouse(seed++));
}
BENCHMARK(BM_GenerateHouse)->Unit(benchmark::kMillisecond);

void BM_LoadHouse(benchmark::State& state) {
  const std::string path = "/tmp/nmc_bench_house.json";
  sim::SaveHouse(path, sim::GenerateHouse(5));
  for (auto _ : state) benchmark::DoNotOptimize(sim::LoadHouse(path));
}
BENCHMARK(BM_LoadHouse)->Unit(benchmark::kMillisecond);

void BM_NavMapBuild(benchmark::State& state) {
  const sim::House h = sim::GenerateHouse(5);
  for (auto _ : state) benchmark::DoNotOptimize(sim::NavMap(h, sim::AgentConfig()));
}
BENCHMARK(BM_NavMapBuild)->Unit(benchmark::kMillisecond);

void BM_DistanceField(benchmark::State& state) {
  const sim::House h = sim::GenerateHouse(5);
  const sim::NavMap nav(h, sim::AgentConfig());
  const std::vector<int> target = nav.CellsNear(h.objects.at(0).Footprint(), 0.5);
  for (auto _ : state) benchmark::DoNotOptimize(nav.DistanceTo(target));
}
BENCHMARK(BM_DistanceField)->Unit(benchmark::kMillisecond);

void BM_SceneBuild(benchmark::State& state) {
  const sim::House h = sim::GenerateHouse(5);
  for (auto _ : state) render::Scene scene(h);
}
BENCHMARK(BM_SceneBuild)->Unit(benchmark::kMillisecond);

void BM_Step(benchmark::State& state) {
  const sim::House h = sim::GenerateHouse(5);
  const sim::NavMap nav(h, sim::AgentConfig());
  sim::Pose p;
  for (int c = 0; c < nav.grid_nx() * nav.grid_nz(); ++c)
    if (nav.CellFree(c % nav.grid_nx(), c / nav.grid_nx())) {
      nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &p.x, &p.z);
      break;
    }
  int i = 0;
  for (auto _ : state) {
    const sim::StepOutcome o = nav.Step(p, (i++ % 3 == 0) ? sim::kTurnRight : sim::kForward);
    p = o.pose;
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_Step);

}  // namespace

BENCHMARK_MAIN();

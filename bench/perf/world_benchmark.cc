// What a scenario's simulator costs, piece by piece, on one default-suite
// scenario and one Bologna scenario: the world at its handover computed
// (SUMO stepped from time 0) or loaded from the cache of handover states, a
// step, a step with the observation and map a scene needs, and the fork a
// two-stage rollout makes of the running simulator.
//
//   build/bench/perf/world_benchmark [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <string>

#include "core/child_process.h"
#include "scenarios/suite_io.h"
#include "sim/evaluation.h"
#include "sim/sumo/sumo_world.h"

namespace {

namespace fs = std::filesystem;
using gtrs::scenarios::Scenario;
using gtrs::sim::SumoOptions;

// Scenario `index` of a shipped suite, t0 at its handover.
Scenario Handover(const std::string& suite, size_t index) {
  static std::map<std::string, gtrs::scenarios::Suite> loaded;
  auto it = loaded.find(suite);
  if (it == loaded.end())
    it = loaded
             .emplace(suite, gtrs::scenarios::LoadSuite(std::string(GTRS_SOURCE_DIR) +
                                                        "/scenarios/suites/" + suite + ".json"))
             .first;
  return gtrs::sim::HandoverScenario(it->second.scenarios.at(index));
}

const std::string& CacheDir() {
  static const std::string dir =
      (fs::temp_directory_path() / ("gtrs_world_benchmark_" + std::to_string(::getpid()))).string();
  return dir;
}

SumoOptions FromState(bool cached) {
  SumoOptions o;
  o.start = SumoOptions::Start::kFromState;
  if (cached) o.cache_dir = CacheDir();
  return o;
}

// Scenario arguments: 0 = default suite's first, 1 = Bologna's first.
Scenario Pick(int which) { return which == 0 ? Handover("default", 0) : Handover("bologna", 0); }
void Label(benchmark::State& state, const Scenario& s) {
  state.SetLabel(s.name + " (handover at " + std::to_string(static_cast<int>(s.t0_s)) + " s)");
}

void BM_OpenByStepping(benchmark::State& state) {
  const Scenario s = Pick(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(gtrs::sim::OpenSumoWorld(s));
  Label(state, s);
}

void BM_OpenFromCachedState(benchmark::State& state) {
  const Scenario s = Pick(static_cast<int>(state.range(0)));
  gtrs::sim::OpenSumoWorld(s, FromState(true));  // fills the entry
  for (auto _ : state) benchmark::DoNotOptimize(gtrs::sim::OpenSumoWorld(s, FromState(true)));
  Label(state, s);
}

void BM_Step(benchmark::State& state) {
  const Scenario s = Pick(static_cast<int>(state.range(0)));
  auto world = gtrs::sim::OpenSumoWorld(s, FromState(true));
  for (auto _ : state) world->Step();
  Label(state, s);
}

// A step and what the harness reads after it for a scene: the snapshot,
// the map around the ego and the route.
void BM_StepObserveMap(benchmark::State& state) {
  const Scenario s = Pick(static_cast<int>(state.range(0)));
  auto world = gtrs::sim::OpenSumoWorld(s, FromState(true));
  for (auto _ : state) {
    world->Step();
    const gtrs::sim::Snapshot snap = world->Observe();
    benchmark::DoNotOptimize(world->MapNear({snap.ego.rear_axle.x, snap.ego.rear_axle.y}, 100.0));
    benchmark::DoNotOptimize(world->EgoRouteRoadblocks());
  }
  Label(state, s);
}

// A child of the running simulator that steps `steps` times (a rollout:
// 40, 4 s; 0: the fork alone).
void BM_ForkedRollout(benchmark::State& state) {
  const Scenario s = Pick(static_cast<int>(state.range(0)));
  const int steps = static_cast<int>(state.range(1));
  auto world = gtrs::sim::OpenSumoWorld(s, FromState(true));
  const fs::path out = fs::path(CacheDir()) / "rollout.txt";
  for (auto _ : state) {
    const gtrs::core::ChildResult r = gtrs::core::RunChild(out, [&] {
      for (int k = 0; k < steps; ++k) world->Step();
      return std::string("done");
    });
    if (!r.ok) state.SkipWithError(r.error.c_str());
  }
  Label(state, s);
}

BENCHMARK(BM_OpenByStepping)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_OpenFromCachedState)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5);
// 10 s after the handover: the ego is still driving in both scenarios.
BENCHMARK(BM_Step)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Iterations(100);
BENCHMARK(BM_StepObserveMap)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Iterations(100);
BENCHMARK(BM_ForkedRollout)
    ->Args({0, 0})
    ->Args({0, 40})
    ->Args({1, 0})
    ->Args({1, 40})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(CacheDir(), ec);
  return 0;
}

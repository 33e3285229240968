// Diffusion-policy generator speed with the shipped generator's sizes
// (planner/gtrs/configs/dp.json: 512 x 128 front view, d = 64, 5 decoder
// layers, 100 DDPM steps), on one thread as the harness plans:
//
//   build/bench/perf/generator_benchmark --benchmark_repetitions=3
//   --benchmark_report_aggregates_only=true
//
// A scene's proposals (argument: how many; 100 by default in the planners),
// and one denoising step for 100 codes with the condition copied per code
// (as training batches frames) against shared by all (as sampling does).

#include <benchmark/benchmark.h>

#include <random>

#include "planner/gtrs/diffusion_policy.h"
#include "planner/gtrs/scorer.h"

namespace {

using namespace gtrs::planner;

DpInput Input() {
  std::mt19937_64 rng(1);
  DpInput in;
  in.front_chw.resize(3 * 512 * 128);
  for (float& x : in.front_chw) x = static_cast<float>((rng() >> 11) * 0x1.0p-53);
  in.status = StatusVector(1, 8.0, 0.0, 0.0, 0.0);
  return in;
}

void BM_Proposals(benchmark::State& state) {
  ConfigureRuntime(1);
  const DiffusionPolicy g(DpConfig{}, {4.0, 0.0, 4.0, 2.0});
  const DpInput in = Input();
  uint64_t seed = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(g.Propose(in, static_cast<int>(state.range(0)), ++seed).poses.data());
  state.SetItemsProcessed(state.iterations());  // scenes
}
BENCHMARK(BM_Proposals)->Arg(100)->Arg(20)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DenoiseStep(benchmark::State& state) {
  ConfigureRuntime(1);
  const DiffusionPolicy g(DpConfig{}, {4.0, 0.0, 4.0, 2.0});
  const DpInput in = Input();
  const std::vector<float> codes(100 * kDpValues, 0.1f);
  const auto batching =
      state.range(0) ? DiffusionPolicy::Batching::kShared : DiffusionPolicy::Batching::kPerCode;
  for (auto _ : state) benchmark::DoNotOptimize(g.PredictNoise(in, codes, 50, batching).data());
}
// 0: the condition copied per code; 1: shared.
BENCHMARK(BM_DenoiseStep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

// GTRS-Dense scorer speed with the shipped model's sizes (default config of
// planner/gtrs/configs/default.json: 512 x 128 view, d = 64, 2 decoder
// layers), on 1 and 2 threads:
//
//   build/bench/perf/scorer_benchmark --benchmark_repetitions=3
//   --benchmark_report_aggregates_only=true
//
// Scene latency (the same candidates every call, as a planner's vocabulary:
// their tokens are computed once) at 1024, 2048 and 8192 candidates (arguments: candidates,
// threads, candidate block; block 0 is full self-attention across the set,
// 1024 the shipped planner's strided blocks), and one training step
// (4 frames, half of 2048 candidates kept; half of 16384 in blocks of 1024),
// reported as frames/s.

#include <benchmark/benchmark.h>

#include <random>

#include "planner/gtrs/scorer.h"
#include "planner/gtrs/training.h"

namespace {

using namespace gtrs::planner;

std::vector<float> Random(size_t n, uint64_t seed, float scale) {
  std::mt19937_64 rng(seed);
  std::vector<float> v(n);
  for (float& x : v) x = scale * static_cast<float>((rng() >> 11) * 0x1.0p-53);
  return v;
}

void BM_ScoreScene(benchmark::State& state) {
  const Scorer s{ScorerConfig{}};
  TrainConfig threads;
  threads.threads = static_cast<int>(state.range(1));
  Scorer for_threads{ScorerConfig{}};
  Trainer set_threads(for_threads, threads);  // sets libtorch's threads
  ScorerInput in;
  in.image_chw = Random(3 * 512 * 128, 1, 1.0f);
  in.candidates = Random(static_cast<size_t>(state.range(0)) * 120, 2, 10.0f);
  const int block = static_cast<int>(state.range(2));
  s.Score(in, block);
  for (auto _ : state) benchmark::DoNotOptimize(s.Score(in, block).logits.data());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ScoreScene)
    ->Args({1024, 2, 0})
    ->Args({2048, 2, 0})
    ->Args({8192, 2, 0})
    ->Args({2048, 2, 1024})
    ->Args({8192, 2, 1024})
    ->Args({16384, 2, 1024})
    ->Args({2048, 1, 0})
    ->Args({8192, 1, 1024})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same scene latency when every call brings another candidate set, so
// that the candidates' tokens (cached across scenes for a fixed vocabulary)
// are computed each time: the cost of a scene before that cache.
void BM_ScoreSceneNewCandidates(benchmark::State& state) {
  const Scorer s{ScorerConfig{}};
  TrainConfig threads;
  threads.threads = static_cast<int>(state.range(1));
  Scorer for_threads{ScorerConfig{}};
  Trainer set_threads(for_threads, threads);
  ScorerInput in[2];
  for (int k = 0; k < 2; ++k) {
    in[k].image_chw = Random(3 * 512 * 128, 1, 1.0f);
    in[k].candidates = Random(static_cast<size_t>(state.range(0)) * 120, 2 + k, 10.0f);
  }
  const int block = static_cast<int>(state.range(2));
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(s.Score(in[k ^= 1], block).logits.data());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ScoreSceneNewCandidates)
    ->Args({8192, 2, 1024})
    ->Args({8192, 1, 1024})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Arguments: vocabulary size (half kept per step), candidate block (0: the
// kept half attends at once). 16384 / 1024 is GTRS's V_XL regime.
void BM_TrainStep(benchmark::State& state) {
  Scorer s{ScorerConfig{}};
  TrainConfig tc;
  tc.threads = 2;
  tc.candidate_block = static_cast<int>(state.range(1));
  Trainer trainer(s, tc);
  const int n = static_cast<int>(state.range(0));
  TrainBatch b;
  b.frames = 4;
  b.candidates = n;
  b.images = Random(4 * 3 * 512 * 128, 3, 1.0f);
  b.status.assign(32, 0.1f);
  b.future = Random(96, 4, 10.0f);
  b.candidate_poses = Random(static_cast<size_t>(n) * 120, 5, 10.0f);
  b.labels = Random(static_cast<size_t>(4) * n * 8, 6, 1.0f);
  for (auto _ : state) trainer.Step(b);
  state.SetItemsProcessed(state.iterations() * 4);  // frames
}
BENCHMARK(BM_TrainStep)
    ->Args({2048, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(5);
BENCHMARK(BM_TrainStep)
    ->Args({16384, 1024})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();

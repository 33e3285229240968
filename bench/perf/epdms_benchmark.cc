// Scoring speed on the shipped example scene: a 3 x 3 grid city, 52 road
// users, the GTRS authors' 8192-trajectory vocabulary as candidates.
//
//   build/bench/perf/epdms_benchmark --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
//
// Reports candidates per second (items_per_second) for the whole scene
// (tracking, every sub-metric, EP against PDM-Closed, human filter, EC) on 1
// and 2 threads, and the split between tracking and the sub-metrics.

#include <benchmark/benchmark.h>

#include <string>

#include "core/scene_io.h"
#include "metrics/epdms.h"
#include "tests/support/dense_map.h"

namespace {

using namespace gtrs;

const std::string kDir = std::string(GTRS_SOURCE_DIR) + "/data/examples/grid_city/";

const core::Scene& Scene() {
  static const core::Scene scene = core::ReadScene(kDir + "scene.json");
  return scene;
}
const core::Scene& Prev() {
  static const core::Scene scene = core::ReadScene(kDir + "prev.json");
  return scene;
}

void BM_ScoreScene(benchmark::State& state) {
  metrics::ScoreOptions options;
  options.threads = static_cast<int>(state.range(0));
  const bool with_ec = state.range(1) != 0;
  const core::Scene& scene = Scene();
  for (auto _ : state) {
    metrics::SceneScores s = metrics::ScoreScene(scene, options, with_ec ? &Prev() : nullptr);
    benchmark::DoNotOptimize(s.candidates.data());
  }
  state.SetItemsProcessed(state.iterations() * scene.candidates.size());
  state.counters["candidates"] = scene.candidates.size();
}
// The example with its map drawn as densely as nuPlan's (200 vertices per
// polygon, tests/support/dense_map.h); `slabs` 0 removes every polygon's
// edge index: the plain loop over all edges, as before the index.
void BM_ScoreDenseScene(benchmark::State& state) {
  metrics::ScoreOptions options;
  options.threads = static_cast<int>(state.range(0));
  const core::Scene scene = testing::DenseMap(Scene(), 200, state.range(1) != 0);
  size_t vertices = 0;
  for (const auto& l : scene.map.lanes) vertices += l.polygon.ring.size();
  for (auto _ : state) {
    metrics::SceneScores s = metrics::ScoreScene(scene, options, nullptr);
    benchmark::DoNotOptimize(s.candidates.data());
  }
  state.SetItemsProcessed(state.iterations() * scene.candidates.size());
  state.counters["lane_vertices"] =
      static_cast<double>(vertices) / static_cast<double>(scene.map.lanes.size());
}
BENCHMARK(BM_ScoreDenseScene)
    ->ArgNames({"threads", "slabs"})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK(BM_ScoreScene)
    ->ArgNames({"threads", "ec"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Where the time goes, on one thread.
void BM_TrackOnly(benchmark::State& state) {
  const core::Scene& scene = Scene();
  metrics::TrajectoryScorer scorer(scene, {});
  const core::CandidateSet& c = scene.candidates;
  metrics::TrackedStates s;
  for (auto _ : state) {
    for (int i = 0; i < c.size(); ++i) {
      scorer.Track(&c.poses[static_cast<size_t>(i) * c.num_poses], c.num_poses, c.interval, &s);
      benchmark::DoNotOptimize(s.x[40]);
    }
  }
  state.SetItemsProcessed(state.iterations() * c.size());
}
BENCHMARK(BM_TrackOnly)->Unit(benchmark::kMillisecond);

void BM_SubMetricsOnly(benchmark::State& state) {
  const core::Scene& scene = Scene();
  // With the area grids, as ScoreScene scores.
  const std::optional<core::Aabb> region = metrics::CandidateRegion(scene);
  metrics::TrajectoryScorer scorer(scene, {}, region ? &*region : nullptr);
  const core::CandidateSet& c = scene.candidates;
  std::vector<metrics::TrackedStates> tracked(c.size());
  for (int i = 0; i < c.size(); ++i)
    scorer.Track(&c.poses[static_cast<size_t>(i) * c.num_poses], c.num_poses, c.interval,
                 &tracked[i]);
  for (auto _ : state) {
    for (const auto& s : tracked) benchmark::DoNotOptimize(scorer.Evaluate(s));
  }
  state.SetItemsProcessed(state.iterations() * c.size());
}
BENCHMARK(BM_SubMetricsOnly)->Unit(benchmark::kMillisecond);

void BM_SceneContext(benchmark::State& state) {
  for (auto _ : state) {
    metrics::SceneContext ctx(Scene(), {});
    benchmark::DoNotOptimize(&ctx);
  }
}
BENCHMARK(BM_SceneContext)->Unit(benchmark::kMicrosecond);

void BM_ReadScene(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(core::ReadScene(kDir + "scene.json"));
}
BENCHMARK(BM_ReadScene)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

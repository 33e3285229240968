// Rendering speed on the shipped example scene (a 3 x 3 grid city, 52 road
// users, 105 lanes within 100 m), on one core (the renderer never uses
// more):
//
//   build/bench/perf/render_benchmark --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
//
// Reports stitched front views per second (items_per_second) at the default
// 512 x 128 and the paper's 2048 x 512, with 2x supersampling (the default)
// and without; the scene mesh alone; the BEV raster; and everything a
// sensor planner gets per scene (front, back, BEV, stage-2 degradations).

#include <benchmark/benchmark.h>

#include <string>

#include "core/scene_io.h"
#include "sim/render/bev.h"
#include "sim/render/renderer.h"
#include "sim/render/scene_mesh.h"
#include "sim/render/sensors.h"

namespace {

using namespace gtrs;

const core::Scene& Scene() {
  static const core::Scene scene =
      core::ReadScene(std::string(GTRS_SOURCE_DIR) + "/data/examples/grid_city/scene.json");
  return scene;
}

void BM_StitchedFront(benchmark::State& state) {
  render::Renderer renderer;
  render::ViewOptions o;
  o.width = static_cast<int>(state.range(0));
  o.height = o.width / 4;
  o.supersample = static_cast<int>(state.range(1));
  renderer.Stitched(Scene(), render::StitchedView::kFront, o);  // context and pipelines
  for (auto _ : state) {
    core::Image im = renderer.Stitched(Scene(), render::StitchedView::kFront, o);
    benchmark::DoNotOptimize(im.rgb.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StitchedFront)
    ->Args({512, 2})
    ->Args({512, 1})
    ->Args({2048, 2})
    ->Args({2048, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_SceneMesh(benchmark::State& state) {
  for (auto _ : state) {
    render::SceneMesh m = render::BuildSceneMesh(Scene(), {});
    benchmark::DoNotOptimize(m.solid.xyz.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SceneMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Bev(benchmark::State& state) {
  for (auto _ : state) {
    core::LabelImage bev = render::RasterizeBev(Scene(), {});
    benchmark::DoNotOptimize(bev.labels.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Bev)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SensorRigStageTwo(benchmark::State& state) {
  render::SensorOptions o;
  o.stage2 = render::ParseDegradeSpec("synthetic");
  render::SensorRig rig(o);
  rig.Render(Scene(), true);
  for (auto _ : state) {
    core::CameraViews v = rig.Render(Scene(), true);
    benchmark::DoNotOptimize(v.front.rgb.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SensorRigStageTwo)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

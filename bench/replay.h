#pragma once

// A recorded run's evaluation rebuilt from its manifest, to see its scenes
// again: the suite (its file, checked against the recorded hash), the
// planner with its recorded arguments, the evaluation options and views.
// Runs are deterministic, so replaying one scenario gives back every scene
// the run scored and the plan driven in it; the replay's scores are checked
// against the recorded rows. For the pictures of `compare --html` and the
// frames of `gtrs-bench video`.

#include <string>
#include <vector>

#include "bench/results/run_folder.h"
#include "core/image.h"
#include "core/scene.h"
#include "sim/evaluation.h"
#include "sim/render/sensors.h"

namespace gtrs::bench {

struct ReplayedScene {
  core::Scene scene;  // as scored: objects at t = 0 and their futures
  core::Trajectory plan;
};

struct Replay {
  std::vector<ReplayedScene> scenes;  // in row order
  render::SensorOptions views;        // the run's view settings
  // The scene of `token`; throws core::InputError when the replay has none.
  const ReplayedScene& Scene(const std::string& token) const;
};

// Throws core::InputError naming `run_name` when the suite file is missing or
// changed, the scenario is not in the run, or the replay scores differently.
Replay ReplayScenario(const results::RunFolder& run, const std::string& run_name,
                      const std::string& scenario, const sim::WorldFactory& factory);

struct DrawnPlan {
  core::Trajectory plan;  // ego frame of the scene
  uint8_t r, g, b;
};
// A scene as the planner saw it (front and back views) and a BEV with the
// route centerline (white) and the plans, 96 m across at 0.3 m a pixel.
struct ScenePictures {
  core::Image views, bev;
};
ScenePictures DrawScene(const core::Scene& scene, const std::vector<DrawnPlan>& plans,
                        const render::SensorOptions& views);

}  // namespace gtrs::bench

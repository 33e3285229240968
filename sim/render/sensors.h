#pragma once

// What a sensor-based planner gets from the harness: the stitched front and
// back views and the BEV raster of a scene, rendered through the (possibly
// perturbed) rig and degraded by the spec for the scene's stage. Stage-2
// scenes are synthetic (NAVSIM renders them with Gaussian splatting), so
// suites degrade them by default; the random draws of a scene are seeded
// by the spec's seed and the scene's token, so every run shows the same.

#include <string>

#include "core/image.h"
#include "core/scene.h"
#include "sim/render/bev.h"
#include "sim/render/degrade.h"
#include "sim/render/renderer.h"

namespace gtrs::render {

struct SensorOptions {
  ViewOptions views;   // size, supersampling, rig perturbation
  BevOptions bev;      // its yaw follows views.perturbation.yaw_deg
  DegradeSpec stage1;  // for original scenes (stage 1, closed loop)
  DegradeSpec stage2;  // for synthetic scenes (stage-2 follow-ups)
  // Applied after either stage's spec with its own seed: a corruption
  // benchmark's setting on top of what the suite shows (bench/corruptions.h).
  DegradeSpec corruption;
  bool back = true;    // render the back view too
};

class SensorRig {
 public:
  explicit SensorRig(SensorOptions options) : options_(std::move(options)) {}
  const SensorOptions& options() const { return options_; }
  // `synthetic`: the scene is a stage-2 follow-up (its stage's spec applies).
  core::CameraViews Render(const core::Scene& scene, bool synthetic);

 private:
  SensorOptions options_;
  Renderer renderer_;
};

}  // namespace gtrs::render

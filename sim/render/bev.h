#pragma once

// A bird's-eye-view semantic raster of the scene at t = 0 around the ego,
// in the rig's frame: the ego's rear axle at the centre, its forward
// direction up, its left to the left. The diffusion generator's auxiliary
// segmentation target, and the right-hand panel of `gtrs-bench render`.

#include <cstdint>
#include <vector>

#include "core/image.h"
#include "core/scene.h"

namespace gtrs::render {

// Later classes paint over earlier ones.
enum BevClass : uint8_t {
  kBevBackground = 0,
  kBevDrivable = 1,  // roadblocks, connectors, intersections, car parks
  kBevCrosswalk = 2,
  kBevMarking = 3,  // painted lane lines (scene_layout.h)
  kBevStatic = 4,
  kBevVehicle = 5,
  kBevPedestrian = 6,
  kBevCyclist = 7,
  kBevEgo = 8,
  kBevNumClasses = 9,
};

struct BevOptions {
  int size_px = 128;          // square raster
  double resolution_m = 0.5;  // metres per pixel: 128 px x 0.5 m = 64 m across
  double yaw_deg = 0.0;       // the rig's yaw perturbation: the raster turns with the views
};

core::LabelImage RasterizeBev(const core::Scene& scene, const BevOptions& options);
// A picture of the raster, one colour per class.
core::Image ColorizeBev(const core::LabelImage& bev);

// Draws global-frame polylines over a colourised raster of `scene` made with
// `options`, each in its RGB colour: for diagnostics (the route centerline
// and the plans of `gtrs-bench render --scene-file`).
struct BevPath {
  std::vector<core::Vec2> points;
  uint8_t r = 255, g = 255, b = 255;
};
void DrawBevPaths(const core::Scene& scene, const BevOptions& options,
                  const std::vector<BevPath>& paths, core::Image* colour_bev);

}  // namespace gtrs::render

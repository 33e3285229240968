#include "sim/render/sensors.h"

#include "sim/render/scene_layout.h"

namespace gtrs::render {

core::CameraViews SensorRig::Render(const core::Scene& scene, bool synthetic) {
  core::CameraViews out;
  if (options_.back) {
    auto [front, back] = renderer_.FrontAndBack(scene, options_.views);
    out.front = std::move(front);
    out.back = std::move(back);
  } else {
    out.front = renderer_.Stitched(scene, StitchedView::kFront, options_.views);
  }
  const DegradeSpec& spec = synthetic ? options_.stage2 : options_.stage1;
  if (!spec.empty()) {
    const uint64_t stream = HashString(scene.token);
    ApplyDegradations(out.front, spec, stream);
    if (!out.back.empty()) ApplyDegradations(out.back, spec, Mix64(stream));
  }
  if (!options_.corruption.empty()) {
    const uint64_t stream = HashString(scene.token);
    ApplyDegradations(out.front, options_.corruption, stream);
    if (!out.back.empty()) ApplyDegradations(out.back, options_.corruption, Mix64(stream));
  }
  BevOptions bev = options_.bev;
  bev.yaw_deg = options_.views.perturbation.yaw_deg;
  out.bev = RasterizeBev(scene, bev);
  out.rotation_deg = options_.views.perturbation.yaw_deg;
  return out;
}

}  // namespace gtrs::render

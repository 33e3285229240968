#pragma once

// Off-screen camera views of a scene, rendered with OSMesa (software
// OpenGL: no display, no GPU). GTRS's stitched inputs are rendered directly
// at the requested size: each camera gets an off-axis frustum that covers
// exactly GTRS's crop of its 1920 x 1080 image (sides [28:-28, 416:-416],
// centre [28:-28]), so the three viewports side by side equal "crop,
// concatenate, resize" without rendering the full images.
//
// Rendering runs on the calling thread (llvmpipe with LP_NUM_THREADS=0),
// so it is deterministic, fork-safe, and uses one core; the harness
// parallelises with processes. A Renderer is not thread-safe.

#include <memory>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/scene.h"
#include "sim/render/camera_rig.h"
#include "sim/render/scene_mesh.h"

namespace gtrs::render {

enum class StitchedView {
  kFront,  // CAM_L0 | CAM_F0 | CAM_R0
  kBack,   // CAM_R2 | CAM_B0 | CAM_L2: a continuous panorama looking back
};

struct ViewOptions {
  int width = 512, height = 128;  // the stitched image (GTRS's is 4:1; the paper's 2048 x 512)
  int supersample = 2;            // rendered at this factor and area-averaged down (anti-aliasing)
  RigPerturbation perturbation;
  MeshOptions mesh;
};

class Renderer {
 public:
  explicit Renderer(std::vector<Camera> rig = NavsimRig());
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const std::vector<Camera>& rig() const { return rig_; }

  // GTRS's stitched view.
  core::Image Stitched(const core::Scene& scene, StitchedView view, const ViewOptions& options);
  // Both stitched views from one scene mesh (front, back).
  std::pair<core::Image, core::Image> FrontAndBack(const core::Scene& scene,
                                                   const ViewOptions& options);
  // One camera's full, uncropped image at width x height of options.
  core::Image SingleCamera(const core::Scene& scene, const std::string& camera,
                           const ViewOptions& options);

 private:
  struct Viewport {
    const Camera* camera;
    double crop_x0, crop_x1, crop_y0, crop_y1;  // pixels of the camera's full image
    int x, width;                               // in the output, before supersampling
  };
  core::Image Draw(const SceneMesh& mesh, const core::Scene& scene,
                   const std::vector<Viewport>& viewports, const ViewOptions& options);
  std::vector<Viewport> StitchedViewports(StitchedView view, int width) const;

  std::vector<Camera> rig_;
  struct Gl;
  std::unique_ptr<Gl> gl_;
};

}  // namespace gtrs::render

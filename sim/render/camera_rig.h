#pragma once

// The pseudo-camera rig: pinhole cameras fixed to the ego, modelled on
// NAVSIM's (OpenScene / nuPlan) eight 1920 x 1080 cameras, and the rig
// perturbations of the robustness study (rotate the whole rig about the
// ego's vertical axis, tilt it, shift it).
//
// Frames: the ego frame has its origin on the ground below the rear axle, x
// forward, y left, z up. A camera looks along its forward axis; yaw is
// counter-clockwise from the ego's x axis (left positive), pitch positive
// looks up, roll positive lifts the camera's left side.

#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/scene.h"

namespace gtrs::render {

struct Camera {
  std::string name;                               // OpenScene's channel name, e.g. "CAM_F0"
  int width = 1920, height = 1080;                // the full sensor image, pixels
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // pinhole intrinsics, pixels
  double x = 0.0, y = 0.0, z = 0.0;               // position in the ego frame, m
  double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;
};

// NAVSIM's rig: CAM_F0 front, CAM_L0 / CAM_R0 front-left / front-right,
// CAM_L1 / CAM_R1 the sides, CAM_L2 / CAM_R2 back-left / back-right, CAM_B0
// back. The numbers are approximations of the OpenScene calibration (all
// cameras fx = fy ~ 1545 px, principal point ~ (960, 560), ~64 deg
// horizontal field of view; mounted ~1.5-1.6 m high; yaws 0, +-55, +-90,
// +-125 and 180 deg), close enough that the views cover what NAVSIM's do.
std::vector<Camera> NavsimRig();

// A camera by name; throws core::InputError naming the rig's cameras.
const Camera& FindCamera(const std::vector<Camera>& rig, const std::string& name);

// A rigid perturbation of the whole rig, applied about the ego origin:
// first roll (about x), pitch (about y), yaw (about z), then the shift.
struct RigPerturbation {
  double yaw_deg = 0.0;    // positive: the rig turns left, the world moves right in the views
  double pitch_deg = 0.0;  // positive: the rig looks up
  double roll_deg = 0.0;   // positive: the rig's left side goes up
  double dx = 0.0, dy = 0.0, dz = 0.0;  // m, ego frame
  bool identity() const {
    return yaw_deg == 0.0 && pitch_deg == 0.0 && roll_deg == 0.0 && dx == 0.0 && dy == 0.0 &&
           dz == 0.0;
  }
};

// A camera's pose in 3-D: position and the unit axes forward, left, up.
struct CameraPose {
  double position[3];
  double forward[3], left[3], up[3];
};

// The camera's pose in the ego frame after the rig perturbation.
CameraPose CameraPoseInEgo(const Camera& camera, const RigPerturbation& perturbation);
// The same pose in the world (ground at z = 0), for an ego at `rear_axle`,
// relative to `origin` (the renderer works near the ego for float precision).
CameraPose CameraPoseInWorld(const CameraPose& in_ego, const core::Pose2& rear_axle,
                             core::Vec2 origin);

// Where a world point (relative to `origin`) lands in a camera's full
// image: pixel (u right, v down); false if it is behind the camera.
bool ProjectToPixel(const Camera& camera, const CameraPose& pose, const double point[3], double* u,
                    double* v);

}  // namespace gtrs::render

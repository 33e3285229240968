#include "sim/render/camera_rig.h"

#include <cmath>

#include "core/error.h"

namespace gtrs::render {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

void Rotate(const double r[3][3], const double in[3], double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = r[i][0] * in[0] + r[i][1] * in[1] + r[i][2] * in[2];
}

// R = Rz(yaw) * Ry(-pitch) * Rx(roll): pitch positive lifts the x axis.
void RotationMatrix(double yaw_deg, double pitch_deg, double roll_deg, double r[3][3]) {
  const double cy = std::cos(yaw_deg * kDegToRad), sy = std::sin(yaw_deg * kDegToRad);
  const double cp = std::cos(pitch_deg * kDegToRad), sp = std::sin(pitch_deg * kDegToRad);
  const double cr = std::cos(roll_deg * kDegToRad), sr = std::sin(roll_deg * kDegToRad);
  // Ry(-pitch) maps x to (cp, 0, sp), z to (-sp, 0, cp).
  const double rz[3][3] = {{cy, -sy, 0}, {sy, cy, 0}, {0, 0, 1}};
  const double ry[3][3] = {{cp, 0, -sp}, {0, 1, 0}, {sp, 0, cp}};
  const double rx[3][3] = {{1, 0, 0}, {0, cr, -sr}, {0, sr, cr}};
  double ryx[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      ryx[i][j] = ry[i][0] * rx[0][j] + ry[i][1] * rx[1][j] + ry[i][2] * rx[2][j];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r[i][j] = rz[i][0] * ryx[0][j] + rz[i][1] * ryx[1][j] + rz[i][2] * ryx[2][j];
}

Camera MakeCamera(const char* name, double x, double y, double z, double yaw_deg) {
  Camera c;
  c.name = name;
  c.fx = c.fy = 1545.0;
  c.cx = 960.0;
  c.cy = 560.0;
  c.x = x;
  c.y = y;
  c.z = z;
  c.yaw_deg = yaw_deg;
  return c;
}

}  // namespace

std::vector<Camera> NavsimRig() {
  return {MakeCamera("CAM_F0", 1.70, 0.00, 1.55, 0.0),
          MakeCamera("CAM_L0", 1.55, 0.45, 1.55, 55.0),
          MakeCamera("CAM_R0", 1.55, -0.45, 1.55, -55.0),
          MakeCamera("CAM_L1", 1.10, 0.90, 1.55, 90.0),
          MakeCamera("CAM_R1", 1.10, -0.90, 1.55, -90.0),
          MakeCamera("CAM_L2", 0.30, 0.85, 1.55, 125.0),
          MakeCamera("CAM_R2", 0.30, -0.85, 1.55, -125.0),
          MakeCamera("CAM_B0", -0.90, 0.00, 1.60, 180.0)};
}

const Camera& FindCamera(const std::vector<Camera>& rig, const std::string& name) {
  std::string names;
  for (const Camera& c : rig) {
    if (c.name == name) return c;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  throw core::InputError("camera rig", "no camera \"" + name + "\" (the rig has " + names + ")");
}

CameraPose CameraPoseInEgo(const Camera& camera, const RigPerturbation& p) {
  double own[3][3], rig[3][3];
  RotationMatrix(camera.yaw_deg, camera.pitch_deg, camera.roll_deg, own);
  RotationMatrix(p.yaw_deg, p.pitch_deg, p.roll_deg, rig);
  CameraPose pose;
  const double position[3] = {camera.x, camera.y, camera.z};
  Rotate(rig, position, pose.position);
  pose.position[0] += p.dx;
  pose.position[1] += p.dy;
  pose.position[2] += p.dz;
  const double axes[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double* out[3] = {pose.forward, pose.left, pose.up};
  for (int k = 0; k < 3; ++k) {
    double in_camera_mount[3];
    Rotate(own, axes[k], in_camera_mount);
    Rotate(rig, in_camera_mount, out[k]);
  }
  return pose;
}

CameraPose CameraPoseInWorld(const CameraPose& in_ego, const core::Pose2& rear_axle,
                             core::Vec2 origin) {
  const double c = std::cos(rear_axle.heading), s = std::sin(rear_axle.heading);
  auto turn = [&](const double in[3], double out[3]) {
    out[0] = c * in[0] - s * in[1];
    out[1] = s * in[0] + c * in[1];
    out[2] = in[2];
  };
  CameraPose w;
  turn(in_ego.position, w.position);
  w.position[0] += rear_axle.x - origin.x;
  w.position[1] += rear_axle.y - origin.y;
  turn(in_ego.forward, w.forward);
  turn(in_ego.left, w.left);
  turn(in_ego.up, w.up);
  return w;
}

bool ProjectToPixel(const Camera& camera, const CameraPose& pose, const double point[3], double* u,
                    double* v) {
  const double d[3] = {point[0] - pose.position[0], point[1] - pose.position[1],
                       point[2] - pose.position[2]};
  const double depth = d[0] * pose.forward[0] + d[1] * pose.forward[1] + d[2] * pose.forward[2];
  if (depth <= 1e-6) return false;
  const double left = d[0] * pose.left[0] + d[1] * pose.left[1] + d[2] * pose.left[2];
  const double up = d[0] * pose.up[0] + d[1] * pose.up[1] + d[2] * pose.up[2];
  *u = camera.cx - camera.fx * left / depth;
  *v = camera.cy - camera.fy * up / depth;
  return true;
}

}  // namespace gtrs::render

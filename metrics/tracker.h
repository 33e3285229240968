#pragma once

// NAVSIM's PDM simulator for one trajectory: the 41 reference states are
// tracked by the batch LQR controller driving a kinematic bicycle model at
// 0.1 s (navsim pdm_planner/simulation/{batch_lqr,batch_lqr_utils,
// batch_kinematic_bicycle,pdm_simulator}.py). Metrics use the tracked states.

#include <array>

#include "core/geometry.h"
#include "core/scene.h"

namespace gtrs::metrics {

inline constexpr int kNumStates = core::kHorizonSteps + 1;  // 41
inline constexpr double kDt = core::kSceneDt;

// Reference poses on the 0.1 s grid, global frame, rear axle; index 0 is now.
using ReferenceStates = std::array<core::Pose2, kNumStates>;

// Simulated ego states, rear axle, global frame (structure of arrays).
struct TrackedStates {
  std::array<double, kNumStates> x, y, heading;
  std::array<double, kNumStates> vx, vy;  // ego frame
  std::array<double, kNumStates> ax, ay;  // ego frame
  std::array<double, kNumStates> steering, steering_rate;
  std::array<double, kNumStates> yaw_rate, yaw_acc;
  // cos and sin of heading as the tracker computed them, when trig_valid:
  // every sub-metric box needs them, and computing them a second time was
  // a tenth of scoring. States built by hand leave trig_valid false.
  std::array<double, kNumStates> cos_heading, sin_heading;
  bool trig_valid = false;
};

struct TrackerParams {
  double q_longitudinal = 10.0;
  double r_longitudinal = 1.0;
  std::array<double, 3> q_lateral = {1.0, 10.0, 0.0};  // lateral error, heading error, steering
  double r_lateral = 1.0;
  int tracking_horizon = 10;
  double jerk_penalty = 1e-4;
  double curvature_rate_penalty = 1e-2;
  // Below this peak fitted speed the curvature fit is solved over NAVSIM's
  // own variables (k_0, dk) instead of the O(M) curvature form (see Track).
  double ill_conditioned_speed_mps = 0.05;
  double stopping_gain = 0.5;
  double stopping_velocity_mps = 0.2;
  // Bicycle model.
  double wheel_base_m = 3.089;  // the LQR always uses the Pacifica's; the bicycle the ego's
  double max_steering_rad = 1.0471975511965976;  // pi / 3
  double accel_time_constant_s = 0.2;
  double steering_time_constant_s = 0.05;
  // NAVSIM's metric cache starts every tracked plan with the wheels straight
  // (scoring). A vehicle that is driven, as in closed loop, starts from the
  // steering angle it has (ego.steering_angle), as nuPlan's ego state does.
  bool start_from_ego_steering = false;
};

// Puts a trajectory (ego frame, t = interval ... 4.0 s) in the global frame,
// prepends the current pose, and interpolates to the 0.1 s grid: linear in
// x, y, shortest arc in heading (NAVSIM's InterpolatedTrajectory).
ReferenceStates InterpolateTrajectory(const core::Pose2& ego_pose, const core::Pose2* poses,
                                      int num_poses, double interval);

// The tracker's fitted profiles depend only on the parameters; build once,
// then call Track from any number of threads.
class Tracker {
 public:
  explicit Tracker(const TrackerParams& params = {});

  // Simulates the ego from its current state (steering, yaw rate and yaw
  // acceleration start at 0, as NAVSIM's metric cache has them, unless
  // start_from_ego_steering).
  void Track(const core::EgoState& ego, const ReferenceStates& reference, TrackedStates* out) const;

 private:
  TrackerParams p_;
  // pinv(A^T A + jerk_penalty R^T R) of the velocity fit; A^T A does not
  // depend on the headings (cos^2 + sin^2 = 1), so it is a constant.
  std::array<std::array<double, core::kHorizonSteps>, core::kHorizonSteps> velocity_fit_inverse_;
};

}  // namespace gtrs::metrics

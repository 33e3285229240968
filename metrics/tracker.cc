#include "metrics/tracker.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace gtrs::metrics {

using core::NormalizeAngle;
using core::Pose2;

namespace {
constexpr int kM = core::kHorizonSteps;  // displacements between the 41 states

// atan2(sin a, cos a) without the trigonometry where it is the identity
// (|a| <= pi, the usual case); equal up to the last bit.
inline double WrapAngle(double a) {
  if (a >= -std::numbers::pi && a <= std::numbers::pi) return a;
  return NormalizeAngle(a);
}
}  // namespace

ReferenceStates InterpolateTrajectory(const Pose2& ego_pose, const Pose2* poses, int num_poses,
                                      double interval) {
  // Knots: the current pose, then the planned poses in the global frame.
  thread_local std::vector<Pose2> knots;
  knots.resize(static_cast<size_t>(num_poses) + 1);
  knots[0] = ego_pose;
  const double c = std::cos(ego_pose.heading), s = std::sin(ego_pose.heading);
  for (int k = 0; k < num_poses; ++k) {
    const Pose2& l = poses[k];
    knots[k + 1] = {ego_pose.x + c * l.x - s * l.y, ego_pose.y + s * l.x + c * l.y,
                    ego_pose.heading + l.heading};
  }
  ReferenceStates out;
  const double ratio = interval / kDt;
  if (ratio >= 1.0 - 1e-9) {
    // Coarser than the grid (e.g. 0.5 s): m grid steps per knot interval.
    const int m = static_cast<int>(std::lround(ratio));
    for (int i = 0; i < kNumStates; ++i) {
      const int k = std::min(i / m, num_poses);
      const int r = i - k * m;
      if (r == 0) {
        out[i] = knots[k];
        continue;
      }
      const double f = static_cast<double>(r) / m;
      const Pose2& a = knots[k];
      const Pose2& b = knots[k + 1];
      out[i] = {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y),
                a.heading + f * NormalizeAngle(b.heading - a.heading)};
    }
  } else {
    // Finer than the grid: every grid step is a knot.
    const int m = static_cast<int>(std::lround(kDt / interval));
    for (int i = 0; i < kNumStates; ++i) out[i] = knots[static_cast<size_t>(i) * m];
  }
  return out;
}

Tracker::Tracker(const TrackerParams& params) : p_(params) {
  // Velocity fit (batch_lqr_utils._fit_initial_velocity_and_acceleration_profile):
  // unknowns [v0, a_0 ... a_{M-2}]; displacement i is explained by the row
  // a_i = [dt, dt^2 (columns 1..i), 0 ...] along the heading.
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(kM, kM);
  for (int i = 0; i < kM; ++i) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(kM);
    a(0) = kDt;
    for (int j = 1; j <= i; ++j) a(j) = kDt * kDt;
    ata += a * a.transpose();
  }
  // The "jerk" regulariser as NAVSIM builds it (NAVSIM oddity, reproduced;
  // docs/epdms.md section 1): its _make_banded_difference_matrix writes the
  // +1 superdiagonal and then overwrites it with the -1 diagonal, so only
  // the last row keeps its +1. The penalty is a ridge on a_0 ... a_{M-4}
  // plus (a_{M-2} - a_{M-3})^2, not a sum of squared jerks.
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(kM - 2, kM);
  for (int k = 0; k < kM - 2; ++k) r(k, k + 1) = -1.0;
  r(kM - 3, kM - 1) = 1.0;
  const Eigen::MatrixXd normal = ata + p_.jerk_penalty * r.transpose() * r;
  // numpy.linalg.pinv: SVD with rcond 1e-15.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(normal, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  Eigen::VectorXd inv_sv = Eigen::VectorXd::Zero(kM);
  for (int i = 0; i < kM; ++i)
    if (sv(i) > 1e-15 * sv(0)) inv_sv(i) = 1.0 / sv(i);
  const Eigen::MatrixXd pinv = svd.matrixV() * inv_sv.asDiagonal() * svd.matrixU().transpose();
  for (int i = 0; i < kM; ++i)
    for (int j = 0; j < kM; ++j) velocity_fit_inverse_[i][j] = pinv(i, j);
}

void Tracker::Track(const core::EgoState& ego, const ReferenceStates& ref,
                    TrackedStates* out) const {
  TrackedStates& s = *out;
  s.trig_valid = false;  // until the last state's are in
  const double dt = kDt;
  const int horizon = p_.tracking_horizon;

  // --- Profiles fitted to the reference poses (once per trajectory). ---
  std::array<double, kM> heading_disp, proj, ref_cos, ref_sin;
  for (int i = 0; i < kM; ++i) {
    ref_cos[i] = std::cos(ref[i].heading);
    ref_sin[i] = std::sin(ref[i].heading);
    const double dx = ref[i + 1].x - ref[i].x, dy = ref[i + 1].y - ref[i].y;
    proj[i] = ref_cos[i] * dx + ref_sin[i] * dy;
    heading_disp[i] = WrapAngle(ref[i + 1].heading - ref[i].heading);
  }
  // b = A^T y, with suffix sums of the projected displacements.
  std::array<double, kM> b;
  double suffix = 0.0;
  for (int j = kM - 1; j >= 1; --j) {
    suffix += proj[j];
    b[j] = dt * dt * suffix;
  }
  b[0] = dt * (suffix + proj[0]);
  std::array<double, kM> sol;
  for (int i = 0; i < kM; ++i) {
    double acc = 0.0;
    for (int j = 0; j < kM; ++j) acc += velocity_fit_inverse_[i][j] * b[j];
    sol[i] = acc;
  }
  std::array<double, kM> velocity;  // reference speed at states 0 ... M-1
  velocity[0] = sol[0];
  double cum = 0.0;
  for (int k = 1; k < kM; ++k) {
    cum += sol[k] * dt;
    velocity[k] = sol[0] + cum;
  }
  // Curvature fit (_fit_initial_curvature_and_curvature_rate_profile). In
  // curvature terms the least-squares problem is tridiagonal:
  //   min sum_i (v_i dt k_i - dh_i)^2 + (penalty / dt^2) sum_i (k_{i+1} - k_i)^2 + 1e-10 k_0^2,
  // the same minimiser as NAVSIM's pinv solve (positive definite), in O(M).
  std::array<double, kM> curvature;
  double max_speed = 0.0;
  for (int i = 0; i < kM; ++i) max_speed = std::max(max_speed, std::abs(velocity[i]));
  if (max_speed < p_.ill_conditioned_speed_mps) {
    // Near standstill the fit is ill-conditioned (condition ~5e7, k_0 held
    // by the 1e-10 penalty alone): solve NAVSIM's own normal equations
    // (A^T A + Q) x = A^T y over x = [k_0, dk_0 ...], whose rounding follows
    // NAVSIM's pinv there; the curvature form drifts by up to 2.4e-6 in EP.
    // Q is positive definite, so Cholesky applies.
    // A(i, 0) = v_i dt and A(i, j) = v_i dt^2 for 1 <= j <= i, so A^T A and
    // A^T y are suffix sums of v_i^2 and v_i y_i (O(M^2) instead of O(M^3)).
    std::array<double, kM + 1> sv2{}, svy{};
    for (int i = kM - 1; i >= 0; --i) {
      sv2[i] = sv2[i + 1] + velocity[i] * velocity[i];
      svy[i] = svy[i + 1] + velocity[i] * heading_disp[i];
    }
    const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt2 * dt2;
    Eigen::Matrix<double, kM, kM> normal;
    Eigen::Matrix<double, kM, 1> rhs;
    normal(0, 0) = dt2 * sv2[0] + 1e-10;
    rhs(0) = dt * svy[0];
    for (int j = 1; j < kM; ++j) {
      normal(0, j) = normal(j, 0) = dt3 * sv2[j];
      for (int k = j; k < kM; ++k) normal(j, k) = normal(k, j) = dt4 * sv2[k];
      normal(j, j) += p_.curvature_rate_penalty;
      rhs(j) = dt2 * svy[j];
    }
    const Eigen::Matrix<double, kM, 1> x = normal.llt().solve(rhs);
    curvature[0] = x(0);
    double cum_k = 0.0;
    for (int i = 1; i < kM; ++i) {
      cum_k += x(i) * dt;
      curvature[i] = x(0) + cum_k;
    }
  } else {
    const double c = p_.curvature_rate_penalty / (dt * dt);
    std::array<double, kM> diag, rhs, upper;
    for (int i = 0; i < kM; ++i) {
      const double w = velocity[i] * dt;
      diag[i] = w * w + c * ((i > 0) + (i < kM - 1)) + (i == 0 ? 1e-10 : 0.0);
      rhs[i] = w * heading_disp[i];
    }
    // Thomas algorithm, off-diagonals all -c.
    upper[0] = -c / diag[0];
    rhs[0] /= diag[0];
    for (int i = 1; i < kM; ++i) {
      const double m = diag[i] + c * upper[i - 1];
      upper[i] = -c / m;
      rhs[i] = (rhs[i] + c * rhs[i - 1]) / m;
    }
    curvature[kM - 1] = rhs[kM - 1];
    for (int i = kM - 2; i >= 0; --i) curvature[i] = rhs[i] - upper[i] * curvature[i + 1];
  }

  // --- Initial state, as NAVSIM's metric cache builds the ego. ---
  s.x[0] = ego.pose.x;
  s.y[0] = ego.pose.y;
  s.heading[0] = ego.pose.heading;
  s.vx[0] = ego.vx;
  s.vy[0] = ego.vy;
  s.ax[0] = ego.ax;
  s.ay[0] = ego.ay;
  s.steering[0] = p_.start_from_ego_steering
                      ? std::clamp(ego.steering_angle, -p_.max_steering_rad, p_.max_steering_rad)
                      : 0.0;
  s.steering_rate[0] = 0.0;
  s.yaw_rate[0] = 0.0;
  s.yaw_acc[0] = 0.0;

  // The LQR's model uses the Pacifica's wheel base (NAVSIM's BatchLQRTracker
  // default), the bicycle the ego's own (PDMSimulator sets it from the
  // initial ego state).
  const double wb = p_.wheel_base_m;
  const double bicycle_wb = ego.vehicle.wheel_base;
  double tan_steer = std::tan(s.steering[0]);  // tan(s.steering[k]), carried from the previous step
  if (p_.start_from_ego_steering) s.yaw_rate[0] = s.vx[0] * tan_steer / bicycle_wb;
  const double q_lat0 = p_.q_lateral[0], q_lat1 = p_.q_lateral[1], q_lat2 = p_.q_lateral[2];
  for (int k = 0; k < kM; ++k) {
    // --- LQR controller (batch_lqr.py::track_trajectory) at iteration k. ---
    const double v = s.vx[k];
    const int ref_idx = std::min(k + horizon, kM - 1);
    const double v_ref = velocity[ref_idx];
    double accel_cmd, steer_rate_cmd;
    if (v_ref <= p_.stopping_velocity_mps && v <= p_.stopping_velocity_mps) {
      accel_cmd = -p_.stopping_gain * (v - v_ref);
      steer_rate_cmd = 0.0;
    } else {
      const double bl = horizon * dt;
      const double inverse = -1.0 / (bl * p_.q_longitudinal * bl + p_.r_longitudinal);
      accel_cmd = inverse * bl * p_.q_longitudinal * (v - v_ref);

      const double hr = ref[k].heading;
      const double ex = s.x[k] - ref[k].x, ey = s.y[k] - ref[k].y;
      // State [lateral error, heading error, steering] rolled forward over
      // the horizon with zero input (z = A x0 + g) and the input response B.
      double z0 = -ex * ref_sin[k] + ey * ref_cos[k];
      double z1 = WrapAngle(s.heading[k] - hr);
      double z2 = s.steering[k];
      double b0 = 0.0, b1 = 0.0, b2 = 0.0;
      double cum_dv = 0.0;  // cumsum of accel * dt, as _generate_profile_from_initial_condition...
      for (int j = 0; j < horizon; ++j) {
        if (j > 0) cum_dv += accel_cmd * dt;
        const double vj = v + cum_dv;
        const int ci = k + j < ref_idx ? k + j : ref_idx;
        const double kappa = curvature[ci];
        const double m01 = vj * dt, m12 = vj * dt / wb;
        z0 = z0 + m01 * z1;
        z1 = z1 + m12 * z2 - vj * kappa * dt;
        b0 = b0 + m01 * b1;
        b1 = b1 + m12 * b2;
        b2 = b2 + dt;
      }
      z1 = WrapAngle(z1);
      z2 = WrapAngle(z2);
      const double btq0 = b0 * q_lat0, btq1 = b1 * q_lat1, btq2 = b2 * q_lat2;
      const double inv = -1.0 / (btq0 * b0 + btq1 * b1 + btq2 * b2 + p_.r_lateral);
      steer_rate_cmd = inv * (btq0 * z0 + btq1 * z1 + btq2 * z2);
    }

    // --- Kinematic bicycle (batch_kinematic_bicycle.py::propagate_state). ---
    const double accel = s.ax[k], steer = s.steering[k];
    const double ideal_steer = dt * steer_rate_cmd + steer;
    const double upd_accel = dt / (dt + p_.accel_time_constant_s) * (accel_cmd - accel) + accel;
    const double upd_steer =
        dt / (dt + p_.steering_time_constant_s) * (ideal_steer - steer) + steer;
    const double upd_steer_rate = (upd_steer - steer) / dt;
    const double h = s.heading[k];
    s.cos_heading[k] = std::cos(h);
    s.sin_heading[k] = std::sin(h);
    s.x[k + 1] = s.x[k] + v * s.cos_heading[k] * dt;
    s.y[k + 1] = s.y[k] + v * s.sin_heading[k] * dt;
    s.heading[k + 1] = core::PrincipalValue(h + v * tan_steer / bicycle_wb * dt);
    s.vx[k + 1] = v + upd_accel * dt;
    s.vy[k + 1] = 0.0;
    s.steering[k + 1] =
        std::clamp(steer + upd_steer_rate * dt, -p_.max_steering_rad, p_.max_steering_rad);
    tan_steer = std::tan(s.steering[k + 1]);
    s.yaw_rate[k + 1] = s.vx[k + 1] * tan_steer / bicycle_wb;
    s.ax[k + 1] = upd_accel;
    s.ay[k + 1] = 0.0;
    s.yaw_acc[k + 1] = (s.yaw_rate[k + 1] - s.yaw_rate[k]) / dt;
    s.steering_rate[k + 1] = upd_steer_rate;
  }
  s.cos_heading[kM] = std::cos(s.heading[kM]);
  s.sin_heading[kM] = std::sin(s.heading[kM]);
  s.trig_valid = true;
}

}  // namespace gtrs::metrics

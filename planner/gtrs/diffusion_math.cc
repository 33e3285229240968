#include "planner/gtrs/diffusion_math.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/error.h"

namespace gtrs::planner {

namespace {

double AlphaBar(double u) {
  const double c = std::cos((u + 0.008) / 1.008 * std::numbers::pi / 2.0);
  return c * c;
}

double AlphaBarBefore(const DdpmSchedule& s, int t) { return t > 0 ? s.alpha_bars[t - 1] : 1.0; }

void CheckFuture(const std::vector<core::Pose2>& future, const char* what) {
  core::Require(future.size() == static_cast<size_t>(kDpPoses), what,
                "a future has " + std::to_string(future.size()) + " poses, the generator takes " +
                    std::to_string(kDpPoses));
}

}  // namespace

DdpmSchedule DdpmSchedule::SquaredCosine(int steps) {
  core::Require(steps >= 1, "ddpm schedule", "needs at least one step");
  DdpmSchedule s;
  double bar = 1.0;
  for (int t = 0; t < steps; ++t) {
    const double beta = std::min(1.0 - AlphaBar(static_cast<double>(t + 1) / steps) /
                                           AlphaBar(static_cast<double>(t) / steps),
                                 0.999);
    bar *= 1.0 - beta;
    s.betas.push_back(beta);
    s.alphas.push_back(1.0 - beta);
    s.alpha_bars.push_back(bar);
  }
  return s;
}

double DdpmSchedule::PosteriorVariance(int t) const {
  const double v = betas[t] * (1.0 - AlphaBarBefore(*this, t)) / (1.0 - alpha_bars[t]);
  return std::max(v, 1e-20);
}

double DdpmSchedule::Noise(double x0, double eps, int t) const {
  return std::sqrt(alpha_bars[t]) * x0 + std::sqrt(1.0 - alpha_bars[t]) * eps;
}

DdpmSchedule::ReverseStep DdpmSchedule::Reverse(int t) const {
  const double before = AlphaBarBefore(*this, t), after = alpha_bars[t];
  return {std::sqrt(1.0 - after), std::sqrt(after), std::sqrt(before) * betas[t] / (1.0 - after),
          std::sqrt(alphas[t]) * (1.0 - before) / (1.0 - after)};
}

double DdpmSchedule::PredictSample(double xt, double eps, int t) const {
  const ReverseStep r = Reverse(t);
  return (xt - r.eps_scale * eps) / r.x0_scale;
}

double DdpmSchedule::PosteriorMean(double xt, double eps, int t) const {
  const ReverseStep r = Reverse(t);
  return r.from_x0 * std::clamp(PredictSample(xt, eps, t), -1.0, 1.0) + r.from_xt * xt;
}

DpNormalization FitNormalization(const std::vector<std::vector<core::Pose2>>& futures) {
  core::Require(!futures.empty(), "generator normalisation", "no training futures to fit on");
  double sx = 0.0, sy = 0.0;
  size_t n = 0;
  for (const auto& f : futures) {
    CheckFuture(f, "generator normalisation");
    core::Pose2 prev{0.0, 0.0, 0.0};
    for (const core::Pose2& p : f) {
      sx += p.x - prev.x, sy += p.y - prev.y, ++n;
      prev = p;
    }
  }
  DpNormalization out;
  out.center_dx = sx / n, out.center_dy = sy / n;
  double mx = 0.0, my = 0.0;
  for (const auto& f : futures) {
    core::Pose2 prev{0.0, 0.0, 0.0};
    for (const core::Pose2& p : f) {
      mx = std::max(mx, std::abs(p.x - prev.x - out.center_dx));
      my = std::max(my, std::abs(p.y - prev.y - out.center_dy));
      prev = p;
    }
  }
  // A constant component (all futures alike) keeps a unit scale.
  out.scale_dx = mx > 1e-9 ? mx : 1.0;
  out.scale_dy = my > 1e-9 ? my : 1.0;
  return out;
}

DpCode EncodeFuture(const std::vector<core::Pose2>& future, const DpNormalization& n) {
  CheckFuture(future, "generator code");
  DpCode code{};
  core::Pose2 prev{0.0, 0.0, 0.0};
  for (int k = 0; k < kDpPoses; ++k) {
    const core::Pose2& p = future[k];
    code[4 * k] = static_cast<float>((p.x - prev.x - n.center_dx) / n.scale_dx);
    code[4 * k + 1] = static_cast<float>((p.y - prev.y - n.center_dy) / n.scale_dy);
    code[4 * k + 2] = static_cast<float>(std::sin(p.heading));
    code[4 * k + 3] = static_cast<float>(std::cos(p.heading));
    prev = p;
  }
  return code;
}

std::vector<core::Pose2> DecodeFuture(const float* code, const DpNormalization& n) {
  std::vector<core::Pose2> out;
  double x = 0.0, y = 0.0;
  for (int k = 0; k < kDpPoses; ++k) {
    x += code[4 * k] * n.scale_dx + n.center_dx;
    y += code[4 * k + 1] * n.scale_dy + n.center_dy;
    out.push_back({x, y, std::atan2(code[4 * k + 2], code[4 * k + 3])});
  }
  return out;
}

core::Trajectory InterpolateProposal(const std::vector<core::Pose2>& poses) {
  CheckFuture(poses, "generator proposal");
  constexpr int kPerInterval = 5;  // 0.5 s / 0.1 s
  core::Trajectory t;
  t.interval = kDpInterval / kPerInterval;
  core::Pose2 a{0.0, 0.0, 0.0};
  for (const core::Pose2& b : poses) {
    const double turn = core::NormalizeAngle(b.heading - a.heading);
    for (int i = 1; i <= kPerInterval; ++i) {
      const double w = static_cast<double>(i) / kPerInterval;
      t.poses.push_back(i == kPerInterval
                            ? b
                            : core::Pose2{a.x + w * (b.x - a.x), a.y + w * (b.y - a.y),
                                          core::NormalizeAngle(a.heading + w * turn)});
    }
    a = b;
  }
  return t;
}

}  // namespace gtrs::planner

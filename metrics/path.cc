#include "metrics/path.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gtrs::metrics {

Path::Path(std::vector<core::Pose2> poses) {
  for (const core::Pose2& p : poses) {
    if (!poses_.empty() && poses_.back().x == p.x && poses_.back().y == p.y) continue;
    poses_.push_back(p);
  }
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  for (size_t i = 1; i < poses_.size(); ++i) {
    // np.unwrap: keep jumps within pi.
    double d = poses_[i].heading - poses_[i - 1].heading;
    d -= kTwoPi * std::round(d / kTwoPi);
    poses_[i].heading = poses_[i - 1].heading + d;
  }
  progress_.assign(poses_.size(), 0.0);
  std::vector<core::Vec2> pts;
  for (size_t i = 0; i < poses_.size(); ++i) {
    pts.push_back({poses_[i].x, poses_[i].y});
    if (i > 0)
      progress_[i] = progress_[i - 1] +
                     std::hypot(poses_[i].x - poses_[i - 1].x, poses_[i].y - poses_[i - 1].y);
  }
  line_ = core::Polyline(std::move(pts));
}

Path Path::FromPoints(const std::vector<core::Vec2>& points) {
  std::vector<core::Vec2> pts;
  for (const core::Vec2& p : points)
    if (pts.empty() || pts.back().x != p.x || pts.back().y != p.y) pts.push_back(p);
  std::vector<core::Pose2> poses;
  for (size_t i = 0; i < pts.size(); ++i) {
    const core::Vec2 a = pts[i == 0 ? 0 : i - 1],
                     b = pts[i == 0 ? std::min<size_t>(1, pts.size() - 1) : i];
    const core::Vec2 d = b - a;
    poses.push_back({pts[i].x, pts[i].y, std::atan2(d.y, d.x)});
  }
  // The first point takes the first segment's direction.
  if (poses.size() >= 2) poses[0].heading = poses[1].heading;
  return Path(std::move(poses));
}

core::Pose2 Path::Interpolate(double progress) const {
  if (poses_.empty()) return {};
  if (poses_.size() == 1) return poses_[0];
  const double s = std::clamp(progress, 1e-5, length());
  size_t k = static_cast<size_t>(std::upper_bound(progress_.begin(), progress_.end(), s) -
                                 progress_.begin());
  k = std::clamp<size_t>(k, 1, poses_.size() - 1);
  const double f = (s - progress_[k - 1]) / (progress_[k] - progress_[k - 1]);
  const core::Pose2& a = poses_[k - 1];
  const core::Pose2& b = poses_[k];
  return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y),
          core::NormalizeAngle(a.heading + f * (b.heading - a.heading))};
}

std::vector<core::Vec2> Path::Substring(double start, double end) const {
  std::vector<core::Vec2> out;
  if (poses_.size() < 2) return out;
  start = std::clamp(start, 0.0, length());
  end = std::clamp(end, 0.0, length());
  const core::Pose2 a = Interpolate(std::max(start, 1e-5));
  out.push_back({a.x, a.y});
  for (size_t i = 0; i < poses_.size(); ++i)
    if (progress_[i] > start && progress_[i] < end) out.push_back({poses_[i].x, poses_[i].y});
  const core::Pose2 b = Interpolate(end);
  out.push_back({b.x, b.y});
  return out;
}

Path Path::Offset(double offset) const {
  std::vector<core::Pose2> shifted;
  for (const core::Pose2& p : poses_) {
    const double t = p.heading + std::numbers::pi / 2;
    shifted.push_back({p.x + std::cos(t) * offset, p.y + std::sin(t) * offset, p.heading});
  }
  return Path(std::move(shifted));
}

}  // namespace gtrs::metrics

#pragma once

// A path of poses with arc length, as PDM-Closed's PDMPath: linear
// interpolation of x, y and the unwrapped heading by progress.

#include <vector>

#include "core/geometry.h"

namespace gtrs::metrics {

class Path {
 public:
  Path() = default;
  // Consecutive duplicate points are dropped; headings are unwrapped.
  explicit Path(std::vector<core::Pose2> poses);
  // A path from points alone, headings along the segments.
  static Path FromPoints(const std::vector<core::Vec2>& points);

  double length() const { return progress_.empty() ? 0.0 : progress_.back(); }
  bool empty() const { return poses_.size() < 2; }
  const std::vector<core::Pose2>& poses() const { return poses_; }
  const core::Polyline& line() const { return line_; }

  // Pose at `progress` (clipped to [1e-5, length]), heading in (-pi, pi].
  core::Pose2 Interpolate(double progress) const;
  double Project(core::Vec2 p) const { return line_.Project(p); }
  // The points between two arc lengths (clipped), ends interpolated.
  std::vector<core::Vec2> Substring(double start, double end) const;
  // The path shifted sideways by `offset` metres (positive: left).
  Path Offset(double offset) const;

 private:
  std::vector<core::Pose2> poses_;
  std::vector<double> progress_;
  core::Polyline line_;
};

}  // namespace gtrs::metrics

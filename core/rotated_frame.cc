#include "core/rotated_frame.h"

#include <cmath>

namespace gtrs::core {

Trajectory ToRotatedFrame(const Trajectory& trajectory, double yaw_deg) {
  const double a = -yaw_deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
  Trajectory out = trajectory;
  for (Pose2& p : out.poses) {
    const double x = p.x, y = p.y;
    p.x = c * x - s * y;
    p.y = s * x + c * y;
    p.heading = NormalizeAngle(p.heading + a);
  }
  return out;
}

CandidateSet ToRotatedFrame(const CandidateSet& candidates, double yaw_deg) {
  CandidateSet out = candidates;
  out.poses = ToRotatedFrame(Trajectory{candidates.interval, candidates.poses}, yaw_deg).poses;
  return out;
}

Trajectory FromRotatedFrame(const Trajectory& trajectory, double yaw_deg) {
  return ToRotatedFrame(trajectory, -yaw_deg);
}

}  // namespace gtrs::core

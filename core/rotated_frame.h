#pragma once

// GTRS-Aug's ground-truth transform for a camera rig rotated by `yaw_deg`
// (positive: left): poses in the ego frame become poses in the rotated
// rig's frame (rotated about the ego origin by -yaw, headings offset by
// -yaw). Labels of rotated views and plans made in them use it; nothing of
// the renderer is needed.

#include "core/scene.h"

namespace gtrs::core {

Trajectory ToRotatedFrame(const Trajectory& trajectory, double yaw_deg);
CandidateSet ToRotatedFrame(const CandidateSet& candidates, double yaw_deg);
// The inverse: a plan made in the rotated frame, back in the ego frame.
Trajectory FromRotatedFrame(const Trajectory& trajectory, double yaw_deg);

}  // namespace gtrs::core

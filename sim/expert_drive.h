#pragma once

// The expert's own drive through a scenario, recorded for offline use: the
// frames GTRS trains on (scenes scored by log replay, as NAVSIM labels its
// training set) and every vehicle's trajectories (vocabulary material).
// The world is handed over at t0 - 2 s, as in the runners, so that every
// frame from t0 on has its 1.5 s of history.

#include <map>
#include <string>
#include <vector>

#include "core/scene.h"
#include "scenarios/scenario.h"
#include "sim/evaluation.h"
#include "sim/world.h"

namespace gtrs::sim {

struct ExpertDrive {
  std::vector<Snapshot> timeline;  // every 0.1 s from the handover
  int t0 = 20;                     // index of the scenario's t0
  std::map<int, core::Map> maps;   // at the frames asked for
  std::map<int, std::vector<std::string>> routes;
  // Per frame asked for, its follow-up scenes (FollowUpOptions), complete:
  // synthetic, no history, SUMO's driver from the perturbed start as human,
  // the route centerline and PDM-Closed's plan, which is also their one
  // candidate.
  std::map<int, std::vector<core::Scene>> followups;
};

// Frames off the expert's path, made as the two-stage evaluation makes its
// stage-2 scenes: at a frame, the ego is put at the expert's pose moved by
// FollowUpOffset (ranges of `ranges`, seeds {scenario seed, i, frame}) and
// SUMO's driver drives on from there for 4 s against reacting traffic, in a
// forked child (an exact checkpoint), so the drive itself goes on unchanged.
struct FollowUpOptions {
  int count = 0;  // per frame
  EvalOptions ranges;
  std::string scratch_dir;  // the children's result files
};

// Drives the expert from t0 - 2 s to t0 + `until_s` + 4 s (so that a frame
// at t0 + until_s has its 4-s future); maps and routes (and follow-ups) at
// `frames` (timeline indices). Throws SimulatorError when the world fails.
ExpertDrive RecordExpertDrive(const scenarios::Scenario& scenario, const WorldFactory& open_world,
                              double until_s, const std::vector<int>& frames, double map_radius_m,
                              const FollowUpOptions& followups = {});

// The scene at frame `k` (one of those asked for): history, the expert's
// future as human, the route centerline, PDM-Closed's trajectory as the EP
// reference; no candidates.
core::Scene ExpertFrame(const ExpertDrive& drive, int k, const std::string& token);

// Every vehicle's (the ego's too) 4-s future of 40 poses at 0.1 s in its own
// rear-axle frame, starting every `stride` steps while it stays in view.
// Other vehicles' rear axles are placed as the Pacifica's (0.282 of the
// length behind the centre).
std::vector<core::Trajectory> DriveTrajectories(const std::vector<Snapshot>& timeline, int stride);

}  // namespace gtrs::sim

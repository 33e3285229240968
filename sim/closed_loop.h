#pragma once

// Closed-loop evaluation: from t0 the planner drives for the scenario's
// duration, re-planning every 0.5 s; the tracked plan moves the ego every
// 0.1 s and traffic reacts. Each plan is scored with EPDMS against what
// actually happened in the 4 s after it (EC across consecutive plans), and
// the drive itself is summarised.

#include <string>
#include <vector>

#include "metrics/closed_loop_score.h"
#include "sim/evaluation.h"

namespace gtrs::sim {

struct DrivenOutcome {
  int at_fault_collision_windows = 0;  // 4-s windows of the drive with an at-fault collision
  double off_road_s = 0.0;             // time with a corner off the drivable area
  int red_light_windows = 0;           // 4-s windows that run a red light
  double progress_m = 0.0;             // along the route centerline at t0
  double expert_progress_m = 0.0;      // the expert's, over the same time from the same state
  double route_completion = 0.0;       // progress / expert progress, at most 1
  // nuPlan's closed-loop score of the drive (metrics/closed_loop_score.h):
  // the expert's drive over the same time is the progress reference.
  metrics::ClsScores cls;
};

struct ClosedLoopResult {
  std::string scenario;
  std::vector<SceneRow> rows;     // one per plan (stage 1, weight 1)
  std::vector<PlanRecord> plans;  // the plans, in row order
  DrivenOutcome outcome;
  bool harness_failure = false;
  std::string error;
  double simulated_s = 0.0;  // closed-loop time driven
  double wall_s = 0.0;
  // The driven part alone: planning, driving and scoring, without opening
  // the world and the expert's reference drive.
  double drive_wall_s = 0.0;
  double sim_s = 0.0, planner_s = 0.0, metrics_s = 0.0, render_s = 0.0;
};

ClosedLoopResult RunClosedLoop(const scenarios::Scenario& scenario, const WorldFactory& open_world,
                               planner::Planner& planner, const EvalOptions& options);

}  // namespace gtrs::sim

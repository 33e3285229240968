#pragma once

// PDM-Closed, the privileged rule-based baseline and the reference of ego
// progress (tuplan_garage / NAVSIM pdm_planner): IDM proposals along the
// route centerline and two lateral offsets, forecast traffic at constant
// velocity, every proposal tracked and scored with the PDM score, argmax.

#include <string>
#include <vector>

#include "metrics/config.h"
#include "metrics/sub_metrics.h"
#include "metrics/tracker.h"
#include "metrics/path.h"
#include "planner/planner.h"

namespace gtrs::planner {

struct PdmClosedConfig {
  std::vector<double> lateral_offsets_m = {-1.0, 1.0};  // besides the centerline; + = left
  std::vector<double> speed_limit_fractions = {0.2, 0.4, 0.6, 0.8, 1.0};
  double fallback_speed_mps = 15.0;  // when the lane has no speed limit
  // IDM
  double min_gap_m = 1.0;
  double headway_s = 1.5;
  double accel_max_mps2 = 1.5;
  double decel_max_mps2 = 3.0;
  int lead_update_steps = 2;        // the lead is refreshed every 2 steps
  double corridor_horizon_s = 8.0;  // corridor length: max target speed x 8 s
  double map_radius_m = 50.0;       // objects considered around the ego
  // Emergency brake: an at-fault collision within 2 s at up to 5 m/s.
  double emergency_time_s = 2.0;
  double emergency_max_speed_mps = 5.0;
  metrics::EpdmsConfig scoring;
};

class PdmClosedPlanner : public Planner {
 public:
  explicit PdmClosedPlanner(PdmClosedConfig config = {});
  std::string name() const override { return "pdm-closed"; }
  core::Trajectory Plan(const PlannerInput& input) override;

  // What the last Plan call considered, for tests and debugging.
  struct Proposal {
    int lateral = 0;       // 0: centerline, then the offsets in order
    double target_speed_mps = 0.0;
    metrics::ReferenceStates poses;  // global, 41 states
    metrics::RawScores raw;
    double ep = 1.0;
    double score = 0.0;
  };
  const std::vector<Proposal>& last_proposals() const { return proposals_; }
  int last_choice() const { return choice_; }  // -1: emergency brake
  const metrics::Path& last_centerline() const { return centerline_; }

 private:
  PdmClosedConfig config_;
  std::vector<Proposal> proposals_;
  int choice_ = -1;
  metrics::Path centerline_;
};

// The scene as PDM-Closed sees it: objects from their state at t = 0,
// agents moved at constant velocity (positions refreshed every 0.2 s, as
// NAVSIM's observation samples them), static objects still, lights held at
// their current state, objects beyond `radius_m` of the ego dropped, no
// history, the given centerline as the route centerline.
core::Scene ForecastScene(const core::Scene& scene, double radius_m, const metrics::Path& centerline);

}  // namespace gtrs::planner

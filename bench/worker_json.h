#pragma once

// What a worker process sends home: one scenario's result as JSON, read
// back exactly (doubles round-trip; a failed plan's NaN endpoint travels as
// null; the closed-loop score as its nine parts, not the counts behind
// them). Every struct's fields are listed once, in worker_json.cc, and
// serve both directions.

#include <nlohmann/json.hpp>
#include <string>

#include "metrics/closed_loop_score.h"
#include "sim/closed_loop.h"
#include "sim/evaluation.h"

namespace gtrs::bench {

std::string ScenarioResultToJson(const sim::ScenarioResult& r);
sim::ScenarioResult ScenarioResultFromJson(const std::string& text);
std::string ClosedLoopResultToJson(const sim::ClosedLoopResult& r);
sim::ClosedLoopResult ClosedLoopResultFromJson(const std::string& text);

// nuPlan's closed-loop score parts by nuPlan's metric names (summary.json).
struct ClsField {
  const char* key;
  double metrics::ClsScores::*field;
};
inline constexpr ClsField kClsFields[] = {
    {"no_ego_at_fault_collisions", &metrics::ClsScores::no_at_fault_collisions},
    {"drivable_area_compliance", &metrics::ClsScores::drivable_area_compliance},
    {"driving_direction_compliance", &metrics::ClsScores::driving_direction_compliance},
    {"ego_is_making_progress", &metrics::ClsScores::making_progress},
    {"time_to_collision_within_bound", &metrics::ClsScores::ttc_within_bound},
    {"speed_limit_compliance", &metrics::ClsScores::speed_limit_compliance},
    {"ego_progress_along_expert_route", &metrics::ClsScores::progress_along_expert_route},
    {"ego_is_comfortable", &metrics::ClsScores::comfortable},
    {"score", &metrics::ClsScores::score},
};
nlohmann::ordered_json ClsJson(const metrics::ClsScores& c);

}  // namespace gtrs::bench

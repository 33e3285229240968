#include "bench/worker_json.h"

#include <cmath>
#include <optional>

#include "metrics/metric_table.h"

// The field lists, in the types' own namespaces so that nlohmann finds them.

namespace gtrs::core {
static void to_json(nlohmann::json& j, const Vec2& v) {
  // NaN (a failed plan's endpoint) is not JSON: null.
  if (std::isfinite(v.x) && std::isfinite(v.y)) {
    j = nlohmann::json::array({v.x, v.y});
  } else {
    j = nullptr;
  }
}
static void from_json(const nlohmann::json& j, Vec2& v) {
  v = j.is_null() ? Vec2{NAN, NAN} : Vec2{j.at(0).get<double>(), j.at(1).get<double>()};
}
}  // namespace gtrs::core

namespace gtrs::metrics {
// Every sub-metric and EPDMS by its metric-table key; null for an absent EC.
static void to_json(nlohmann::json& j, const MetricScores& m) {
  j = nlohmann::json::object();
  for (const MetricInfo& info : kMetrics) {
    const std::optional<double> v = Get(m, info.metric);
    j[info.key] = v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  }
}
static void from_json(const nlohmann::json& j, MetricScores& m) {
  for (const MetricInfo& info : kMetrics) {
    const nlohmann::json& v = j.at(info.key);
    Set(m, info.metric, v.is_null() ? std::nullopt : std::optional<double>(v.get<double>()));
  }
}
static void to_json(nlohmann::json& j, const ClsScores& c) {
  j = nlohmann::json::object();
  for (const auto& [key, field] : bench::kClsFields) j[key] = c.*field;
}
static void from_json(const nlohmann::json& j, ClsScores& c) {
  for (const auto& [key, field] : bench::kClsFields) c.*field = j.at(key).get<double>();
}
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(StageTwoScene, token, scores, start_position)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(TwoStageGroup, token, now, previous, now_endpoint,
                                   previous_endpoint, followups_now, followups_previous)
}  // namespace gtrs::metrics

namespace gtrs::core {
static void to_json(nlohmann::json& j, const Pose2& p) {
  j = nlohmann::json::array({p.x, p.y, p.heading});
}
static void from_json(const nlohmann::json& j, Pose2& p) {
  p = {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Trajectory, interval, poses)
}  // namespace gtrs::core

namespace gtrs::sim {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PlanRecord, token, plan)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(SceneRow, token, scenario, stage, group, weight, metric, scores,
                                   planner_failure, failure)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ScenarioResult, scenario, rows, plans, groups, harness_failure,
                                   error, sim_s, planner_s, metrics_s, render_s)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(DrivenOutcome, at_fault_collision_windows, off_road_s,
                                   red_light_windows, progress_m, expert_progress_m,
                                   route_completion, cls)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ClosedLoopResult, scenario, rows, plans, outcome,
                                   harness_failure, error, simulated_s, wall_s, drive_wall_s, sim_s,
                                   planner_s, metrics_s, render_s)
}  // namespace gtrs::sim

namespace gtrs::bench {

std::string ScenarioResultToJson(const sim::ScenarioResult& r) { return nlohmann::json(r).dump(); }

sim::ScenarioResult ScenarioResultFromJson(const std::string& text) {
  return nlohmann::json::parse(text).get<sim::ScenarioResult>();
}

std::string ClosedLoopResultToJson(const sim::ClosedLoopResult& r) {
  return nlohmann::json(r).dump();
}

sim::ClosedLoopResult ClosedLoopResultFromJson(const std::string& text) {
  return nlohmann::json::parse(text).get<sim::ClosedLoopResult>();
}

nlohmann::ordered_json ClsJson(const metrics::ClsScores& c) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [key, field] : kClsFields) j[key] = c.*field;
  return j;
}

}  // namespace gtrs::bench

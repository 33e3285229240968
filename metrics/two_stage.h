#pragma once

// NAVSIM v2's two-stage (pseudo-simulation) aggregation, run_pdm_score.py:
// stage-1 scenes a (now) and b (0.5 s earlier), stage-2 follow-ups weighted
// by how close their start is to where the planner said it would be.

#include <array>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "metrics/epdms.h"

namespace gtrs::metrics {

inline constexpr double kTwoStageSigmaSq = 0.1;  // m^2

// Gaussian weights exp(-|e - s_i|^2 / (2 sigma^2)), normalised; uniform 1/N
// when their sum is NaN or at most 1e-8 (NAVSIM's np.isclose(sum, 0)).
std::vector<double> EndpointWeights(core::Vec2 endpoint, const std::vector<core::Vec2>& starts,
                                    double sigma_sq = kTwoStageSigmaSq);

// Every sub-metric and the score, in the order of kMetrics (metric_table.h).
struct MetricRow {
  static constexpr int kSize = kNumMetrics;
  std::array<double, kSize> values{};
  double& operator[](int i) { return values[i]; }
  double operator[](int i) const { return values[i]; }
  double& operator[](Metric m) { return values[Index(m)]; }
  double operator[](Metric m) const { return values[Index(m)]; }
};
// Requires s.ec (in two-stage evaluation every scene has a pair).
MetricRow ToRow(const MetricScores& s);

struct StageTwoScene {
  std::string token;
  MetricScores scores;
  core::Vec2 start_position;  // ego rear axle at the follow-up's start, global
};

struct TwoStageGroup {
  std::string token;           // stage-1 scene a
  MetricScores now, previous;  // S(a), S(b)
  // Final planned pose of the planner in a (and in b), global: the raw last
  // output pose, not the tracked endpoint.
  core::Vec2 now_endpoint, previous_endpoint;
  std::vector<StageTwoScene> followups_now;       // follow-ups of a (t0 + 4 s)
  std::vector<StageTwoScene> followups_previous;  // their predecessors (t0 + 3.5 s)
  // Endpoint weights a run recorded (scenes.csv), used as they are; when
  // empty they are computed from the endpoints and start positions.
  std::vector<double> recorded_weights_now, recorded_weights_previous;
};

struct GroupResult {
  std::string token;
  std::vector<double> weights_now, weights_previous;
  MetricRow stage_two_now, stage_two_previous;  // weighted averages of the follow-ups
  MetricRow combined;  // 1/2 [S(a) * sum w S(f) + S(b) * sum w' S(f')], per column
};

struct TwoStageResult {
  std::vector<GroupResult> groups;
  MetricRow stage_one;  // mean over every a and b
  MetricRow stage_two;  // mean over the groups' weighted follow-up averages
  MetricRow combined;   // mean of the groups' combined rows; combined[epdms] is the final EPDMS
};

// A one-stage version's score: the plain mean of every stage-1 scene (a
// and b of each group), as the two-stage stage-1 row (no stage 2 needed).
// EC is required where the version has it (not navsim-v1-pdms).
MetricRow AggregateStageOne(const std::vector<TwoStageGroup>& groups,
                            MetricVersion version = MetricVersion::kEpdmsOneStage);

// Throws core::InputError for a group without follow-ups, mismatched
// follow-up lists or a scene without EC.
TwoStageResult AggregateTwoStage(const std::vector<TwoStageGroup>& groups,
                                 double sigma_sq = kTwoStageSigmaSq);

}  // namespace gtrs::metrics

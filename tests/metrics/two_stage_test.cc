#include "metrics/two_stage.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace gtrs::metrics {
namespace {

MetricScores Perfect(double epdms_scale = 1.0) {
  MetricScores m;
  m.ec = 1.0;
  m.ep = epdms_scale;
  m.epdms = CombineEpdms(m, EpdmsWeights{});
  return m;
}

TEST(EndpointWeights, GaussianWithSigmaSquaredPointOne) {
  const std::vector<double> w = EndpointWeights({0.0, 0.0}, {{0.0, 0.0}, {0.3, 0.0}, {0.0, 0.5}});
  const double raw[3] = {1.0, std::exp(-0.09 / 0.2), std::exp(-0.25 / 0.2)};
  const double sum = raw[0] + raw[1] + raw[2];
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(w[i], raw[i] / sum);
}

TEST(EndpointWeights, UniformWhenAllFollowUpsAreFarAway) {
  // exp(-100 / 0.2) underflows: sum <= 1e-8 gives uniform weights.
  const std::vector<double> w =
      EndpointWeights({0.0, 0.0}, {{10.0, 0.0}, {0.0, 20.0}, {-15.0, 0.0}, {8, 8}});
  for (double x : w) EXPECT_DOUBLE_EQ(x, 0.25);
  // NaN endpoint (a planner output that is not a number) also falls back.
  const std::vector<double> n = EndpointWeights({NAN, 0.0}, {{1.0, 0.0}, {2.0, 0.0}});
  for (double x : n) EXPECT_DOUBLE_EQ(x, 0.5);
}

TEST(AggregateTwoStage, PerGroupFormula) {
  TwoStageGroup g;
  g.token = "a";
  g.now = Perfect();
  g.previous = Perfect();
  g.previous.nc = 0.5;
  g.previous.epdms = CombineEpdms(g.previous, EpdmsWeights{});
  g.now_endpoint = {0.0, 0.0};
  g.previous_endpoint = {100.0, 0.0};  // far from every start: uniform
  MetricScores bad = Perfect();
  bad.dac = 0.0;
  bad.epdms = 0.0;
  g.followups_now = {{"f1", Perfect(), {0.0, 0.0}}, {"f2", bad, {0.3, 0.0}}};
  g.followups_previous = {{"p1", Perfect(), {0.0, 0.0}}, {"p2", bad, {0.3, 0.0}}};
  const TwoStageResult r = AggregateTwoStage({g});
  ASSERT_EQ(r.groups.size(), 1u);
  const double w1 = 1.0 / (1.0 + std::exp(-0.09 / 0.2));
  EXPECT_DOUBLE_EQ(r.groups[0].weights_now[0], w1);
  EXPECT_DOUBLE_EQ(r.groups[0].weights_previous[0], 0.5);
  const int score = 9;  // epdms column
  const double s_now = 1.0 * (w1 * 1.0 + (1 - w1) * 0.0);
  const double s_prev = 0.5 * (0.5 * 1.0 + 0.5 * 0.0);
  EXPECT_DOUBLE_EQ(r.combined[score], 0.5 * (s_now + s_prev));
  EXPECT_DOUBLE_EQ(r.stage_one[score], 0.75);
  EXPECT_DOUBLE_EQ(r.stage_two[score], 0.5 * (w1 + 0.5));
  // Sub-metric rows follow the same formula, column by column.
  EXPECT_DOUBLE_EQ(r.combined[1], 0.5 * (w1 + 0.5));  // dac
  EXPECT_DOUBLE_EQ(r.stage_one[0], 0.75);             // nc
}

TEST(AggregateTwoStage, MeanOverGroups) {
  TwoStageGroup g;
  g.now = g.previous = Perfect();
  g.followups_now = g.followups_previous = {{"f", Perfect(), {0, 0}}};
  TwoStageGroup h = g;
  MetricScores zero = Perfect();
  zero.nc = 0.0;
  zero.epdms = 0.0;
  h.followups_now = h.followups_previous = {{"f0", zero, {0, 0}}};
  const TwoStageResult r = AggregateTwoStage({g, h});
  EXPECT_DOUBLE_EQ(r.combined[9], 0.5);
}

TEST(AggregateTwoStage, RejectsIncompleteGroups) {
  TwoStageGroup g;
  g.token = "lonely";
  g.now = g.previous = Perfect();
  EXPECT_THROW(AggregateTwoStage({g}), core::InputError);
  g.followups_now = {{"f", Perfect(), {0, 0}}};
  EXPECT_THROW(AggregateTwoStage({g}), core::InputError);  // predecessors missing
  g.followups_previous = {{"p", Perfect(), {0, 0}}};
  g.followups_previous[0].scores.ec.reset();
  EXPECT_THROW(AggregateTwoStage({g}), core::InputError);  // no EC
  EXPECT_THROW(AggregateTwoStage({}), core::InputError);
}

}  // namespace
}  // namespace gtrs::metrics

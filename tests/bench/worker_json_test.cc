#include "bench/worker_json.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gtrs::bench {
namespace {

metrics::MetricScores Scores(double base, bool with_ec) {
  metrics::MetricScores m;
  m.nc = base;
  m.dac = 1.0 / 3.0;
  m.ddc = 0.5;
  m.tlc = 1.0;
  m.ep = 0.1 + base;
  m.ttc = 0.0;
  m.lk = 1.0;
  m.hc = 0.2;
  m.ec = with_ec ? std::optional<double>(0.7) : std::nullopt;
  m.epdms = base * 0.123456789012345678;
  return m;
}

void ExpectSameScores(const metrics::MetricScores& a, const metrics::MetricScores& b) {
  for (const metrics::MetricInfo& info : metrics::kMetrics)
    EXPECT_EQ(metrics::Get(a, info.metric), metrics::Get(b, info.metric)) << info.key;
}

TEST(WorkerJson, TwoStageResultComesBackExactly) {
  sim::ScenarioResult r;
  r.scenario = "sig-left-01";
  r.error = "none \"quoted\"\nline";
  r.sim_s = 1.0 / 7.0;
  r.render_s = 1e-300;
  r.rows.push_back({"sig-left-01/a", "sig-left-01", 1, "sig-left-01/a", 1.0,
                    metrics::MetricVersion::kEpdms, Scores(0.9, true), false, ""});
  r.rows.push_back({"sig-left-01/f0/now", "sig-left-01", 2, "sig-left-01/a", 0.25,
                    metrics::MetricVersion::kEpdmsPre151, Scores(0.3, false), true,
                    "planning took 2 s"});
  r.groups.resize(2);  // two metric versions
  r.groups[0].token = "sig-left-01/a";
  r.groups[0].now = Scores(0.9, true);
  r.groups[0].previous = Scores(0.8, false);
  r.groups[0].now_endpoint = {NAN, NAN};  // a failed plan
  r.groups[0].previous_endpoint = {12.345678901234567, -0.1};
  r.groups[0].followups_now.push_back({"sig-left-01/f0/now", Scores(0.3, false), {1.0 / 3.0, 2.0}});
  const sim::ScenarioResult back = ScenarioResultFromJson(ScenarioResultToJson(r));
  ASSERT_EQ(back.groups.size(), 2u);
  EXPECT_EQ(back.scenario, r.scenario);
  EXPECT_EQ(back.error, r.error);
  EXPECT_EQ(back.sim_s, r.sim_s);
  EXPECT_EQ(back.render_s, r.render_s);
  ASSERT_EQ(back.rows.size(), 2u);
  EXPECT_EQ(back.rows[1].weight, 0.25);
  EXPECT_EQ(back.rows[1].metric, metrics::MetricVersion::kEpdmsPre151);
  EXPECT_TRUE(back.rows[1].planner_failure);
  EXPECT_EQ(back.rows[1].failure, "planning took 2 s");
  ExpectSameScores(back.rows[0].scores, r.rows[0].scores);
  ExpectSameScores(back.rows[1].scores, r.rows[1].scores);
  ExpectSameScores(back.groups[0].previous, r.groups[0].previous);
  EXPECT_TRUE(std::isnan(back.groups[0].now_endpoint.x));
  EXPECT_EQ(back.groups[0].previous_endpoint.x, r.groups[0].previous_endpoint.x);
  ASSERT_EQ(back.groups[0].followups_now.size(), 1u);
  EXPECT_EQ(back.groups[0].followups_now[0].start_position.x, 1.0 / 3.0);
  EXPECT_TRUE(back.groups[0].followups_previous.empty());
  EXPECT_TRUE(back.groups[1].followups_now.empty());
}

TEST(WorkerJson, ClosedLoopResultComesBackExactly) {
  sim::ClosedLoopResult r;
  r.scenario = "lane-drop-01";
  r.harness_failure = true;
  r.simulated_s = 15.0;
  r.outcome.off_road_s = 0.2;
  r.outcome.red_light_windows = 3;
  r.outcome.route_completion = 0.927;
  r.outcome.cls.score = 0.932;
  r.outcome.cls.comfortable = 0.0;
  r.rows.push_back({"lane-drop-01/cl0", "lane-drop-01", 1, "", 1.0, metrics::MetricVersion::kEpdms,
                    Scores(1.0, true), false, ""});
  const sim::ClosedLoopResult back = ClosedLoopResultFromJson(ClosedLoopResultToJson(r));
  EXPECT_EQ(back.scenario, r.scenario);
  EXPECT_TRUE(back.harness_failure);
  EXPECT_EQ(back.simulated_s, 15.0);
  EXPECT_EQ(back.outcome.off_road_s, 0.2);
  EXPECT_EQ(back.outcome.red_light_windows, 3);
  EXPECT_EQ(back.outcome.route_completion, 0.927);
  for (const auto& [key, field] : kClsFields)
    EXPECT_EQ(back.outcome.cls.*field, r.outcome.cls.*field) << key;
  ASSERT_EQ(back.rows.size(), 1u);
  ExpectSameScores(back.rows[0].scores, r.rows[0].scores);
}

}  // namespace
}  // namespace gtrs::bench

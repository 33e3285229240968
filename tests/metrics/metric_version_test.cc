#include "metrics/metric_version.h"

#include <gtest/gtest.h>

#include <string>

#include "core/scene_io.h"
#include "metrics/comfort.h"
#include "metrics/epdms.h"
#include "tests/support/dense_map.h"
#include "tests/support/test_support.h"

namespace gtrs::metrics {
namespace {

MetricScores Sample() {
  MetricScores m;
  m.nc = 1.0;
  m.dac = 1.0;
  m.ddc = 0.5;
  m.tlc = 1.0;
  m.ep = 0.37;
  m.ttc = 1.0;
  m.lk = 0.0;
  m.hc = 1.0;
  m.ec = 0.0;
  return m;
}

TEST(MetricVersion, NamesParseAndBadOnesAreRefusedListingTheKnown) {
  EXPECT_EQ(ParseMetricVersions("navsim-v1-pdms,navsim-v2-epdms", "--metric"),
            (std::vector<MetricVersion>{MetricVersion::kPdmsV1, MetricVersion::kEpdms}));
  testing::ExpectInputError(
      [] { ParseMetricVersion("pdms", "--metric"); }, "--metric",
      {"unknown metric version 'pdms'", "navsim-v2-epdms-pre151", "navsim-v2-epdms-one-stage"});
  testing::ExpectInputError([] { ParseMetricVersions("navsim-v2-epdms,navsim-v2-epdms", "m"); },
                            "m", {"given twice"});
  testing::ExpectInputError([] { ParseMetricVersions("navsim-v2-epdms,", "m"); }, "m",
                            {"empty metric version"});
  for (const MetricVersionInfo& info : kMetricVersions)
    EXPECT_EQ(VersionInfo(ParseMetricVersion(info.name, "x")).name, std::string(info.name));
}

TEST(MetricVersion, EpdmsColumnsAreTheMetricTableAndCombineAlike) {
  const MetricVersionInfo& v2 = VersionInfo(MetricVersion::kEpdms);
  ASSERT_EQ(v2.num_columns, kNumMetrics);
  for (int i = 0; i < kNumMetrics; ++i)
    EXPECT_STREQ(v2.columns[static_cast<size_t>(i)].key, kMetrics[static_cast<size_t>(i)].key);
  const MetricScores m = Sample();
  EXPECT_NEAR(CombineForVersion(m, MetricVersion::kEpdms), CombineEpdms(m, EpdmsWeights{}), 1e-15);
  // 0.5 * (5 * 0.37 + 5 + 0 + 2 + 0) / 16
  EXPECT_NEAR(CombineEpdms(m, EpdmsWeights{}), 0.5 * 8.85 / 16.0, 1e-15);
}

TEST(MetricVersion, PdmsIsNavsimV1sFormula) {
  MetricScores m = Sample();
  m.nc = 0.5;  // a static object hit
  // NC x DAC x (5 EP + 5 TTC + 2 C) / 12; DDC (0.5 here) has weight 0, TLC/LK/EC are not v1's.
  EXPECT_DOUBLE_EQ(CombineForVersion(m, MetricVersion::kPdmsV1), 0.5 * (5 * 0.37 + 5 + 2) / 12.0);
  const MetricVersionInfo& v1 = VersionInfo(MetricVersion::kPdmsV1);
  EXPECT_FALSE(v1.two_stage);
  EXPECT_FALSE(v1.extended_comfort);
  EXPECT_EQ(v1.filter, HumanFilterRule::kNone);
  EXPECT_STREQ(v1.columns[static_cast<size_t>(v1.num_columns - 1)].key, "pdms");
}

TEST(MetricVersion, V1ProgressMasksByNcAndDac) {
  // Above the 5-m threshold: masked progress over the best masked progress.
  EXPECT_DOUBLE_EQ(NormalizedProgressV1(10.0, 0.5, 20.0, 1.0, 5.0), 0.25);  // v2 would give 0.5
  EXPECT_DOUBLE_EQ(NormalizedProgress(10.0, 0.5, 20.0, 1.0, 5.0), 0.5);
  // At most the threshold: 1, but 0 where the candidate's mask is 0.
  EXPECT_DOUBLE_EQ(NormalizedProgressV1(3.0, 1.0, 4.0, 1.0, 5.0), 1.0);
  EXPECT_DOUBLE_EQ(NormalizedProgressV1(3.0, 0.0, 4.0, 1.0, 5.0), 0.0);
  EXPECT_DOUBLE_EQ(NormalizedProgress(3.0, 0.0, 4.0, 1.0, 5.0), 1.0);
}

TEST(MetricVersion, PreFixFilterLiftsColumnsButKeepsTheScore) {
  MetricScores candidate = Sample();
  candidate.ec.reset();
  candidate.tlc = 0.0;
  candidate.epdms = CombineEpdms(candidate, EpdmsWeights{});
  ASSERT_EQ(candidate.epdms, 0.0);
  MetricScores human = Sample();
  human.tlc = 0.0;  // the human ran the red too
  const MetricScores after = ApplyHumanFilter(candidate, human, EpdmsWeights{}, true);
  const MetricScores before = ApplyHumanFilter(candidate, human, EpdmsWeights{}, false);
  EXPECT_EQ(after.tlc, 1.0);
  EXPECT_EQ(before.tlc, 1.0);
  EXPECT_GT(after.epdms, 0.0);
  EXPECT_EQ(before.epdms, 0.0);  // multiplicative_metrics_prod was not recomputed
}

TEST(MetricVersion, SeveralVersionsAtOnceEqualEachAlone) {
  const core::Scene scene =
      core::ReadScene(std::string(GTRS_SOURCE_DIR) + "/data/examples/grid_city/scene.json");
  ScoreOptions options;
  options.threads = 2;
  const std::vector<MetricVersion> all = {MetricVersion::kPdmsV1, MetricVersion::kEpdms,
                                          MetricVersion::kEpdmsPre151,
                                          MetricVersion::kEpdmsOneStage};
  const std::vector<SceneScores> together = ScoreSceneVersions(scene, options, all);
  ASSERT_EQ(together.size(), all.size());
  for (size_t k = 0; k < all.size(); ++k) {
    options.version = all[k];
    const SceneScores alone = ScoreScene(scene, options);
    ASSERT_EQ(alone.candidates.size(), together[k].candidates.size());
    for (size_t i = 0; i < alone.candidates.size(); i += 97) {
      EXPECT_EQ(alone.candidates[i].epdms, together[k].candidates[i].epdms) << k << " " << i;
      EXPECT_EQ(alone.candidates[i].hc, together[k].candidates[i].hc) << k << " " << i;
    }
  }
  // v1's C and v2's HC are different things: some candidate tells them apart.
  int differ = 0;
  for (size_t i = 0; i < together[0].candidates.size(); ++i)
    differ += together[0].candidates[i].hc != together[1].candidates[i].hc;
  EXPECT_GT(differ, 0);
}

TEST(TrackedComfortV1, SmoothDriveIsComfortableHardBrakingIsNot) {
  TrackedStates s{};
  for (int i = 0; i < kNumStates; ++i) {
    s.x[i] = 8.0 * i * kDt;
    s.vx[i] = 8.0;
  }
  EXPECT_EQ(TrackedComfortV1(s, EpdmsConfig{}), 1.0);
  for (int i = 0; i < kNumStates; ++i) s.ax[i] = -6.0;  // beyond -4.05 m/s^2
  EXPECT_EQ(TrackedComfortV1(s, EpdmsConfig{}), 0.0);
}

TEST(MetricVersion, PolygonEdgeIndexChangesNoScore) {
  // The example's map drawn with 200 vertices per polygon, scored with the
  // polygons' edge slabs and with the plain loop over all edges: every
  // candidate's every sub-score is the same.
  const core::Scene scene =
      core::ReadScene(std::string(GTRS_SOURCE_DIR) + "/data/examples/grid_city/scene.json");
  ScoreOptions options;
  options.threads = 2;
  const SceneScores slabs = ScoreScene(testing::DenseMap(scene, 200, true), options);
  const SceneScores plain = ScoreScene(testing::DenseMap(scene, 200, false), options);
  ASSERT_EQ(slabs.candidates.size(), plain.candidates.size());
  int failing = 0;
  for (size_t i = 0; i < slabs.candidates.size(); ++i) {
    const MetricScores& a = slabs.candidates[i];
    const MetricScores& b = plain.candidates[i];
    ASSERT_TRUE(a.nc == b.nc && a.dac == b.dac && a.ddc == b.ddc && a.tlc == b.tlc &&
                a.ep == b.ep && a.ttc == b.ttc && a.lk == b.lk && a.epdms == b.epdms)
        << "candidate " << i;
    failing += a.dac == 0.0;
  }
  EXPECT_GT(failing, 100);  // the drivable area is exercised, not trivially passed
}

TEST(MetricVersion, AreaCellsChangeNoScore) {
  // The example (8192 candidates) on its own map and drawn with 200
  // vertices per polygon, scored with the cell grids (areas and lane
  // keeping's band) and without:
  // every candidate's every sub-score is the same, in both versions.
  const core::Scene example =
      core::ReadScene(std::string(GTRS_SOURCE_DIR) + "/data/examples/grid_city/scene.json");
  ScoreOptions cells;
  cells.threads = 2;
  ScoreOptions exact = cells;
  exact.index_areas = false;
  const std::vector<MetricVersion> versions = {MetricVersion::kEpdms, MetricVersion::kPdmsV1};
  for (const core::Scene& scene : {example, testing::DenseMap(example, 200, true)}) {
    const auto a = ScoreSceneVersions(scene, cells, versions);
    const auto b = ScoreSceneVersions(scene, exact, versions);
    for (size_t v = 0; v < versions.size(); ++v) {
      ASSERT_EQ(a[v].candidates.size(), b[v].candidates.size());
      int off_road = 0, oncoming = 0, off_lane = 0;
      for (size_t i = 0; i < a[v].candidates.size(); ++i) {
        const MetricScores& x = a[v].candidates[i];
        const MetricScores& y = b[v].candidates[i];
        ASSERT_TRUE(x.nc == y.nc && x.dac == y.dac && x.ddc == y.ddc && x.tlc == y.tlc &&
                    x.ep == y.ep && x.ttc == y.ttc && x.lk == y.lk && x.hc == y.hc &&
                    x.epdms == y.epdms)
            << "version " << v << ", candidate " << i;
        off_road += x.dac == 0.0;
        oncoming += x.ddc < 1.0;
        off_lane += x.lk == 0.0;
      }
      // The areas and the centerline's band are exercised, not trivially passed.
      EXPECT_GT(off_road, 100);
      if (v == 0) EXPECT_GT(oncoming, 100);
      if (v == 0) EXPECT_GT(off_lane, 100);
    }
  }
}

}  // namespace
}  // namespace gtrs::metrics

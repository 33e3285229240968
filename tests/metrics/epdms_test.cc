#include "metrics/epdms.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "metrics/comfort.h"
#include "tests/support/scene_builder.h"

namespace gtrs::metrics {
namespace {

using core::ObjectType;
using testing::SceneBuilder;
using testing::StraightTrajectory;

MetricScores Scores(double nc, double dac, double ddc, double tlc, double ep, double ttc, double lk,
                    double hc, std::optional<double> ec = std::nullopt) {
  MetricScores m;
  m.nc = nc;
  m.dac = dac;
  m.ddc = ddc;
  m.tlc = tlc;
  m.ep = ep;
  m.ttc = ttc;
  m.lk = lk;
  m.hc = hc;
  m.ec = ec;
  m.epdms = CombineEpdms(m, EpdmsWeights{});
  return m;
}

TEST(EpdmsFormula, FourteenWithoutEcSixteenWithIt) {
  const EpdmsWeights w;
  EXPECT_DOUBLE_EQ(CombineEpdms(Scores(1, 1, 1, 1, 0.93, 1, 1, 1), w),
                   (5 * 0.93 + 5 + 2 + 2) / 14.0);
  EXPECT_DOUBLE_EQ(CombineEpdms(Scores(1, 1, 1, 1, 0.93, 1, 1, 1, 0.0), w),
                   (5 * 0.93 + 5 + 2 + 2) / 16.0);
  EXPECT_DOUBLE_EQ(CombineEpdms(Scores(1, 1, 1, 1, 1, 0, 1, 0, 1.0), w), (5 + 2 + 2) / 16.0);
  // Multiplicative metrics scale the whole score.
  EXPECT_DOUBLE_EQ(CombineEpdms(Scores(0.5, 1, 0.5, 1, 1, 1, 1, 1), w), 0.25);
  EXPECT_EQ(CombineEpdms(Scores(1, 0, 1, 1, 1, 1, 1, 1), w), 0.0);
}

TEST(EgoProgress, NormalisedAgainstTheBetterOfReferenceAndCandidate) {
  EXPECT_DOUBLE_EQ(NormalizedProgress(20.0, 1.0, 40.0, 1.0, 5.0), 0.5);
  EXPECT_DOUBLE_EQ(NormalizedProgress(48.0, 1.0, 40.0, 1.0, 5.0), 1.0);
  // A reference failing a multiplicative metric does not count.
  EXPECT_DOUBLE_EQ(NormalizedProgress(20.0, 1.0, 40.0, 0.0, 5.0), 1.0);
  // A failing candidate is still normalised by the reference.
  EXPECT_DOUBLE_EQ(NormalizedProgress(10.0, 0.0, 40.0, 1.0, 5.0), 0.25);
  // Below the 5 m threshold everyone gets 1.
  EXPECT_DOUBLE_EQ(NormalizedProgress(1.0, 1.0, 4.0, 1.0, 5.0), 1.0);
}

TEST(HumanFilter, MetricsTheHumanFailsAreForgiven) {
  const EpdmsWeights w;
  const MetricScores candidate = Scores(0, 1, 0.5, 0, 0.8, 0, 1, 1, 0.0);
  const MetricScores human = Scores(0, 1, 1, 0, 1, 1, 1, 1);
  const MetricScores f = ApplyHumanFilter(candidate, human, w);
  EXPECT_EQ(f.nc, 1.0);   // human at fault too
  EXPECT_EQ(f.tlc, 1.0);  // human ran the red too
  EXPECT_EQ(f.ddc, 0.5);  // human passed DDC: not filtered
  EXPECT_EQ(f.ttc, 0.0);
  EXPECT_EQ(*f.ec, 0.0);  // EC is never filtered
  EXPECT_DOUBLE_EQ(f.epdms, 0.5 * (5 * 0.8 + 0 + 2 + 2 + 0) / 16.0);
  // A human scoring 0.5 on NC is not "exactly 0": no filtering.
  EXPECT_EQ(ApplyHumanFilter(candidate, Scores(0.5, 1, 1, 1, 1, 1, 1, 1), w).nc, 0.0);
}

TEST(ScoreScene, EgoProgressOfSlowAndFastCandidates) {
  SceneBuilder b(10.0);
  b.Candidates({StraightTrajectory(10.0), StraightTrajectory(5.0, 0.0), StraightTrajectory(12.0)});
  b.scene.ego.vx = 10.0;
  const SceneScores s = ScoreScene(b.scene, ScoreOptions{});
  ASSERT_EQ(s.candidates.size(), 3u);
  EXPECT_DOUBLE_EQ(s.candidates[0].ep, 1.0);
  EXPECT_GT(s.candidates[1].ep, 0.5);  // it starts at 10 m/s and the tracker lags
  EXPECT_LT(s.candidates[1].ep, 0.9);
  EXPECT_DOUBLE_EQ(s.candidates[2].ep, 1.0);
  EXPECT_TRUE(s.human_filter);
  EXPECT_FALSE(s.candidates[0].ec.has_value());
  EXPECT_DOUBLE_EQ(s.candidates[0].epdms, 1.0);
}

TEST(ScoreScene, HumanFilterForgivesWhatTheHumanCouldNotAvoid) {
  // A stopped car blocks the lane at 25 m; the human drove into it.
  SceneBuilder b(10.0);
  b.AddObject("blocker", ObjectType::kVehicle, 25.0, 0.0, 0.0, 0.0);
  b.Candidates({StraightTrajectory(10.0)});
  ScoreOptions on;
  EXPECT_EQ(ScoreScene(b.scene, on).candidates[0].nc, 1.0);
  ScoreOptions off;
  off.human_filter = false;
  EXPECT_EQ(ScoreScene(b.scene, off).candidates[0].nc, 0.0);
  // Synthetic scenes are never filtered.
  b.scene.kind = core::SceneKind::kSynthetic;
  const SceneScores syn = ScoreScene(b.scene, on);
  EXPECT_FALSE(syn.human_filter);
  EXPECT_EQ(syn.candidates[0].nc, 0.0);
}

TEST(ScoreScene, ResultsIdenticalWhateverTheThreadCount) {
  SceneBuilder b(9.0);
  b.WithJunction(30.0, 50.0).AddLight("j_c1", core::LightState::kRed);
  b.AddObject("lead", ObjectType::kVehicle, 40.0, 0.0, 0.0, 3.0);
  b.WithHistory(9.0);
  std::vector<core::Trajectory> trajs;
  for (int i = 0; i < 300; ++i) {
    const double v = 2.0 + 0.04 * i, dy = -4.0 + 0.027 * i;
    trajs.push_back(testing::LaneChangeTrajectory(v, dy, 1.0 + 0.01 * i));
  }
  b.Candidates(trajs);
  ScoreOptions one;
  one.threads = 1;
  ScoreOptions three;
  three.threads = 3;
  const SceneScores a = ScoreScene(b.scene, one), c = ScoreScene(b.scene, three);
  ASSERT_EQ(a.candidates.size(), c.candidates.size());
  int differing_scores = 0;
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].epdms, c.candidates[i].epdms) << i;
    EXPECT_EQ(a.candidates[i].nc, c.candidates[i].nc) << i;
    differing_scores += a.candidates[i].epdms != a.candidates[0].epdms;
  }
  EXPECT_GT(differing_scores, 10);  // the set is not trivially uniform
}

// Candidates given apart from the scene (the Python module's NumPy arrays)
// score as the scene's own; the previous frame pairs with its own view.
TEST(ScoreScene, CandidateViewsScoreAsTheScenesOwnCandidates) {
  SceneBuilder b(9.0);
  b.AddObject("lead", ObjectType::kVehicle, 40.0, 0.0, 0.0, 3.0);
  b.WithHistory(9.0);
  std::vector<core::Trajectory> trajs;
  for (int i = 0; i < 40; ++i) trajs.push_back(StraightTrajectory(1.0 + 0.5 * i));
  b.Candidates(trajs);
  const core::Scene scene = b.scene;
  core::Scene prev = b.scene;
  prev.token = "prev";
  ScoreOptions options;
  const SceneScores own = ScoreScene(scene, options, &prev);
  // The same poses in memory of the caller's; the scene's own set emptied.
  const std::vector<core::Pose2> poses = scene.candidates.poses;
  core::Scene bare = scene;
  bare.candidates = {};
  const CandidateView view{poses.data(), 40, scene.candidates.num_poses, 0.1};
  const SceneScores given =
      ScoreSceneVersions(bare, view, options, {MetricVersion::kEpdms}, &prev, &view).front();
  ASSERT_EQ(given.candidates.size(), 40u);
  for (size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(given.candidates[i].epdms, own.candidates[i].epdms) << i;
    EXPECT_EQ(given.candidates[i].ec, own.candidates[i].ec) << i;
  }
  // A view of another count than the previous frame's, or with a NaN, is refused.
  const CandidateView fewer{poses.data(), 39, view.num_poses, 0.1};
  EXPECT_THROW(ScoreSceneVersions(bare, view, options, {MetricVersion::kEpdms}, &prev, &fewer),
               core::InputError);
  std::vector<core::Pose2> bad = poses;
  bad[45].y = std::nan("");
  const CandidateView with_nan{bad.data(), 40, view.num_poses, 0.1};
  try {
    ScoreSceneVersions(bare, with_nan, options, {MetricVersion::kEpdms});
    FAIL() << "a NaN pose was scored";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("candidate 1, pose 5 is not finite"), std::string::npos)
        << e.what();
  }
}

TEST(ExtendedComfort, ConsistentPlansPassJerkyPairFails) {
  // Previous frame 0.5 s earlier at x = -5, same constant-speed plan.
  SceneBuilder prev(10.0);
  prev.scene.ego.pose.x = -5.0;
  prev.Candidates({StraightTrajectory(10.0), StraightTrajectory(10.0)});
  SceneBuilder now(10.0);
  now.Candidates({StraightTrajectory(10.0), StraightTrajectory(10.0, -3.5)});
  const SceneScores s = ScoreScene(now.scene, ScoreOptions{}, &prev.scene);
  ASSERT_TRUE(s.candidates[0].ec.has_value());
  EXPECT_EQ(*s.candidates[0].ec, 1.0);
  EXPECT_EQ(*s.candidates[1].ec, 0.0);
  EXPECT_DOUBLE_EQ(s.candidates[0].epdms, 1.0);
}

TEST(ExtendedComfort, WeavingPlanFailsYawRate) {
  SceneBuilder prev(8.0);
  prev.scene.ego.pose.x = -4.0;
  prev.Candidates({testing::LaneChangeTrajectory(8.0, 3.0, 2.0)});
  SceneBuilder now(8.0);
  now.Candidates({testing::LaneChangeTrajectory(8.0, -3.0, 2.0)});
  const SceneScores s = ScoreScene(now.scene, ScoreOptions{}, &prev.scene);
  EXPECT_EQ(*s.candidates[0].ec, 0.0);
}

TEST(ExtendedComfort, RejectsFramesTooFarApart) {
  TrackedStates a{};
  EXPECT_THROW(ExtendedComfort(a, a, EpdmsConfig{}, 0.6), core::ProgrammerError);
  EXPECT_THROW(ExtendedComfort(a, a, EpdmsConfig{}, 0.0), core::ProgrammerError);
}

TEST(ScoreScene, RefusesMissingReferenceAndMismatchedPrevious) {
  SceneBuilder b(10.0);
  b.Candidates({StraightTrajectory(10.0)});
  b.scene.pdm_closed.reset();
  try {
    ScoreScene(b.scene, ScoreOptions{});
    FAIL() << "expected an error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pdm_closed"), std::string::npos) << e.what();
  }
  SceneBuilder c(10.0);
  c.Candidates({StraightTrajectory(10.0)});
  SceneBuilder p(10.0);
  p.Candidates({StraightTrajectory(10.0), StraightTrajectory(9.0)});
  EXPECT_THROW(ScoreScene(c.scene, ScoreOptions{}, &p.scene), core::InputError);
  SceneBuilder no_human(10.0);
  no_human.Candidates({StraightTrajectory(10.0)});
  no_human.scene.human.reset();
  EXPECT_THROW(ScoreScene(no_human.scene, ScoreOptions{}), core::InputError);
}

TEST(Round8, RoundHalfEvenMatchesNearbyint) {
  for (double v : {0.5, 1.5, 2.5, -0.5, -1.5, -2.5, 0.49999999999999994, 3.7, -3.7, 1e15 + 0.5,
                   -0.3, 4503599627370497.0, 1e300})
    EXPECT_EQ(RoundHalfEven(v), std::nearbyint(v)) << v;
  EXPECT_TRUE(std::signbit(RoundHalfEven(-0.3)));
  EXPECT_TRUE(std::isnan(RoundHalfEven(NAN)));
}

TEST(Round8, MatchesNumpyRoundHalfToEven) {
  EXPECT_EQ(Round8(0.123456785), std::nearbyint(0.123456785 * 1e8) / 1e8);
  EXPECT_EQ(Round8(2.5e-8), 2e-8);  // half to even
  EXPECT_EQ(Round8(-1.234567891), -1.23456789);
}

}  // namespace
}  // namespace gtrs::metrics

namespace gtrs::metrics {
namespace {

TEST(HistoryComfort, AcceptsLongDenseHistories) {
  // 4 s of history at 10 Hz: 40 past samples plus 41 tracked states.
  testing::SceneBuilder b(10.0);
  b.scene.history.clear();
  for (int k = -40; k <= 0; ++k)
    b.scene.history.push_back({0.1 * k, {1.0 * k, 0.0, 0.0}, 10.0, 0.0, 0.0, 0.0});
  b.Candidates({testing::StraightTrajectory(10.0), testing::StraightTrajectory(10.0, -6.0)});
  const SceneScores s = ScoreScene(b.scene, ScoreOptions{});
  EXPECT_EQ(s.candidates[0].hc, 1.0);
  EXPECT_EQ(s.candidates[1].hc, 0.0);
}

TEST(ParallelFor, VisitsEveryIndexOnceAndPropagatesErrors) {
  std::vector<int> hits(1000, 0);
  ParallelFor(1000, 2, [&](int i) { ++hits[i]; });
  for (int h : hits) EXPECT_EQ(h, 1);
  EXPECT_THROW(ParallelFor(1000, 2,
                           [&](int i) {
                             if (i == 517) throw std::runtime_error("candidate 517");
                           }),
               std::runtime_error);
}

}  // namespace
}  // namespace gtrs::metrics

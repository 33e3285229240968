#include "metrics/route_centerline.h"

#include <gtest/gtest.h>

#include "metrics/epdms.h"
#include "tests/support/scene_builder.h"

namespace gtrs::metrics {
namespace {

using testing::SceneBuilder;

TEST(RouteCenterline, FollowsTheEgoLane) {
  SceneBuilder b(10.0);
  const RouteCenterline c = BuildRouteCenterline(b.scene);
  ASSERT_EQ(c.lanes, std::vector<std::string>{"e1_0"});
  EXPECT_TRUE(c.reached_target);
  EXPECT_NEAR(c.path.length(), 400.0, 1e-9);
  EXPECT_NEAR(c.path.Interpolate(150.0).x, 50.0, 1e-9);
  EXPECT_NEAR(c.path.Interpolate(150.0).y, 0.0, 1e-9);
  // Starting in the left lane picks that lane.
  b.scene.ego.pose.y = 3.5;
  EXPECT_EQ(BuildRouteCenterline(b.scene).lanes, std::vector<std::string>{"e1_1"});
}

TEST(RouteCenterline, ThroughAJunctionAlongTheRoute) {
  SceneBuilder b(10.0);
  b.WithJunction(30.0, 50.0);
  const RouteCenterline c = BuildRouteCenterline(b.scene);
  EXPECT_EQ(c.lanes, (std::vector<std::string>{"e1_0", "j_c0", "e3_0"}));
  EXPECT_TRUE(c.reached_target);
  // Without the way out, the path ends at the deepest lane reached.
  b.scene.map.lanes[4].successors.clear();  // j_c0 -> e3_0 removed
  const RouteCenterline cut = BuildRouteCenterline(b.scene);
  EXPECT_FALSE(cut.reached_target);
  EXPECT_EQ(cut.lanes, (std::vector<std::string>{"e1_0", "j_c0"}));
}

TEST(RouteCenterline, AScoreWithoutACenterlineBuildsItFromTheRoute) {
  // A scene file may leave route.centerline out: the engine builds it as
  // PDM-Closed does, so the scores equal those with the built line given.
  SceneBuilder b(10.0);
  b.WithJunction(30.0, 50.0);
  b.Candidates({testing::StraightTrajectory(10.0), testing::StraightTrajectory(4.0, 0.0, 1.0)});
  ScoreOptions options;
  options.human_filter = false;
  core::Scene without = b.scene;
  without.route.centerline.clear();
  core::Scene with = b.scene;
  with.route.centerline = BuildRouteCenterline(b.scene).path.poses();
  const SceneScores a = ScoreScene(without, options), c = ScoreScene(with, options);
  ASSERT_EQ(a.candidates.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(a.candidates[i].ep, c.candidates[i].ep) << i;
    EXPECT_EQ(a.candidates[i].lk, c.candidates[i].lk) << i;
    EXPECT_EQ(a.candidates[i].epdms, c.candidates[i].epdms) << i;
  }
  EXPECT_GT(a.reference.progress_m, 15.0);
}

}  // namespace
}  // namespace gtrs::metrics

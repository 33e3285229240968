// The camera renderer, rig, BEV raster and sensor rig on hand-built scenes
// (tests/support/scene_builder.h: a straight two-lane road along +x).

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/error.h"
#include "sim/render/bev.h"
#include "sim/render/camera_rig.h"
#include "sim/render/cv_mat.h"
#include "sim/render/renderer.h"
#include "sim/render/scene_layout.h"
#include "sim/render/sensors.h"
#include "tests/support/scene_builder.h"

namespace gtrs::render {
namespace {

using testing::SceneBuilder;

// Centroid (x) of the pixels that differ between two renders; -1 if none.
double ChangedCentroidX(const core::Image& a, const core::Image& b, int* changed = nullptr) {
  double sum = 0.0;
  int n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const uint8_t *p = a.pixel(x, y), *q = b.pixel(x, y);
      if (std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > 30) sum += x, ++n;
    }
  if (changed) *changed = n;
  return n == 0 ? -1.0 : sum / n;
}

int CountPixels(const core::Image& im, bool (*pred)(const uint8_t*)) {
  int n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += pred(im.pixel(x, y));
  return n;
}

class RenderTest : public ::testing::Test {
 protected:
  Renderer renderer_;
  ViewOptions options_;
  core::Image Front(const core::Scene& s) {
    return renderer_.Stitched(s, StitchedView::kFront, options_);
  }
};

TEST_F(RenderTest, ImageIsNotBlank) {
  SceneBuilder b;
  const core::Image im = Front(b.scene);
  ASSERT_EQ(im.width, 512);
  ASSERT_EQ(im.height, 128);
  std::set<int> colours;
  for (int y = 0; y < im.height; y += 2)
    for (int x = 0; x < im.width; x += 2) {
      const uint8_t* p = im.pixel(x, y);
      colours.insert((p[0] >> 4) << 8 | (p[1] >> 4) << 4 | (p[2] >> 4));
    }
  EXPECT_GT(colours.size(), 8u);
  // Sky on top (blue above red), road or grass below.
  const uint8_t* top = im.pixel(256, 2);
  EXPECT_GT(top[2], top[0]);
  const uint8_t* bottom = im.pixel(256, 125);
  EXPECT_LT(bottom[2], 160);
}

TEST_F(RenderTest, VehicleAheadLandsInTheMiddleAndOneLeftInTheLeftPart) {
  SceneBuilder empty;
  const core::Image base = Front(empty.scene);
  SceneBuilder ahead;
  ahead.AddObject("car", core::ObjectType::kVehicle, 20.0, 0.0, 0.0, 0.0);
  int changed = 0;
  const double x_ahead = ChangedCentroidX(base, Front(ahead.scene), &changed);
  EXPECT_GT(changed, 50);
  EXPECT_NEAR(x_ahead, 256.0, 8.0);

  SceneBuilder left;
  left.AddObject("car", core::ObjectType::kVehicle, 12.0, 13.0, 0.0, 0.0);
  const double x_left = ChangedCentroidX(base, Front(left.scene));
  // The front-left camera's crop is the left 1088/4096 of the image.
  EXPECT_GT(x_left, 0.0);
  EXPECT_LT(x_left, 512.0 * 1088.0 / 4096.0);

  SceneBuilder right;
  right.AddObject("car", core::ObjectType::kVehicle, 12.0, -13.0, 0.0, 0.0);
  EXPECT_GT(ChangedCentroidX(base, Front(right.scene)), 512.0 * 3008.0 / 4096.0);
}

TEST_F(RenderTest, PositiveRotationMovesTheWorldRight) {
  SceneBuilder empty, ahead;
  ahead.AddObject("car", core::ObjectType::kVehicle, 25.0, 0.0, 0.0, 0.0);
  options_.perturbation.yaw_deg = 8.0;
  const double x = ChangedCentroidX(Front(empty.scene), Front(ahead.scene));
  // Where the car's centre projects in the rotated front camera, in
  // stitched pixels: the centre camera spans [1088, 3008) of 4096.
  const Camera& f0 = FindCamera(renderer_.rig(), "CAM_F0");
  const CameraPose pose =
      CameraPoseInWorld(CameraPoseInEgo(f0, options_.perturbation), ahead.scene.ego.pose,
                        {ahead.scene.ego.pose.x, ahead.scene.ego.pose.y});
  const double centre[3] = {25.0, 0.0, 0.8};
  double u = 0, v = 0;
  ASSERT_TRUE(ProjectToPixel(f0, pose, centre, &u, &v));
  EXPECT_GT(u, f0.cx + 100.0);  // right of the principal point
  EXPECT_NEAR(x, (1088.0 + u) * 512.0 / 4096.0, 6.0);
}

TEST_F(RenderTest, LightsShowTheirColours) {
  auto red = [](const uint8_t* p) { return p[0] > 200 && p[1] < 90 && p[2] < 90; };
  auto green = [](const uint8_t* p) { return p[1] > 190 && p[0] < 90 && p[2] < 150; };
  options_.width = 1024, options_.height = 256;
  SceneBuilder r, g;
  r.WithJunction(25.0, 45.0).AddLight("j_c0", core::LightState::kRed);
  g.WithJunction(25.0, 45.0).AddLight("j_c0", core::LightState::kGreen);
  const core::Image ri = Front(r.scene), gi = Front(g.scene);
  EXPECT_GT(CountPixels(ri, red), 2);
  EXPECT_EQ(CountPixels(ri, green), 0);
  EXPECT_GT(CountPixels(gi, green), 2);
  EXPECT_EQ(CountPixels(gi, red), 0);
}

TEST_F(RenderTest, SameSnapshotSamePixels) {
  SceneBuilder b;
  b.WithJunction(30.0, 50.0).AddLight("j_c0", core::LightState::kGreen);
  b.AddObject("car", core::ObjectType::kVehicle, 15.0, 3.5, 0.0, 5.0);
  b.AddObject("walker", core::ObjectType::kPedestrian, 28.0, -3.0, 1.5, 0.0, 0.0, 0.5, 0.5);
  const core::Image a = Front(b.scene);
  EXPECT_EQ(a, Front(b.scene));
  Renderer other;
  EXPECT_EQ(a, other.Stitched(b.scene, StitchedView::kFront, options_));
}

TEST_F(RenderTest, FrontAndBackDiffer_AndPaperResolutionWorks) {
  SceneBuilder b;
  b.AddObject("behind", core::ObjectType::kVehicle, -15.0, 0.0, 0.0, 0.0);
  auto [front, back] = renderer_.FrontAndBack(b.scene, options_);
  EXPECT_NE(front, back);
  SceneBuilder empty;
  // The car behind shows in the middle of the back view.
  EXPECT_NEAR(
      ChangedCentroidX(renderer_.Stitched(empty.scene, StitchedView::kBack, options_), back), 256.0,
      8.0);
  options_.width = 2048, options_.height = 512, options_.supersample = 1;
  const core::Image big = Front(b.scene);
  EXPECT_EQ(big.width, 2048);
  EXPECT_EQ(big.height, 512);
}

TEST_F(RenderTest, BadSizesAreRefused) {
  SceneBuilder b;
  options_.width = 0;
  EXPECT_THROW(Front(b.scene), core::InputError);
  options_.width = 512, options_.supersample = 9;
  EXPECT_THROW(Front(b.scene), core::InputError);
  EXPECT_THROW(FindCamera(renderer_.rig(), "CAM_X9"), core::InputError);
}

TEST_F(RenderTest, ViewsAsMatAndAsChwFloats) {
  SceneBuilder b;
  core::Image im = Front(b.scene);
  cv::Mat m = AsMat(im);
  ASSERT_EQ(m.rows, 128);
  ASSERT_EQ(m.cols, 512);
  EXPECT_EQ(m.data, im.rgb.data());  // shared, not copied
  const std::vector<float> chw = core::ToChwFloat(im);
  ASSERT_EQ(chw.size(), 3u * 128 * 512);
  const int x = 100, y = 20;
  for (int c = 0; c < 3; ++c)
    EXPECT_FLOAT_EQ(chw[c * 128 * 512 + y * 512 + x], m.at<cv::Vec3b>(y, x)[c] / 255.0f);
  for (float v : chw) ASSERT_TRUE(v >= 0.0f && v <= 1.0f);
}

TEST(BevTest, DiagnosticPathsAreDrawnInTheRigFrame) {
  SceneBuilder b;
  b.scene.ego.pose = {50.0, 20.0, M_PI / 2};  // facing north: north is up in the raster
  core::Image img = ColorizeBev(RasterizeBev(b.scene, {}));
  const core::Image before = img;
  // A path 10 m north of the ego, from 10 m west to 10 m east of it.
  DrawBevPaths(b.scene, {}, {{{{40.0, 30.0}, {60.0, 30.0}}, 255, 150, 0}}, &img);
  const uint8_t* on = img.pixel(64, 64 - 20);  // 10 m ahead at 0.5 m/px
  EXPECT_EQ(on[0], 255);
  EXPECT_EQ(on[1], 150);
  EXPECT_EQ(on[2], 0);
  EXPECT_EQ(img.pixel(64, 64 + 20)[0], before.pixel(64, 64 + 20)[0]);  // behind: untouched
  core::Image small(64, 64);
  EXPECT_THROW(DrawBevPaths(b.scene, {}, {}, &small), core::InputError);
}

TEST(BevTest, EgoLaneIsDrivableAndObjectsAreMarked) {
  SceneBuilder b;
  b.AddObject("car", core::ObjectType::kVehicle, 15.0, 3.5, 0.0, 0.0);
  b.AddObject("walker", core::ObjectType::kPedestrian, 10.0, -12.0, 0.0, 0.0, 0.0, 0.8, 0.8);
  const core::LabelImage bev = RasterizeBev(b.scene, {});
  ASSERT_EQ(bev.width, 128);
  // Pixel of ego-frame point (x forward, y left): ego at the centre, x up.
  auto at = [&](double x, double y) { return bev.at(int(64 - y / 0.5), int(64 - x / 0.5)); };
  EXPECT_EQ(at(10.0, 0.0), kBevDrivable);   // the ego's lane ahead
  EXPECT_EQ(at(-10.0, 0.0), kBevDrivable);  // and behind
  EXPECT_EQ(at(1.5, 0.0), kBevEgo);
  EXPECT_EQ(at(15.0, 3.5), kBevVehicle);
  EXPECT_EQ(at(10.0, -12.0), kBevPedestrian);
  EXPECT_EQ(at(0.0, -20.0), kBevBackground);  // off the road
  // The lane divider at y = 1.75 is painted somewhere along x.
  int marks = 0;
  for (double x = -30; x < 30; x += 0.5)
    marks += at(x, 1.75) == kBevMarking || at(x, 1.5) == kBevMarking;
  EXPECT_GT(marks, 5);
  // Rotated with the rig: the car ahead-left moves to the right of "up".
  const core::LabelImage turned = RasterizeBev(b.scene, {128, 0.5, 30.0});
  const core::Vec2 p{15.0 * std::cos(-M_PI / 6) - 3.5 * std::sin(-M_PI / 6),
                     15.0 * std::sin(-M_PI / 6) + 3.5 * std::cos(-M_PI / 6)};
  EXPECT_EQ(turned.at(int(64 - p.y / 0.5), int(64 - p.x / 0.5)), kBevVehicle);
  EXPECT_EQ(ColorizeBev(bev).width, 128);
}

TEST(LayoutTest, MarkingsSolidOutsideDashedBetweenLanes) {
  SceneBuilder b;
  const std::vector<Marking> marks = LaneMarkings(b.scene.map);
  int dashed = 0;
  for (const Marking& m : marks) dashed += m.dashed;
  EXPECT_EQ(marks.size(), 5u);  // e1: right, divider, left; e2: both sides
  EXPECT_EQ(dashed, 1);
  for (const Marking& m : marks)
    if (m.dashed) {
      EXPECT_NEAR(m.line.front().y, 1.75, 1e-9);
      EXPECT_GT(MarkingPieces(m).size(), 30u);  // 400 m of 3-m dashes every 9 m
    }
}

TEST(LayoutTest, BuildingsStayOffTheRoad) {
  SceneBuilder b;
  const std::vector<Building> buildings = Buildings(b.scene.map, {0.0, 0.0}, 100.0);
  EXPECT_GT(buildings.size(), 3u);
  for (const Building& bd : buildings) {
    const core::Quad q = core::BoxCorners(bd.center, 0.0, 0.5 * bd.length, 0.5 * bd.width);
    for (const core::Lane& l : b.scene.map.lanes)
      EXPECT_FALSE(core::QuadIntersectsPolygon(q, l.polygon));
  }
  // World-fixed: the same buildings seen from 10 m further on.
  const auto later = Buildings(b.scene.map, {10.0, 0.0}, 100.0);
  int shared = 0;
  for (const Building& x : buildings)
    for (const Building& y : later) shared += x.center.x == y.center.x && x.center.y == y.center.y;
  EXPECT_GT(shared, static_cast<int>(buildings.size()) / 2);
}

TEST(RigTest, ProjectionAndPerturbation) {
  const std::vector<Camera> rig = NavsimRig();
  ASSERT_EQ(rig.size(), 8u);
  const Camera& f0 = FindCamera(rig, "CAM_F0");
  const CameraPose pose = CameraPoseInEgo(f0, {});
  const double ahead[3] = {50.0, 0.0, f0.z};
  double u, v;
  ASSERT_TRUE(ProjectToPixel(f0, pose, ahead, &u, &v));
  EXPECT_NEAR(u, f0.cx, 1e-9);
  EXPECT_NEAR(v, f0.cy, 1e-9);
  const double behind[3] = {-5.0, 0.0, 1.0};
  EXPECT_FALSE(ProjectToPixel(f0, pose, behind, &u, &v));
  // Pitching up moves a point at the horizon down in the image.
  RigPerturbation up;
  up.pitch_deg = 5.0;
  ASSERT_TRUE(ProjectToPixel(f0, CameraPoseInEgo(f0, up), ahead, &u, &v));
  EXPECT_GT(v, f0.cy + 100.0);
  // Rolling the left side up turns the horizon: a point ahead-left goes down.
  RigPerturbation roll;
  roll.roll_deg = 5.0;
  const double left_far[3] = {50.0, 10.0, f0.z};
  double u0, v0;
  ProjectToPixel(f0, pose, left_far, &u0, &v0);
  ASSERT_TRUE(ProjectToPixel(f0, CameraPoseInEgo(f0, roll), left_far, &u, &v));
  EXPECT_GT(v, v0 + 10.0);
}

TEST(SensorRigTest, StageSpecsApplyAndRepeat) {
  SceneBuilder b;
  SensorOptions o;
  o.stage2 = ParseDegradeSpec("synthetic,seed=3");
  SensorRig rig(o);
  const core::CameraViews clean = rig.Render(b.scene, false);
  const core::CameraViews degraded = rig.Render(b.scene, true);
  EXPECT_EQ(clean.front.width, degraded.front.width);
  EXPECT_NE(clean.front, degraded.front);
  EXPECT_EQ(clean.bev, degraded.bev);
  SensorRig again(o);
  EXPECT_EQ(again.Render(b.scene, true).front, degraded.front);
  EXPECT_EQ(again.Render(b.scene, true).back, degraded.back);
}

}  // namespace
}  // namespace gtrs::render

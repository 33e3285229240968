#include "sim/render/bev.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "sim/render/scene_layout.h"

namespace gtrs::render {

namespace {

constexpr int kShift = 4;  // OpenCV fixed-point bits: sub-pixel polygon corners

class Painter {
 public:
  Painter(const core::Scene& scene, const BevOptions& o, cv::Mat* canvas)
      : canvas_(canvas), options_(o) {
    const double yaw = scene.ego.pose.heading + o.yaw_deg * M_PI / 180.0;
    c_ = std::cos(yaw), s_ = std::sin(yaw);
    origin_ = {scene.ego.pose.x, scene.ego.pose.y};
  }

  cv::Point ToPixel(core::Vec2 p) const {
    const core::Vec2 d = p - origin_;
    const double x = c_ * d.x + s_ * d.y, y = -s_ * d.x + c_ * d.y;  // rig frame: x forward, y left
    const double half = 0.5 * options_.size_px;
    return {static_cast<int>(std::lround((half - y / options_.resolution_m) * (1 << kShift))),
            static_cast<int>(std::lround((half - x / options_.resolution_m) * (1 << kShift)))};
  }

  void Fill(const std::vector<core::Vec2>& ring, uint8_t label) {
    if (ring.size() < 3) return;
    std::vector<cv::Point> pts;
    pts.reserve(ring.size());
    for (const core::Vec2& p : ring) pts.push_back(ToPixel(p));
    const cv::Point* data = pts.data();
    const int n = static_cast<int>(pts.size());
    cv::fillPoly(*canvas_, &data, &n, 1, cv::Scalar(label), cv::LINE_8, kShift);
  }

  void Line(const std::vector<core::Vec2>& line, uint8_t label) { Line(line, cv::Scalar(label)); }
  void Line(const std::vector<core::Vec2>& line, const cv::Scalar& colour) {
    for (size_t i = 1; i < line.size(); ++i)
      cv::line(*canvas_, ToPixel(line[i - 1]), ToPixel(line[i]), colour, 1, cv::LINE_8, kShift);
  }

  void Box(core::Vec2 centre, double heading, double length, double width, uint8_t label) {
    const core::Quad q = core::BoxCorners(centre, heading, 0.5 * length, 0.5 * width);
    Fill({q.begin(), q.end()}, label);
  }

 private:
  cv::Mat* canvas_;
  BevOptions options_;
  double c_ = 1.0, s_ = 0.0;
  core::Vec2 origin_;
};

}  // namespace

core::LabelImage RasterizeBev(const core::Scene& scene, const BevOptions& options) {
  core::Require(options.size_px >= 8 && options.size_px <= 4096, "bev options",
                "size " + std::to_string(options.size_px) + " px is outside 8 ... 4096");
  core::Require(options.resolution_m > 0.0 && std::isfinite(options.resolution_m), "bev options",
                "resolution must be a positive number of metres per pixel");
  core::LabelImage out;
  out.width = out.height = options.size_px;
  out.resolution_m = options.resolution_m;
  out.labels.assign(static_cast<size_t>(out.width) * out.height, kBevBackground);
  cv::Mat canvas(out.height, out.width, CV_8UC1, out.labels.data());
  Painter paint(scene, options, &canvas);
  const core::Map& map = scene.map;
  for (const core::Lane& l : map.lanes) paint.Fill(l.polygon.ring, kBevDrivable);
  for (const core::Roadblock& r : map.roadblocks) paint.Fill(r.polygon.ring, kBevDrivable);
  for (const auto* areas : {&map.intersections, &map.carparks, &map.drivable_areas})
    for (const core::Area& a : *areas) paint.Fill(a.polygon.ring, kBevDrivable);
  for (const core::Area& a : map.crosswalks) paint.Fill(a.polygon.ring, kBevCrosswalk);
  for (const Marking& m : LaneMarkings(map))
    for (const auto& piece : MarkingPieces(m)) paint.Line(piece, kBevMarking);
  for (const ObjectNow& o : ObjectsNow(scene)) {
    static const uint8_t kLabel[] = {kBevVehicle, kBevPedestrian, kBevCyclist, kBevStatic};
    paint.Box({o.pose.x, o.pose.y}, o.pose.heading, o.object->length, o.object->width,
              kLabel[static_cast<int>(o.object->type)]);
  }
  const core::VehicleParams& v = scene.ego.vehicle;
  const core::Pose2& e = scene.ego.pose;
  const double d = v.rear_axle_to_center();
  paint.Box({e.x + d * std::cos(e.heading), e.y + d * std::sin(e.heading)}, e.heading,
            v.front_length + v.rear_length, v.width, kBevEgo);
  return out;
}

core::Image ColorizeBev(const core::LabelImage& bev) {
  static const uint8_t kColours[kBevNumClasses][3] = {
      {28, 28, 30},   {96, 96, 104}, {200, 200, 120}, {240, 240, 240}, {230, 120, 30},
      {60, 130, 230}, {230, 60, 60}, {200, 80, 220},  {60, 220, 90}};
  core::Image out(bev.width, bev.height);
  for (size_t i = 0; i < bev.labels.size(); ++i) {
    const uint8_t* c = kColours[bev.labels[i] < kBevNumClasses ? bev.labels[i] : 0];
    std::copy(c, c + 3, out.rgb.data() + i * 3);
  }
  return out;
}

void DrawBevPaths(const core::Scene& scene, const BevOptions& options,
                  const std::vector<BevPath>& paths, core::Image* colour_bev) {
  core::Require(colour_bev->width == options.size_px && colour_bev->height == options.size_px,
                "bev paths",
                "the image is " + std::to_string(colour_bev->width) + " x " +
                    std::to_string(colour_bev->height) + " px, the raster options " +
                    std::to_string(options.size_px) + " px");
  cv::Mat canvas(colour_bev->height, colour_bev->width, CV_8UC3, colour_bev->rgb.data());
  Painter paint(scene, options, &canvas);
  for (const BevPath& p : paths) paint.Line(p.points, cv::Scalar(p.r, p.g, p.b));
}

}  // namespace gtrs::render

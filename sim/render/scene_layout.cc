#include "sim/render/scene_layout.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "core/random.h"

namespace gtrs::render {

namespace {

using core::Vec2;

double RingArea(const std::vector<Vec2>& ring) {
  double a = 0.0;
  for (size_t i = 0, n = ring.size(); i < n; ++i) a += core::Cross(ring[i], ring[(i + 1) % n]);
  return 0.5 * std::abs(a);
}

double LineLength(const std::vector<Vec2>& line) {
  double l = 0.0;
  for (size_t i = 1; i < line.size(); ++i) l += core::Norm(line[i] - line[i - 1]);
  return l;
}

// Unit normal to the left of the polyline at vertex i (mean of the adjacent
// segments' normals).
Vec2 LeftNormal(const std::vector<Vec2>& line, size_t i) {
  Vec2 d{0.0, 0.0};
  if (i > 0) d = d + (line[i] - line[i - 1]);
  if (i + 1 < line.size()) d = d + (line[i + 1] - line[i]);
  const double n = core::Norm(d);
  if (n < 1e-9) return {0.0, 1.0};
  return {-d.y / n, d.x / n};
}

std::vector<Vec2> Offset(const std::vector<Vec2>& line, double left_m) {
  std::vector<Vec2> out;
  out.reserve(line.size());
  for (size_t i = 0; i < line.size(); ++i) out.push_back(line[i] + left_m * LeftNormal(line, i));
  return out;
}

Vec2 PointAt(const std::vector<Vec2>& line, double s) {
  for (size_t i = 1; i < line.size(); ++i) {
    const double l = core::Norm(line[i] - line[i - 1]);
    if (s <= l || i + 1 == line.size()) {
      const double f = l > 0.0 ? std::clamp(s / l, 0.0, 1.0) : 0.0;
      return line[i - 1] + f * (line[i] - line[i - 1]);
    }
    s -= l;
  }
  return line.front();
}

bool InsideAny(const std::vector<const core::Lane*>& lanes, const core::Lane* self, Vec2 p) {
  for (const core::Lane* l : lanes)
    if (l != self && l->polygon.box.Contains(p) && core::PolygonContainsStrict(l->polygon, p))
      return true;
  return false;
}

}  // namespace

uint64_t Mix64(uint64_t x) { return core::SplitMix64(x); }

uint64_t HashString(const std::string& text) {
  uint64_t h = 0xCBF29CE484222325ull;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001B3ull;
  return Mix64(h);
}

std::vector<ObjectNow> ObjectsNow(const core::Scene& scene) {
  std::vector<ObjectNow> out;
  out.reserve(scene.objects.size());
  for (const core::SceneObject& o : scene.objects) {
    if (o.states.empty()) continue;
    const core::ObjectState* best = &o.states.front();
    for (const core::ObjectState& s : o.states)
      if (std::abs(s.t) < std::abs(best->t)) best = &s;
    out.push_back({&o, best->pose});
  }
  return out;
}

core::LightState LightNow(const core::TrafficLight& light) {
  core::LightState state = core::LightState::kUnknown;
  for (const auto& e : light.states)
    if (e.t <= 1e-9) state = e.state;
  return state;
}

std::vector<Marking> LaneMarkings(const core::Map& map) {
  std::map<std::string, std::vector<const core::Lane*>> by_roadblock;
  for (const core::Lane& l : map.lanes)
    if (!l.connector && l.centerline.size() >= 2) by_roadblock[l.roadblock].push_back(&l);
  std::vector<Marking> out;
  for (const auto& [roadblock, lanes] : by_roadblock) {
    for (const core::Lane* lane : lanes) {
      const double length = LineLength(lane->centerline);
      if (length < 0.5) continue;
      const double half = 0.5 * RingArea(lane->polygon.ring) / length;
      for (const double side : {-1.0, 1.0}) {  // right boundary, then left
        std::vector<Vec2> boundary = Offset(lane->centerline, side * half);
        // A neighbour just beyond the boundary's middle makes it a lane divider.
        const double s_mid = 0.5 * length;
        const Vec2 mid = PointAt(lane->centerline, s_mid);
        size_t seg = 0;
        for (double s = 0.0; seg + 1 < lane->centerline.size(); ++seg) {
          s += core::Norm(lane->centerline[seg + 1] - lane->centerline[seg]);
          if (s >= s_mid) break;
        }
        const Vec2 probe = mid + (side * (half + 0.5)) * LeftNormal(lane->centerline, seg);
        const bool divider = InsideAny(lanes, lane, probe);
        if (side > 0.0 && divider) continue;  // the left neighbour draws it as its right boundary
        out.push_back({std::move(boundary), divider});
      }
    }
  }
  return out;
}

std::vector<std::vector<Vec2>> MarkingPieces(const Marking& marking) {
  if (!marking.dashed) return {marking.line};
  std::vector<std::vector<Vec2>> pieces;
  const double length = LineLength(marking.line);
  // Dashes start one gap in, so that they never touch the junction's edge.
  for (double s = kGapM * 0.5; s + 0.5 < length; s += kDashM + kGapM) {
    const double e = std::min(s + kDashM, length);
    std::vector<Vec2> piece{PointAt(marking.line, s)};
    double acc = 0.0;
    for (size_t i = 1; i < marking.line.size(); ++i) {
      acc += core::Norm(marking.line[i] - marking.line[i - 1]);
      if (acc > s && acc < e) piece.push_back(marking.line[i]);
    }
    piece.push_back(PointAt(marking.line, e));
    pieces.push_back(std::move(piece));
  }
  return pieces;
}

std::vector<LightHead> LightHeads(const core::Scene& scene) {
  std::unordered_map<std::string, const core::Lane*> lane_by_id;
  for (const core::Lane& l : scene.map.lanes) lane_by_id[l.id] = &l;
  std::unordered_map<std::string, const core::Lane*> incoming;  // connector -> the lane before it
  for (const core::Lane& l : scene.map.lanes)
    for (const std::string& s : l.successors) incoming.emplace(s, &l);
  std::unordered_map<std::string, const core::Roadblock*> roadblock_by_id;
  for (const core::Roadblock& r : scene.map.roadblocks) roadblock_by_id[r.id] = &r;

  struct Entry {
    const core::TrafficLight* light;
    const core::Lane* connector;
    double turn;  // heading change through the connector: left turns first
  };
  // Connectors from one incoming lane start at one point: their heads hang
  // side by side over it, left turns on the left.
  std::map<std::pair<int64_t, int64_t>, std::vector<Entry>> groups;
  for (const core::TrafficLight& light : scene.traffic_lights) {
    auto it = lane_by_id.find(light.lane);
    if (it == lane_by_id.end() || it->second->centerline.size() < 2) continue;
    const auto& c = it->second->centerline;
    const double h0 = std::atan2(c[1].y - c[0].y, c[1].x - c[0].x);
    const double h1 = std::atan2(c.back().y - c[c.size() - 2].y, c.back().x - c[c.size() - 2].x);
    groups[{std::llround(c[0].x * 10.0), std::llround(c[0].y * 10.0)}].push_back(
        {&light, it->second, core::NormalizeAngle(h1 - h0)});
  }
  std::vector<LightHead> out;
  for (auto& [key, entries] : groups) {
    std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
      return a.turn != b.turn ? a.turn > b.turn : a.light->lane < b.light->lane;
    });
    const auto& c = entries.front().connector->centerline;
    const Vec2 start = c[0];
    const Vec2 dir = (1.0 / std::max(1e-9, core::Norm(c[1] - c[0]))) * (c[1] - c[0]);
    const Vec2 right{dir.y, -dir.x};
    // The pole stands just right of the approach's roadblock.
    double reach = 2.5;
    auto in = incoming.find(entries.front().connector->id);
    if (in != incoming.end()) {
      auto rb = roadblock_by_id.find(in->second->roadblock);
      if (rb != roadblock_by_id.end()) {
        const Vec2 back = start - 1.0 * dir;
        reach = 0.5;
        while (reach < 25.0 &&
               core::PolygonContainsStrict(rb->second->polygon, back + reach * right))
          reach += 0.5;
        reach += 0.8;
      }
    }
    const double n = static_cast<double>(entries.size());
    for (size_t k = 0; k < entries.size(); ++k) {
      LightHead head;
      head.position = start + (0.55 * (static_cast<double>(k) - 0.5 * (n - 1.0))) * right;
      head.facing = std::atan2(-dir.y, -dir.x);
      head.state = LightNow(*entries[k].light);
      head.pole = start + reach * right;
      out.push_back(head);
    }
  }
  return out;
}

std::vector<Building> Buildings(const core::Map& map, Vec2 ego, double radius_m) {
  constexpr double kCell = 22.0, kClear = 2.5, kNearRoad = 40.0;
  static const uint8_t kFacades[][3] = {{196, 180, 150}, {170, 170, 168}, {160, 100, 80},
                                        {215, 210, 200}, {140, 150, 160}, {185, 160, 120}};
  std::vector<const core::Polygon*> surfaces;
  for (const core::Lane& l : map.lanes) surfaces.push_back(&l.polygon);
  for (const core::Roadblock& r : map.roadblocks) surfaces.push_back(&r.polygon);
  for (const auto* areas :
       {&map.intersections, &map.carparks, &map.drivable_areas, &map.crosswalks})
    for (const core::Area& a : *areas) surfaces.push_back(&a.polygon);

  std::vector<Building> out;
  const double keep = radius_m - 12.0;
  const int64_t x0 = static_cast<int64_t>(std::floor((ego.x - keep) / kCell));
  const int64_t x1 = static_cast<int64_t>(std::floor((ego.x + keep) / kCell));
  const int64_t y0 = static_cast<int64_t>(std::floor((ego.y - keep) / kCell));
  const int64_t y1 = static_cast<int64_t>(std::floor((ego.y + keep) / kCell));
  for (int64_t ix = x0; ix <= x1; ++ix) {
    for (int64_t iy = y0; iy <= y1; ++iy) {
      uint64_t h = Mix64(Mix64(static_cast<uint64_t>(ix)) ^
                         static_cast<uint64_t>(iy) * 0x9E3779B97F4A7C15ull);
      auto unit = [&h] {
        h = Mix64(h);
        return static_cast<double>(h >> 11) * 0x1.0p-53;
      };
      Building b;
      b.length = 8.0 + 10.0 * unit();
      b.width = 8.0 + 10.0 * unit();
      b.height = 5.0 + 17.0 * unit();
      b.center = {(ix + 0.5) * kCell + (unit() - 0.5) * (kCell - b.length),
                  (iy + 0.5) * kCell + (unit() - 0.5) * (kCell - b.width)};
      const auto& c = kFacades[static_cast<size_t>(unit() * 6.0) % 6];
      std::copy(c, c + 3, b.rgb);
      if (core::Norm(b.center - ego) > keep) continue;
      const core::Quad grown =
          core::BoxCorners(b.center, 0.0, 0.5 * b.length + kClear, 0.5 * b.width + kClear);
      const core::Aabb box = core::QuadBox(grown);
      bool clear = true, near_road = false;
      for (const core::Polygon* p : surfaces) {
        if (!near_road && p->box.DistanceTo(b.center) < kNearRoad) near_road = true;
        if (p->box.Overlaps(box) && core::QuadIntersectsPolygon(grown, *p)) {
          clear = false;
          break;
        }
      }
      if (clear && near_road) out.push_back(b);
    }
  }
  return out;
}

}  // namespace gtrs::render

#pragma once

// Planar geometry for the metrics engine: poses, boxes, polygons, polylines.
// Predicates follow shapely's semantics where the metrics depend on them:
// "contains" is strict (a point on the boundary is outside), "intersects"
// counts touching.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace gtrs::core {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double Cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double Norm(Vec2 a) { return std::hypot(a.x, a.y); }

struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;  // rad, counter-clockwise from +x
};

// atan2(sin a, cos a): (-pi, pi], as NAVSIM's normalize_angle.
inline double NormalizeAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }
// [-pi, pi), as nuPlan's principal_value.
double PrincipalValue(double a);

// Pose `local` given in the frame of `origin`, expressed in origin's parent frame.
Pose2 LocalToGlobal(const Pose2& origin, const Pose2& local);

// nuPlan's get_agent_relative_angle: the angle between `heading` at (x, y)
// and the direction to `point`. NaN when the two coincide (neither ahead
// nor behind) and, unless clamped, when the cosine rounds past 1 (nuPlan).
inline double RelativeAngle(double x, double y, double heading, Vec2 point, bool clamp = false) {
  const double dx = point.x - x, dy = point.y - y;
  const double norm = std::hypot(dx, dy);
  double dot = std::cos(heading) * (dx / norm) + std::sin(heading) * (dy / norm);
  if (clamp && !std::isnan(dot)) dot = std::clamp(dot, -1.0, 1.0);
  return std::acos(dot);
}

struct Aabb {
  double min_x = std::numeric_limits<double>::infinity();
  double min_y = std::numeric_limits<double>::infinity();
  double max_x = -std::numeric_limits<double>::infinity();
  double max_y = -std::numeric_limits<double>::infinity();

  void Extend(Vec2 p) {
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
    max_x = std::max(max_x, p.x);
    max_y = std::max(max_y, p.y);
  }
  void Extend(const Aabb& o) {
    min_x = std::min(min_x, o.min_x);
    min_y = std::min(min_y, o.min_y);
    max_x = std::max(max_x, o.max_x);
    max_y = std::max(max_y, o.max_y);
  }
  bool Overlaps(const Aabb& o) const {
    return min_x <= o.max_x && o.min_x <= max_x && min_y <= o.max_y && o.min_y <= max_y;
  }
  bool Contains(Vec2 p) const {
    return p.x >= min_x && p.x <= max_x && p.y >= min_y && p.y <= max_y;
  }
  double DistanceTo(Vec2 p) const;
};

// A simple polygon ring, either orientation, not closed.
struct Polygon {
  std::vector<Vec2> ring;
  Aabb box;
  // Rings of many vertices (nuPlan's lanes have hundreds) get an index of
  // their edges by horizontal slabs of the box, so that a point test looks
  // only at the edges spanning the point's height. Built by the
  // constructor; copies share it. Set ring through the constructor only.
  struct EdgeSlabs {
    double y0 = 0.0, inv_height = 0.0;
    int count = 0;
    std::vector<uint32_t> start;  // count + 1 offsets into edges
    std::vector<uint32_t> edges;  // edge i runs from ring[i - 1] (ring[n - 1] for 0) to ring[i]
    // The slab of a height, clamped; monotone in y, so an edge spanning y is
    // filed under Slab(y) whatever the rounding.
    int Slab(double y) const {
      return std::clamp(static_cast<int>(std::floor((y - y0) * inv_height)), 0, count - 1);
    }
  };
  std::shared_ptr<const EdgeSlabs> slabs;
  static constexpr size_t kSlabMinVertices = 24;

  Polygon() = default;
  explicit Polygon(std::vector<Vec2> points);
};

// Oriented box as a ring [front-left, rear-left, rear-right, front-right],
// the corner order of NAVSIM's ego and object polygons.
using Quad = std::array<Vec2, 4>;
Quad BoxCorners(Vec2 center, double heading, double half_length, double half_width);
// The same from the heading's cosine and sine.
Quad BoxCorners(Vec2 center, double cos_heading, double sin_heading, double half_length,
                double half_width);
Aabb QuadBox(const Quad& q);

// Squared distance from p to the segment a-b (a point when a == b); with
// t_out, the parameter of the nearest point (0 at a, 1 at b).
double SegmentDistanceSq(Vec2 a, Vec2 b, Vec2 p, double* t_out = nullptr);

// Strict point-in-polygon: false on the boundary (shapely "contains").
bool PolygonContainsStrict(const Polygon& poly, Vec2 p);
// Closed segments [a, b] and [c, d] share a point.
bool SegmentsIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d);
// Two convex quads share a point (touching counts).
bool QuadsIntersect(const Quad& a, const Quad& b);
// Closed segment and closed convex quad share a point.
bool SegmentIntersectsQuad(Vec2 a, Vec2 b, const Quad& q);
// Convex quad and a general simple polygon (closed regions) share a point.
bool QuadIntersectsPolygon(const Quad& q, const Polygon& poly);
// Distance from a point to a polygon's closed region (0 inside).
double DistanceToPolygon(const Polygon& poly, Vec2 p);

// Spatial hash of rectangles on a uniform grid, for broad-phase queries.
class GridIndex {
 public:
  GridIndex() = default;
  GridIndex(const std::vector<Aabb>& boxes, double cell_size_m);

  // Calls f(index) for each box whose grid cells include point p's cell
  // (a superset of the boxes containing p; each index at most once).
  template <typename F>
  void ForEachNear(Vec2 p, F&& f) const {
    if (cells_x_ == 0) return;
    const int64_t cx = static_cast<int64_t>(std::floor((p.x - origin_.x) / cell_));
    const int64_t cy = static_cast<int64_t>(std::floor((p.y - origin_.y) / cell_));
    if (cx < 0 || cy < 0 || cx >= cells_x_ || cy >= cells_y_) return;
    const size_t c = static_cast<size_t>(cy * cells_x_ + cx);
    for (uint32_t k = start_[c]; k < start_[c + 1]; ++k) f(static_cast<int>(items_[k]));
  }
  bool empty() const { return cells_x_ == 0; }

 private:
  Vec2 origin_;
  double cell_ = 1.0;
  int64_t cells_x_ = 0;
  int64_t cells_y_ = 0;
  std::vector<uint32_t> start_;  // CSR offsets per cell
  std::vector<uint32_t> items_;
};

// A polyline with arc-length projection and distance queries, as shapely's
// LineString.project / distance (nearest segment, first one on ties).
class Polyline {
 public:
  Polyline() = default;
  explicit Polyline(std::vector<Vec2> points);

  // Arc length from the start to the point of the line nearest to p.
  double Project(Vec2 p) const;
  // Distance from p to the line.
  double Distance(Vec2 p) const;
  // Some point of the line lies within `radius` of p (cheaper than Distance).
  // `hint` (in/out, may be null): a segment index tried first, with its
  // neighbours; successive queries along a trajectory usually hit it.
  bool WithinDistance(Vec2 p, double radius, int* hint = nullptr) const;
  double length() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }
  const std::vector<Vec2>& points() const { return points_; }
  bool empty() const { return points_.empty(); }

 private:
  struct Nearest {
    int segment = -1;
    double distance_sq = std::numeric_limits<double>::infinity();
    double t = 0.0;  // parameter along the segment
  };
  Nearest FindNearest(Vec2 p) const;
  void Consider(int segment, Vec2 p, Nearest* best) const;

  std::vector<Vec2> points_;
  std::vector<double> cumulative_;
  // Segment grid: segments listed in every cell their box touches.
  Vec2 origin_;
  double cell_ = 4.0;
  int64_t cells_x_ = 0;
  int64_t cells_y_ = 0;
  std::vector<uint32_t> start_;
  std::vector<uint32_t> items_;
};

}  // namespace gtrs::core

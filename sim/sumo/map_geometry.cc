#include "sim/sumo/map_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gtrs::sim::internal {

namespace {

using core::Cross;
using core::Dot;
using core::Norm;
using core::Vec2;

constexpr double kSamePointM = 1e-9;

Vec2 LeftNormal(Vec2 a, Vec2 b) {
  const Vec2 d = b - a;
  const double n = Norm(d);
  return {-d.y / n, d.x / n};
}

// Where segments [p, p2] and [q, q2] meet (they are known to meet).
Vec2 MeetingPoint(Vec2 p, Vec2 p2, Vec2 q, Vec2 q2) {
  const Vec2 r = p2 - p, s = q2 - q;
  const double denom = Cross(r, s);
  if (denom != 0.0) {
    const double t = std::clamp(Cross(q - p, s) / denom, 0.0, 1.0);
    return p + t * r;
  }
  // Collinear overlap: an end of the second segment lies on the first.
  const double len_sq = Dot(r, r);
  for (const Vec2 c : {q, q2}) {
    const double t = len_sq > 0.0 ? Dot(c - p, r) / len_sq : 0.0;
    if (t >= 0.0 && t <= 1.0) return c;
  }
  return p2;
}

double SegmentDistance(Vec2 a, Vec2 b, Vec2 p) {
  const Vec2 ab = b - a;
  const double len_sq = Dot(ab, ab);
  const double t = len_sq > 0.0 ? std::clamp(Dot(p - a, ab) / len_sq, 0.0, 1.0) : 0.0;
  return Norm(p - (a + t * ab));
}

}  // namespace

std::vector<Vec2> CleanPolyline(const std::vector<Vec2>& points) {
  std::vector<Vec2> out;
  out.reserve(points.size());
  for (const Vec2& p : points) {
    if (!out.empty() && Norm(p - out.back()) <= kSamePointM) continue;
    // A vertex where the line turns back exactly on itself adds no area.
    while (out.size() >= 2) {
      const Vec2 a = out[out.size() - 2], b = out.back();
      if (Cross(b - a, p - b) == 0.0 && Dot(b - a, p - b) < 0.0) {
        out.pop_back();
      } else {
        break;
      }
    }
    if (!out.empty() && Norm(p - out.back()) <= kSamePointM) continue;
    out.push_back(p);
  }
  return out;
}

std::vector<Vec2> RemoveLoops(std::vector<Vec2> line) {
  bool changed = true;
  while (changed && line.size() >= 4) {
    changed = false;
    const size_t segments = line.size() - 1;
    for (size_t i = 0; i + 2 < segments && !changed; ++i) {
      // The farthest crossing segment first, so that one cut removes the
      // whole loop.
      for (size_t j = segments - 1; j >= i + 2; --j) {
        if (!core::SegmentsIntersect(line[i], line[i + 1], line[j], line[j + 1])) continue;
        const Vec2 x = MeetingPoint(line[i], line[i + 1], line[j], line[j + 1]);
        std::vector<Vec2> cut(line.begin(), line.begin() + static_cast<long>(i) + 1);
        cut.push_back(x);
        cut.insert(cut.end(), line.begin() + static_cast<long>(j) + 1, line.end());
        line = CleanPolyline(cut);
        changed = true;
        break;
      }
    }
  }
  return line;
}

std::vector<Vec2> OffsetPolyline(const std::vector<Vec2>& input, double offset) {
  const std::vector<Vec2> line = CleanPolyline(input);
  if (line.size() < 2) return line;
  std::vector<Vec2> out;
  out.reserve(line.size() + 4);
  out.push_back(line[0] + offset * LeftNormal(line[0], line[1]));
  for (size_t i = 1; i + 1 < line.size(); ++i) {
    const Vec2 n1 = LeftNormal(line[i - 1], line[i]);
    const Vec2 n2 = LeftNormal(line[i], line[i + 1]);
    const double c = Dot(n1, n2);
    if (c >= -0.5) {
      // Mitre: where the two offset lines meet (at most 2x the offset away).
      out.push_back(line[i] + (offset / (1.0 + c)) * (n1 + n2));
    } else {
      out.push_back(line[i] + offset * n1);
      out.push_back(line[i] + offset * n2);
    }
  }
  out.push_back(line.back() + offset * LeftNormal(line[line.size() - 2], line.back()));
  return RemoveLoops(CleanPolyline(out));
}

double SignedArea(const std::vector<Vec2>& ring) {
  double twice = 0.0;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
    twice += Cross(ring[j], ring[i]);
  return 0.5 * twice;
}

bool IsSimpleRing(const std::vector<Vec2>& ring) {
  const size_t n = ring.size();
  if (n < 3) return false;
  for (size_t i = 0; i < n; ++i) {
    const Vec2 a = ring[i], b = ring[(i + 1) % n], c = ring[(i + 2) % n];
    if (Norm(b - a) <= kSamePointM) return false;
    // Adjacent edges may share only their vertex: no folding back.
    if (Cross(b - a, c - b) == 0.0 && Dot(b - a, c - b) < 0.0) return false;
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the wrap
      if (core::SegmentsIntersect(ring[i], ring[(i + 1) % n], ring[j], ring[(j + 1) % n]))
        return false;
    }
  }
  return std::abs(SignedArea(ring)) > 0.0;
}

std::vector<Vec2> ConvexHull(std::vector<Vec2> points) {
  std::sort(points.begin(), points.end(),
            [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  points.erase(std::unique(points.begin(), points.end(),
                           [](Vec2 a, Vec2 b) { return a.x == b.x && a.y == b.y; }),
               points.end());
  if (points.size() < 3) return points;
  std::vector<Vec2> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {  // lower hull
    while (k >= 2 && Cross(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper hull
    while (k >= lower && Cross(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

std::optional<core::Polygon> RingFromBoundaries(const std::vector<Vec2>& left,
                                                const std::vector<Vec2>& right) {
  std::vector<Vec2> ring = left;
  ring.insert(ring.end(), right.rbegin(), right.rend());
  ring = CleanPolyline(ring);
  while (ring.size() > 1 && Norm(ring.front() - ring.back()) <= kSamePointM) ring.pop_back();
  if (IsSimpleRing(ring)) return core::Polygon(std::move(ring));
  // Rare (very short, sharply bent pieces): the hull is simple and covers
  // at least the area the ring meant.
  std::vector<Vec2> hull = ConvexHull(std::move(ring));
  if (hull.size() >= 3 && std::abs(SignedArea(hull)) > 0.0) return core::Polygon(std::move(hull));
  return std::nullopt;
}

std::optional<core::Polygon> BufferCenterline(const std::vector<Vec2>& centerline,
                                              double half_width) {
  const std::vector<Vec2> line = CleanPolyline(centerline);
  if (line.size() < 2 || !(half_width > 0.0)) return std::nullopt;
  return RingFromBoundaries(OffsetPolyline(line, half_width), OffsetPolyline(line, -half_width));
}

double DistanceToPolyline(const std::vector<Vec2>& line, Vec2 p) {
  if (line.empty()) return std::numeric_limits<double>::infinity();
  if (line.size() == 1) return Norm(p - line[0]);
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < line.size(); ++i)
    best = std::min(best, SegmentDistance(line[i], line[i + 1], p));
  return best;
}

}  // namespace gtrs::sim::internal

#include "core/geometry.h"

#include <algorithm>
#include <numbers>

namespace gtrs::core {

double PrincipalValue(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  // Python's (a + pi) % 2pi - pi: the result of % takes the divisor's sign.
  double m = a + std::numbers::pi;
  if (!(m >= 0.0 && m < kTwoPi)) {  // the usual case needs no fmod
    m = std::fmod(m, kTwoPi);
    if (m < 0.0) m += kTwoPi;
  }
  return m - std::numbers::pi;
}

Pose2 LocalToGlobal(const Pose2& origin, const Pose2& local) {
  const double c = std::cos(origin.heading), s = std::sin(origin.heading);
  return {origin.x + c * local.x - s * local.y, origin.y + s * local.x + c * local.y,
          origin.heading + local.heading};
}

double Aabb::DistanceTo(Vec2 p) const {
  const double dx = std::max({min_x - p.x, 0.0, p.x - max_x});
  const double dy = std::max({min_y - p.y, 0.0, p.y - max_y});
  return std::hypot(dx, dy);
}

Polygon::Polygon(std::vector<Vec2> points) : ring(std::move(points)) {
  for (const Vec2& p : ring) box.Extend(p);
  const size_t n = ring.size();
  if (n < kSlabMinVertices || !(box.max_y > box.min_y)) return;
  // About two edges per slab on a boundary that crosses each height twice.
  auto s = std::make_shared<EdgeSlabs>();
  s->count = static_cast<int>(std::min<size_t>(n, 4096));
  s->y0 = box.min_y;
  s->inv_height = s->count / (box.max_y - box.min_y);
  const auto slab = [&](double y) { return s->Slab(y); };
  std::vector<uint32_t> counts(static_cast<size_t>(s->count) + 1, 0);
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const int lo = slab(std::min(ring[i].y, ring[j].y)), hi = slab(std::max(ring[i].y, ring[j].y));
    for (int k = lo; k <= hi; ++k) ++counts[static_cast<size_t>(k) + 1];
  }
  for (size_t k = 1; k < counts.size(); ++k) counts[k] += counts[k - 1];
  s->start = counts;
  s->edges.resize(counts.back());
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const int lo = slab(std::min(ring[i].y, ring[j].y)), hi = slab(std::max(ring[i].y, ring[j].y));
    for (int k = lo; k <= hi; ++k)
      s->edges[counts[static_cast<size_t>(k)]++] = static_cast<uint32_t>(i);
  }
  slabs = std::move(s);
}

Quad BoxCorners(Vec2 c, double heading, double half_length, double half_width) {
  return BoxCorners(c, std::cos(heading), std::sin(heading), half_length, half_width);
}

Quad BoxCorners(Vec2 c, double co, double si, double half_length, double half_width) {
  const Vec2 lon{half_length * co, half_length * si};
  const Vec2 lat{-half_width * si, half_width * co};
  return {c + lon + lat, c - lon + lat, c - lon - lat, c + lon - lat};
}

Aabb QuadBox(const Quad& q) {
  Aabb b;
  for (const Vec2& p : q) b.Extend(p);
  return b;
}

namespace {

// Point p lies on the closed segment [a, b] (exact test).
bool OnSegment(Vec2 a, Vec2 b, Vec2 p) {
  if (Cross(b - a, p - a) != 0.0) return false;
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

int Sign(double v) { return (v > 0.0) - (v < 0.0); }

// Point in or on a convex quad (either orientation).
bool QuadContainsClosed(const Quad& q, Vec2 p) {
  int pos = 0, neg = 0;
  for (int i = 0; i < 4; ++i) {
    const int s = Sign(Cross(q[(i + 1) % 4] - q[i], p - q[i]));
    pos += s > 0;
    neg += s < 0;
  }
  return pos == 0 || neg == 0;
}

// Point in or on a general polygon.
bool PolygonContainsClosed(const Polygon& poly, Vec2 p) {
  const size_t n = poly.ring.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    if (OnSegment(poly.ring[j], poly.ring[i], p)) return true;
  }
  return PolygonContainsStrict(poly, p);
}

}  // namespace

double SegmentDistanceSq(Vec2 a, Vec2 b, Vec2 p, double* t_out) {
  const Vec2 ab = b - a;
  const double len_sq = Dot(ab, ab);
  double t = 0.0;
  if (len_sq > 0.0) t = std::clamp(Dot(p - a, ab) / len_sq, 0.0, 1.0);
  const Vec2 d = p - (a + t * ab);
  if (t_out) *t_out = t;
  return Dot(d, d);
}

namespace {

// One edge's part of the strict point-in-polygon test: false when p lies on
// it (the answer is then "outside"), else toggles `inside` when the edge
// crosses p's height to the right of p (crossing number, half-open in y).
inline bool EdgeTest(Vec2 a, Vec2 b, Vec2 p, bool& inside) {
  // Only edges spanning p's height matter, for the boundary and crossings.
  if ((a.y < p.y && b.y < p.y) || (a.y > p.y && b.y > p.y)) return true;
  const double cross = (b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y);
  if (cross == 0.0 && std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x)) return false;
  // p is left of an upward edge iff cross > 0.
  if ((b.y > p.y) != (a.y > p.y) && ((cross > 0.0) == (b.y > a.y))) inside = !inside;
  return true;
}

}  // namespace

bool PolygonContainsStrict(const Polygon& poly, Vec2 p) {
  if (!poly.box.Contains(p)) return false;
  const size_t n = poly.ring.size();
  const Vec2* r = poly.ring.data();
  bool inside = false;
  if (const Polygon::EdgeSlabs* s = poly.slabs.get()) {
    // Every edge spanning p.y is filed under p.y's slab; the others are
    // skipped by the full loop too, and parity does not depend on order.
    const int k = s->Slab(p.y);
    for (uint32_t e = s->start[static_cast<size_t>(k)]; e < s->start[static_cast<size_t>(k) + 1];
         ++e) {
      const uint32_t i = s->edges[e];
      if (!EdgeTest(r[i == 0 ? n - 1 : i - 1], r[i], p, inside)) return false;
    }
    return inside;
  }
  for (size_t i = 0, j = n - 1; i < n; j = i++)
    if (!EdgeTest(r[j], r[i], p, inside)) return false;
  return inside;
}

bool SegmentsIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const int d1 = Sign(Cross(b - a, c - a));
  const int d2 = Sign(Cross(b - a, d - a));
  const int d3 = Sign(Cross(d - c, a - c));
  const int d4 = Sign(Cross(d - c, b - c));
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  return (d1 == 0 && OnSegment(a, b, c)) || (d2 == 0 && OnSegment(a, b, d)) ||
         (d3 == 0 && OnSegment(c, d, a)) || (d4 == 0 && OnSegment(c, d, b));
}

bool QuadsIntersect(const Quad& a, const Quad& b) {
  // Separating axis theorem on the 4 edge normals; touching is not separated.
  const Quad* quads[2] = {&a, &b};
  for (const Quad* q : quads) {
    for (int i = 0; i < 4; ++i) {
      const Vec2 e = (*q)[(i + 1) % 4] - (*q)[i];
      const Vec2 n{-e.y, e.x};
      double min_a = Dot(n, a[0]), max_a = min_a, min_b = Dot(n, b[0]), max_b = min_b;
      for (int k = 1; k < 4; ++k) {
        const double pa = Dot(n, a[k]), pb = Dot(n, b[k]);
        min_a = std::min(min_a, pa);
        max_a = std::max(max_a, pa);
        min_b = std::min(min_b, pb);
        max_b = std::max(max_b, pb);
      }
      if (max_a < min_b || max_b < min_a) return false;
    }
  }
  return true;
}

bool SegmentIntersectsQuad(Vec2 a, Vec2 b, const Quad& q) {
  if (QuadContainsClosed(q, a) || QuadContainsClosed(q, b)) return true;
  for (int i = 0; i < 4; ++i) {
    if (SegmentsIntersect(a, b, q[i], q[(i + 1) % 4])) return true;
  }
  return false;
}

bool QuadIntersectsPolygon(const Quad& q, const Polygon& poly) {
  const Aabb qb = QuadBox(q);
  if (!qb.Overlaps(poly.box)) return false;
  const size_t n = poly.ring.size();
  const Vec2* r = poly.ring.data();
  // Edge i (from ring[i - 1]) meets the quad's boundary; an edge outside the
  // quad's closed box cannot.
  const auto crosses = [&](size_t i) {
    const Vec2 a = r[i == 0 ? n - 1 : i - 1], b = r[i];
    if (std::max(a.x, b.x) < qb.min_x || std::min(a.x, b.x) > qb.max_x ||
        std::max(a.y, b.y) < qb.min_y || std::min(a.y, b.y) > qb.max_y)
      return false;
    for (int k = 0; k < 4; ++k)
      if (SegmentsIntersect(a, b, q[k], q[(k + 1) % 4])) return true;
    return false;
  };
  if (const Polygon::EdgeSlabs* s = poly.slabs.get()) {
    // Only edges filed under the slabs of the quad's heights can reach it
    // (an edge spanning several of them is looked at more than once).
    const size_t k0 = static_cast<size_t>(s->Slab(qb.min_y));
    const size_t k1 = static_cast<size_t>(s->Slab(qb.max_y));
    for (uint32_t e = s->start[k0]; e < s->start[k1 + 1]; ++e)
      if (crosses(s->edges[e])) return true;
  } else {
    for (size_t i = 0; i < n; ++i)
      if (crosses(i)) return true;
  }
  // No boundary crossing: one lies inside the other.
  return QuadContainsClosed(q, poly.ring[0]) || PolygonContainsClosed(poly, q[0]);
}

double DistanceToPolygon(const Polygon& poly, Vec2 p) {
  if (PolygonContainsClosed(poly, p)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  const size_t n = poly.ring.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    best = std::min(best, SegmentDistanceSq(poly.ring[j], poly.ring[i], p, nullptr));
  }
  return std::sqrt(best);
}

GridIndex::GridIndex(const std::vector<Aabb>& boxes, double cell_size_m) : cell_(cell_size_m) {
  Aabb all;
  for (const Aabb& b : boxes) all.Extend(b);
  if (boxes.empty()) return;
  origin_ = {all.min_x, all.min_y};
  cells_x_ = static_cast<int64_t>(std::floor((all.max_x - all.min_x) / cell_)) + 1;
  cells_y_ = static_cast<int64_t>(std::floor((all.max_y - all.min_y) / cell_)) + 1;
  const auto cell_range = [&](const Aabb& b, int64_t* x0, int64_t* y0, int64_t* x1, int64_t* y1) {
    *x0 = static_cast<int64_t>(std::floor((b.min_x - origin_.x) / cell_));
    *y0 = static_cast<int64_t>(std::floor((b.min_y - origin_.y) / cell_));
    *x1 = std::min(cells_x_ - 1, static_cast<int64_t>(std::floor((b.max_x - origin_.x) / cell_)));
    *y1 = std::min(cells_y_ - 1, static_cast<int64_t>(std::floor((b.max_y - origin_.y) / cell_)));
  };
  std::vector<uint32_t> counts(static_cast<size_t>(cells_x_ * cells_y_) + 1, 0);
  for (const Aabb& b : boxes) {
    int64_t x0, y0, x1, y1;
    cell_range(b, &x0, &y0, &x1, &y1);
    for (int64_t y = y0; y <= y1; ++y)
      for (int64_t x = x0; x <= x1; ++x) ++counts[static_cast<size_t>(y * cells_x_ + x)];
  }
  start_.assign(counts.size(), 0);
  for (size_t c = 1; c < counts.size(); ++c) start_[c] = start_[c - 1] + counts[c - 1];
  items_.resize(start_.back());
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < boxes.size(); ++i) {
    int64_t x0, y0, x1, y1;
    cell_range(boxes[i], &x0, &y0, &x1, &y1);
    for (int64_t y = y0; y <= y1; ++y)
      for (int64_t x = x0; x <= x1; ++x)
        items_[fill[static_cast<size_t>(y * cells_x_ + x)]++] = static_cast<uint32_t>(i);
  }
}

Polyline::Polyline(std::vector<Vec2> points) : points_(std::move(points)) {
  cumulative_.assign(points_.size(), 0.0);
  for (size_t i = 1; i < points_.size(); ++i)
    cumulative_[i] = cumulative_[i - 1] + Norm(points_[i] - points_[i - 1]);
  if (points_.size() < 2) return;
  Aabb all;
  for (const Vec2& p : points_) all.Extend(p);
  origin_ = {all.min_x, all.min_y};
  cells_x_ = static_cast<int64_t>(std::floor((all.max_x - all.min_x) / cell_)) + 1;
  cells_y_ = static_cast<int64_t>(std::floor((all.max_y - all.min_y) / cell_)) + 1;
  std::vector<Aabb> boxes(points_.size() - 1);
  for (size_t i = 0; i + 1 < points_.size(); ++i) {
    boxes[i].Extend(points_[i]);
    boxes[i].Extend(points_[i + 1]);
  }
  std::vector<std::vector<uint32_t>> cells(static_cast<size_t>(cells_x_ * cells_y_));
  for (size_t i = 0; i < boxes.size(); ++i) {
    const int64_t x0 = static_cast<int64_t>(std::floor((boxes[i].min_x - origin_.x) / cell_));
    const int64_t y0 = static_cast<int64_t>(std::floor((boxes[i].min_y - origin_.y) / cell_));
    const int64_t x1 = std::min(
        cells_x_ - 1, static_cast<int64_t>(std::floor((boxes[i].max_x - origin_.x) / cell_)));
    const int64_t y1 = std::min(
        cells_y_ - 1, static_cast<int64_t>(std::floor((boxes[i].max_y - origin_.y) / cell_)));
    for (int64_t y = y0; y <= y1; ++y)
      for (int64_t x = x0; x <= x1; ++x)
        cells[static_cast<size_t>(y * cells_x_ + x)].push_back(static_cast<uint32_t>(i));
  }
  start_.assign(cells.size() + 1, 0);
  for (size_t c = 0; c < cells.size(); ++c) {
    start_[c + 1] = start_[c] + static_cast<uint32_t>(cells[c].size());
    items_.insert(items_.end(), cells[c].begin(), cells[c].end());
  }
}

void Polyline::Consider(int segment, Vec2 p, Nearest* best) const {
  double t;
  const double d = SegmentDistanceSq(points_[segment], points_[segment + 1], p, &t);
  if (d < best->distance_sq || (d == best->distance_sq && segment < best->segment)) {
    *best = {segment, d, t};
  }
}

Polyline::Nearest Polyline::FindNearest(Vec2 p) const {
  Nearest best;
  if (points_.size() < 2) return best;
  // Cell of p, clamped to the grid; then rings of cells outward. Segments not
  // yet visited after ring r are farther than the gap between p and ring r+1.
  const double fx = (p.x - origin_.x) / cell_, fy = (p.y - origin_.y) / cell_;
  const int64_t cx = std::clamp<int64_t>(static_cast<int64_t>(std::floor(fx)), 0, cells_x_ - 1);
  const int64_t cy = std::clamp<int64_t>(static_cast<int64_t>(std::floor(fy)), 0, cells_y_ - 1);
  const int64_t max_ring = std::max(cells_x_, cells_y_);
  for (int64_t r = 0; r <= max_ring; ++r) {
    for (int64_t y = cy - r; y <= cy + r; ++y) {
      if (y < 0 || y >= cells_y_) continue;
      const bool edge_row = (y == cy - r || y == cy + r);
      for (int64_t x = cx - r; x <= cx + r; x += (edge_row || r == 0) ? 1 : 2 * r) {
        if (x < 0 || x >= cells_x_) continue;
        const size_t c = static_cast<size_t>(y * cells_x_ + x);
        for (uint32_t k = start_[c]; k < start_[c + 1]; ++k)
          Consider(static_cast<int>(items_[k]), p, &best);
      }
    }
    if (best.segment >= 0) {
      // Lower bound on the distance to anything outside rings 0..r.
      const double in_x = std::min(fx - (cx - r), (cx + r + 1) - fx);
      const double in_y = std::min(fy - (cy - r), (cy + r + 1) - fy);
      const double margin = std::min(in_x, in_y) * cell_;
      if (margin > 0.0 && best.distance_sq < margin * margin) break;
    }
  }
  return best;
}

double Polyline::Project(Vec2 p) const {
  if (points_.size() == 1) return 0.0;
  const Nearest n = FindNearest(p);
  if (n.segment < 0) return 0.0;
  return cumulative_[n.segment] + n.t * (cumulative_[n.segment + 1] - cumulative_[n.segment]);
}

bool Polyline::WithinDistance(Vec2 p, double radius, int* hint) const {
  if (points_.size() == 1) return Norm(p - points_[0]) <= radius;
  if (points_.size() < 2) return false;
  const double r2 = radius * radius;
  const int segments = static_cast<int>(points_.size()) - 1;
  if (hint && *hint >= 0) {
    for (int seg = std::max(0, *hint - 1); seg <= std::min(segments - 1, *hint + 2); ++seg) {
      if (SegmentDistanceSq(points_[seg], points_[seg + 1], p, nullptr) <= r2) {
        *hint = seg;
        return true;
      }
    }
  }
  // Only cells the disc of `radius` around p touches can hold such a segment.
  const int64_t x0 =
      std::max<int64_t>(0, static_cast<int64_t>(std::floor((p.x - radius - origin_.x) / cell_)));
  const int64_t y0 =
      std::max<int64_t>(0, static_cast<int64_t>(std::floor((p.y - radius - origin_.y) / cell_)));
  const int64_t x1 =
      std::min(cells_x_ - 1, static_cast<int64_t>(std::floor((p.x + radius - origin_.x) / cell_)));
  const int64_t y1 =
      std::min(cells_y_ - 1, static_cast<int64_t>(std::floor((p.y + radius - origin_.y) / cell_)));
  for (int64_t y = y0; y <= y1; ++y) {
    for (int64_t x = x0; x <= x1; ++x) {
      const size_t c = static_cast<size_t>(y * cells_x_ + x);
      for (uint32_t k = start_[c]; k < start_[c + 1]; ++k) {
        const int seg = static_cast<int>(items_[k]);
        if (SegmentDistanceSq(points_[seg], points_[seg + 1], p, nullptr) <= r2) {
          if (hint) *hint = seg;
          return true;
        }
      }
    }
  }
  return false;
}

double Polyline::Distance(Vec2 p) const {
  if (points_.size() == 1) return Norm(p - points_[0]);
  const Nearest n = FindNearest(p);
  return n.segment < 0 ? std::numeric_limits<double>::infinity() : std::sqrt(n.distance_sq);
}

}  // namespace gtrs::core

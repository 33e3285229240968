#include "core/geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <vector>

namespace gtrs::core {
namespace {

constexpr double kPi = std::numbers::pi;

Polygon Rect(double x0, double y0, double x1, double y1) {
  return Polygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
}

Polygon Reversed(const Polygon& p) {
  std::vector<Vec2> ring(p.ring.rbegin(), p.ring.rend());
  return Polygon(ring);
}

// An L: the unit-wide arms along +x and +y from the origin, 4 long.
Polygon LShape(double size = 4.0, double arm = 1.0) {
  return Polygon({{0, 0}, {size, 0}, {size, arm}, {arm, arm}, {arm, size}, {0, size}});
}

Quad Box(double cx, double cy, double heading, double half_length, double half_width) {
  return BoxCorners({cx, cy}, heading, half_length, half_width);
}

void ExpectNear(Vec2 actual, Vec2 expected, double tol = 1e-12) {
  EXPECT_NEAR(actual.x, expected.x, tol);
  EXPECT_NEAR(actual.y, expected.y, tol);
}

// --- Angles and frames ------------------------------------------------------------

TEST(PrincipalValueTest, MapsIntoMinusPiToPi) {
  EXPECT_EQ(PrincipalValue(0.0), 0.0);
  EXPECT_EQ(PrincipalValue(kPi), -kPi);  // pi itself wraps to -pi
  EXPECT_EQ(PrincipalValue(-kPi), -kPi);
  EXPECT_NEAR(PrincipalValue(1.5 * kPi), -0.5 * kPi, 1e-12);
  EXPECT_NEAR(PrincipalValue(-1.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(PrincipalValue(2.0 * kPi), 0.0, 1e-12);
  EXPECT_NEAR(PrincipalValue(7.0 * kPi + 0.25), -kPi + 0.25, 1e-12);
  EXPECT_NEAR(PrincipalValue(-0.25), -0.25, 1e-15);

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-1000.0, 1000.0);
  for (int i = 0; i < 10000; ++i) {
    const double a = angle(rng);
    const double r = PrincipalValue(a);
    ASSERT_GE(r, -kPi) << a;
    ASSERT_LT(r, kPi) << a;
    // Same angle: a differs from r by a multiple of 2 pi.
    ASSERT_NEAR(std::remainder(r - a, 2.0 * kPi), 0.0, 1e-9) << a;
    // Same as NormalizeAngle's (-pi, pi] except at the ends.
    ASSERT_NEAR(std::remainder(r - NormalizeAngle(a), 2.0 * kPi), 0.0, 1e-9) << a;
  }
}

// nuPlan computes (a + pi) % (2 pi) - pi in Python. Just below -pi the
// rounding of "+ 2 pi" lands on +pi, outside [-pi, pi), in Python too; this
// function reproduces Python bit for bit rather than the documented range.
TEST(PrincipalValueTest, MatchesPythonNextToPi) {
  EXPECT_EQ(PrincipalValue(std::nextafter(-kPi, -10.0)), kPi);
  EXPECT_EQ(PrincipalValue(std::nextafter(kPi, 10.0)), -kPi);
}

TEST(LocalToGlobalTest, RotatesThenTranslates) {
  const Pose2 g = LocalToGlobal({1.0, 2.0, 0.5 * kPi}, {3.0, 1.0, 0.25});
  EXPECT_NEAR(g.x, 0.0, 1e-12);
  EXPECT_NEAR(g.y, 5.0, 1e-12);
  EXPECT_NEAR(g.heading, 0.5 * kPi + 0.25, 1e-15);

  const Pose2 id = LocalToGlobal({0.0, 0.0, 0.0}, {3.0, -1.0, 0.5});
  EXPECT_EQ(id.x, 3.0);
  EXPECT_EQ(id.y, -1.0);
  EXPECT_EQ(id.heading, 0.5);

  const Pose2 back = LocalToGlobal({10.0, -4.0, kPi}, {2.0, 1.0, 0.0});
  EXPECT_NEAR(back.x, 8.0, 1e-12);
  EXPECT_NEAR(back.y, -5.0, 1e-12);

  // Rigid: distances from the origin are kept.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  for (int i = 0; i < 1000; ++i) {
    const Pose2 o{u(rng), u(rng), u(rng)}, l{u(rng), u(rng), u(rng)};
    const Pose2 p = LocalToGlobal(o, l);
    ASSERT_NEAR(std::hypot(p.x - o.x, p.y - o.y), std::hypot(l.x, l.y), 1e-9);
    ASSERT_NEAR(p.heading, o.heading + l.heading, 1e-12);
  }
}

// --- Boxes ---------------------------------------------------------------------------

TEST(BoxCornersTest, OrderIsFrontLeftRearLeftRearRightFrontRight) {
  const Quad q = BoxCorners({1.0, 2.0}, 0.0, 2.0, 1.0);
  EXPECT_EQ(q[0].x, 3.0);  // front-left
  EXPECT_EQ(q[0].y, 3.0);
  EXPECT_EQ(q[1].x, -1.0);  // rear-left
  EXPECT_EQ(q[1].y, 3.0);
  EXPECT_EQ(q[2].x, -1.0);  // rear-right
  EXPECT_EQ(q[2].y, 1.0);
  EXPECT_EQ(q[3].x, 3.0);  // front-right
  EXPECT_EQ(q[3].y, 1.0);

  // Heading +y: the front is up and the left is -x.
  const Quad up = BoxCorners({0.0, 0.0}, 0.5 * kPi, 2.0, 1.0);
  ExpectNear(up[0], {-1.0, 2.0});
  ExpectNear(up[1], {-1.0, -2.0});
  ExpectNear(up[2], {1.0, -2.0});
  ExpectNear(up[3], {1.0, 2.0});

  // The overload taking cos and sin gives the same corners.
  const double h = 0.7;
  const Quad a = BoxCorners({1.0, 2.0}, h, 2.0, 1.0);
  const Quad b = BoxCorners({1.0, 2.0}, std::cos(h), std::sin(h), 2.0, 1.0);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a[k].x, b[k].x);
    EXPECT_EQ(a[k].y, b[k].y);
  }

  const Aabb box = QuadBox(q);
  EXPECT_EQ(box.min_x, -1.0);
  EXPECT_EQ(box.max_x, 3.0);
  EXPECT_EQ(box.min_y, 1.0);
  EXPECT_EQ(box.max_y, 3.0);

  // Always counter-clockwise with area 4 * half_length * half_width.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < 100; ++i) {
    const double h = u(rng);
    const Quad r = BoxCorners({u(rng), u(rng)}, h, 2.5, 1.0);
    double area2 = 0.0;
    for (int k = 0; k < 4; ++k) area2 += Cross(r[k], r[(k + 1) % 4]);
    ASSERT_NEAR(area2, 2.0 * 10.0, 1e-9);
    // Front-left minus rear-left points along the heading.
    const Vec2 fwd = r[0] - r[1];
    ASSERT_NEAR(fwd.x, 5.0 * std::cos(h), 1e-9);
    ASSERT_NEAR(fwd.y, 5.0 * std::sin(h), 1e-9);
  }
}

// --- Point in polygon -----------------------------------------------------------------

TEST(PolygonContainsStrictTest, TheEdgeSlabsOfADenseRingGiveTheFullLoopsAnswers) {
  // A wavy ring of 300 vertices (a densely drawn curved lane, both
  // orientations, with horizontal runs and repeated heights), probed at
  // random points, at every vertex, at edge midpoints and on the slabs'
  // own boundaries: the slab index answers as the loop over all edges.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec2> ring;
  for (int i = 0; i < 150; ++i) ring.push_back({i * 0.4, 3.0 + std::round(2 * std::sin(i * 0.1))});
  for (int i = 149; i >= 0; --i) ring.push_back({i * 0.4, -1.0 + 0.5 * std::sin(i * 0.23)});
  for (const std::vector<Vec2>& r : {ring, std::vector<Vec2>(ring.rbegin(), ring.rend())}) {
    const Polygon dense(r);
    ASSERT_NE(dense.slabs, nullptr);
    Polygon plain = dense;
    plain.slabs.reset();
    std::vector<Vec2> probes;
    for (int k = 0; k < 20000; ++k) probes.push_back({-1 + 62 * u(rng), -3 + 9 * u(rng)});
    for (size_t i = 0; i < r.size(); ++i) {
      probes.push_back(r[i]);
      probes.push_back(0.5 * (r[i] + r[(i + 1) % r.size()]));
    }
    const Polygon::EdgeSlabs& s = *dense.slabs;
    for (int k = 0; k <= s.count; ++k) probes.push_back({10.3, s.y0 + k / s.inv_height});
    int inside = 0;
    for (const Vec2& p : probes) {
      ASSERT_EQ(PolygonContainsStrict(dense, p), PolygonContainsStrict(plain, p))
          << p.x << ", " << p.y;
      inside += PolygonContainsStrict(dense, p);
    }
    EXPECT_GT(inside, 1000);
  }
  // Small rings keep the plain loop.
  EXPECT_EQ(Polygon({{0, 0}, {1, 0}, {1, 1}}).slabs, nullptr);
}

TEST(PolygonContainsStrictTest, InsideEdgeVertexOutside) {
  for (const Polygon& sq : {Rect(0, 0, 4, 4), Reversed(Rect(0, 0, 4, 4))}) {
    EXPECT_TRUE(PolygonContainsStrict(sq, {2, 2}));
    EXPECT_TRUE(PolygonContainsStrict(sq, {0.001, 3.999}));
    // On an edge.
    EXPECT_FALSE(PolygonContainsStrict(sq, {4, 2}));
    EXPECT_FALSE(PolygonContainsStrict(sq, {2, 0}));
    EXPECT_FALSE(PolygonContainsStrict(sq, {0, 1}));
    EXPECT_FALSE(PolygonContainsStrict(sq, {3, 4}));
    // On a vertex.
    for (const Vec2& v : sq.ring) EXPECT_FALSE(PolygonContainsStrict(sq, v));
    // Outside, including on the lines through the edges.
    EXPECT_FALSE(PolygonContainsStrict(sq, {5, 2}));
    EXPECT_FALSE(PolygonContainsStrict(sq, {-1, 0}));
    EXPECT_FALSE(PolygonContainsStrict(sq, {2, 4.5}));
    EXPECT_FALSE(PolygonContainsStrict(sq, {-3, -3}));
  }
  // A diagonal edge: (2, 2) lies exactly on the hypotenuse.
  const Polygon tri({{0, 0}, {4, 0}, {0, 4}});
  EXPECT_FALSE(PolygonContainsStrict(tri, {2, 2}));
  EXPECT_TRUE(PolygonContainsStrict(tri, {1.9, 1.9}));
  EXPECT_FALSE(PolygonContainsStrict(tri, {2.1, 2.1}));
}

TEST(PolygonContainsStrictTest, ConcaveLShapeBothOrientations) {
  for (const Polygon& l : {LShape(), Reversed(LShape())}) {
    EXPECT_TRUE(PolygonContainsStrict(l, {0.5, 3.0}));   // vertical arm
    EXPECT_TRUE(PolygonContainsStrict(l, {3.0, 0.5}));   // horizontal arm
    EXPECT_TRUE(PolygonContainsStrict(l, {0.5, 0.5}));   // corner square
    EXPECT_FALSE(PolygonContainsStrict(l, {3.0, 3.0}));  // the notch
    EXPECT_FALSE(PolygonContainsStrict(l, {1.5, 1.5}));
    // Inner edges and the reflex vertex.
    EXPECT_FALSE(PolygonContainsStrict(l, {1.0, 2.0}));
    EXPECT_FALSE(PolygonContainsStrict(l, {2.0, 1.0}));
    EXPECT_FALSE(PolygonContainsStrict(l, {1.0, 1.0}));
    // The ray from these points passes through vertices at y = 1 and y = 4.
    EXPECT_TRUE(PolygonContainsStrict(l, {0.5, 1.0}));
    EXPECT_FALSE(PolygonContainsStrict(l, {-0.5, 1.0}));
    EXPECT_FALSE(PolygonContainsStrict(l, {-0.5, 4.0}));
    EXPECT_FALSE(PolygonContainsStrict(l, {0.5, 4.0}));
  }
}

// --- Segments and quads ------------------------------------------------------------------

// SegmentsIntersect must not depend on the order of the segments or of their
// end points.
void ExpectSegments(Vec2 a, Vec2 b, Vec2 c, Vec2 d, bool expected) {
  EXPECT_EQ(SegmentsIntersect(a, b, c, d), expected);
  EXPECT_EQ(SegmentsIntersect(b, a, c, d), expected);
  EXPECT_EQ(SegmentsIntersect(a, b, d, c), expected);
  EXPECT_EQ(SegmentsIntersect(c, d, a, b), expected);
  EXPECT_EQ(SegmentsIntersect(d, c, b, a), expected);
}

TEST(SegmentsIntersectTest, Cases) {
  {
    SCOPED_TRACE("crossing");
    ExpectSegments({0, 0}, {2, 2}, {0, 2}, {2, 0}, true);
  }
  {
    SCOPED_TRACE("touching at an end point");
    ExpectSegments({0, 0}, {1, 0}, {1, 0}, {1, 1}, true);
  }
  {
    SCOPED_TRACE("end point on the other's interior (T)");
    ExpectSegments({0, 0}, {2, 0}, {1, 0}, {1, 5}, true);
  }
  {
    SCOPED_TRACE("collinear overlapping");
    ExpectSegments({0, 0}, {2, 0}, {1, 0}, {3, 0}, true);
    ExpectSegments({0, 0}, {4, 4}, {1, 1}, {2, 2}, true);  // one contains the other
  }
  {
    SCOPED_TRACE("collinear touching end to end");
    ExpectSegments({0, 0}, {1, 0}, {1, 0}, {2, 0}, true);
  }
  {
    SCOPED_TRACE("collinear disjoint");
    ExpectSegments({0, 0}, {1, 0}, {2, 0}, {3, 0}, false);
    ExpectSegments({0, 0}, {1, 1}, {2, 2}, {3, 3}, false);
  }
  {
    SCOPED_TRACE("parallel");
    ExpectSegments({0, 0}, {2, 0}, {0, 1}, {2, 1}, false);
  }
  {
    SCOPED_TRACE("lines cross but segments stop short");
    ExpectSegments({0, 0}, {1, 0}, {2, -1}, {2, 1}, false);
    ExpectSegments({0, 0}, {2, 2}, {3, 0}, {2, 0.999}, false);
  }
  {
    SCOPED_TRACE("a point as a segment");
    ExpectSegments({1, 0}, {1, 0}, {0, 0}, {2, 0}, true);
    ExpectSegments({1, 1}, {1, 1}, {0, 0}, {2, 0}, false);
  }
}

TEST(QuadsIntersectTest, Cases) {
  const Quad a = Box(0, 0, 0, 2, 1);                       // x in [-2, 2], y in [-1, 1]
  EXPECT_TRUE(QuadsIntersect(a, Box(3, 0, 0, 2, 1)));      // overlap
  EXPECT_TRUE(QuadsIntersect(a, Box(0, 0, 0, 0.5, 0.5)));  // one inside the other
  EXPECT_TRUE(QuadsIntersect(Box(0, 0, 0, 0.5, 0.5), a));
  EXPECT_TRUE(QuadsIntersect(a, Box(4, 0, 0, 2, 1)));  // edges touch at x = 2
  EXPECT_TRUE(QuadsIntersect(a, Box(0, 2, 0, 2, 1)));  // edges touch at y = 1
  EXPECT_TRUE(QuadsIntersect(a, Box(4, 2, 0, 2, 1)));  // corners touch
  EXPECT_FALSE(QuadsIntersect(a, Box(4.001, 0, 0, 2, 1)));
  EXPECT_FALSE(QuadsIntersect(a, Box(0, -2.5, 0, 2, 1)));
  EXPECT_FALSE(QuadsIntersect(a, Box(10, 10, 0.3, 2, 1)));

  // Rotated 45 degrees: a diamond near a square's corner. Its bounding box
  // overlaps the square in both cases; only the second one touches.
  const Quad sq = Box(0, 0, 0, 1, 1);
  EXPECT_FALSE(QuadsIntersect(sq, Box(1.9, 1.9, 0.25 * kPi, 1, 1)));
  EXPECT_FALSE(QuadsIntersect(Box(1.9, 1.9, 0.25 * kPi, 1, 1), sq));
  EXPECT_TRUE(QuadsIntersect(sq, Box(1.6, 1.6, 0.25 * kPi, 1, 1)));
  EXPECT_TRUE(QuadsIntersect(Box(1.6, 1.6, 0.25 * kPi, 1, 1), sq));
  // Diamond tip pushed into the square's right edge.
  EXPECT_TRUE(QuadsIntersect(sq, Box(2.3, 0, 0.25 * kPi, 1, 1)));
  EXPECT_FALSE(QuadsIntersect(sq, Box(2.5, 0, 0.25 * kPi, 1, 1)));
}

TEST(QuadIntersectsPolygonTest, TheEdgeSlabsOfADenseRingGiveTheFullLoopsAnswers) {
  // A densely drawn curved lane (the red connectors of nuPlan-like maps),
  // met by boxes of every size and heading, touching ones included: the
  // slabs give the answers of the loop over all edges.
  std::vector<Vec2> ring;
  for (int i = 0; i <= 100; ++i) {
    const double a = 0.5 * kPi * i / 100;
    ring.push_back({12 * std::cos(a), 12 * std::sin(a)});
  }
  for (int i = 100; i >= 0; --i) {
    const double a = 0.5 * kPi * i / 100;
    ring.push_back({8.8 * std::cos(a), 8.8 * std::sin(a)});
  }
  const Polygon dense(ring);
  ASSERT_NE(dense.slabs, nullptr);
  Polygon plain = dense;
  plain.slabs.reset();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int hits = 0, misses = 0;
  for (int k = 0; k < 20000; ++k) {
    const Quad q = Box(-2 + 16 * u(rng), -2 + 16 * u(rng), 2 * kPi * u(rng), 0.05 + 3 * u(rng),
                       0.05 + 1.5 * u(rng));
    const bool expected = QuadIntersectsPolygon(q, plain);
    ASSERT_EQ(QuadIntersectsPolygon(q, dense), expected) << k;
    (expected ? hits : misses) += 1;
  }
  // A box whose corner sits exactly on a vertex touches.
  const Vec2 v = ring[37];
  const Quad touching = {Vec2{v.x + 1, v.y + 1}, v, Vec2{v.x + 1, v.y - 0.0}, Vec2{v.x + 2, v.y}};
  EXPECT_EQ(QuadIntersectsPolygon(touching, dense), QuadIntersectsPolygon(touching, plain));
  EXPECT_GT(hits, 2000);
  EXPECT_GT(misses, 2000);
}

TEST(QuadIntersectsPolygonTest, Cases) {
  // Quad well inside a big polygon: no edges cross.
  EXPECT_TRUE(QuadIntersectsPolygon(Box(0, 0, 0.4, 2, 1), Rect(-100, -100, 100, 100)));
  // Polygon inside the quad.
  EXPECT_TRUE(QuadIntersectsPolygon(Box(0, 0, 0.4, 5, 5), Polygon({{0, 0}, {1, 0}, {0, 1}})));
  // Crossing.
  EXPECT_TRUE(QuadIntersectsPolygon(Box(4, 2, 0.3, 2, 1), Rect(0, 0, 4, 4)));
  // Touching along an edge counts.
  EXPECT_TRUE(QuadIntersectsPolygon(Box(6, 2, 0, 2, 1), Rect(0, 0, 4, 4)));
  // Disjoint, with and without overlapping bounding boxes.
  EXPECT_FALSE(QuadIntersectsPolygon(Box(20, 20, 0.3, 2, 1), Rect(0, 0, 4, 4)));
  EXPECT_FALSE(QuadIntersectsPolygon(Box(6.5, 2, 0, 2, 1), Rect(0, 0, 4, 4)));
  const Polygon tri({{0, 0}, {4, 0}, {0, 4}});
  EXPECT_FALSE(QuadIntersectsPolygon(Box(3.5, 3.5, 0.25 * kPi, 1, 0.5), tri));

  // Concave: the quad sits in the L's notch, inside its bounding box.
  for (const Polygon& l : {LShape(10.0, 1.0), Reversed(LShape(10.0, 1.0))}) {
    EXPECT_FALSE(QuadIntersectsPolygon(Box(6, 6, 0.3, 1, 1), l));
    EXPECT_TRUE(QuadIntersectsPolygon(Box(6, 0.5, 0.3, 1, 1), l));  // on the arm
    EXPECT_TRUE(QuadIntersectsPolygon(Box(2, 6, 0, 1, 1), l));      // touches x = 1
    EXPECT_FALSE(QuadIntersectsPolygon(Box(2.001, 6, 0, 1, 1), l));
  }
}

TEST(SegmentIntersectsQuadTest, Cases) {
  const Quad sq = Box(0, 0, 0.2, 1, 1);
  EXPECT_TRUE(SegmentIntersectsQuad({-0.1, 0}, {0.1, 0}, sq));  // inside
  EXPECT_TRUE(SegmentIntersectsQuad({-5, 0}, {5, 0}, sq));      // through
  EXPECT_FALSE(SegmentIntersectsQuad({-5, 3}, {5, 3}, sq));
}

TEST(DistanceToPolygonTest, ZeroInsideEuclideanOutside) {
  const Polygon l = LShape();
  EXPECT_EQ(DistanceToPolygon(l, {0.5, 0.5}), 0.0);
  EXPECT_EQ(DistanceToPolygon(l, {1.0, 2.0}), 0.0);  // boundary
  EXPECT_DOUBLE_EQ(DistanceToPolygon(l, {3.0, 3.0}), 2.0);
  EXPECT_DOUBLE_EQ(DistanceToPolygon(l, {7.0, 5.0}), 5.0);  // corner (4, 1)
}

// --- Polyline ------------------------------------------------------------------------------

struct BruteNearest {
  double distance = std::numeric_limits<double>::infinity();
  double project = 0.0;
  bool ambiguous = false;  // two segments nearly tie with different arc lengths
};

BruteNearest BruteForce(const std::vector<Vec2>& pts, Vec2 p) {
  struct Hit {
    double d, s;
  };
  std::vector<Hit> hits;
  double s0 = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec2 ab = pts[i + 1] - pts[i];
    const double len = Norm(ab);
    const double t = std::clamp(Dot(p - pts[i], ab) / Dot(ab, ab), 0.0, 1.0);
    hits.push_back({Norm(p - (pts[i] + t * ab)), s0 + t * len});
    s0 += len;
  }
  BruteNearest best;
  for (const Hit& h : hits) {
    if (h.d < best.distance) best = {h.d, h.s, false};
  }
  for (const Hit& h : hits) {
    if (h.d - best.distance < 1e-9 && std::abs(h.s - best.project) > 1e-9) best.ambiguous = true;
  }
  return best;
}

void CompareWithBruteForce(const Polyline& line, const std::vector<Vec2>& points,
                           const std::vector<Vec2>& queries, double tol) {
  int compared = 0;
  for (const Vec2& q : queries) {
    const BruteNearest want = BruteForce(points, q);
    ASSERT_NEAR(line.Distance(q), want.distance, tol) << q.x << ", " << q.y;
    if (want.ambiguous) continue;
    ASSERT_NEAR(line.Project(q), want.project, tol) << q.x << ", " << q.y;
    ++compared;
  }
  EXPECT_GT(compared, static_cast<int>(queries.size()) * 9 / 10);
}

TEST(PolylineTest, LShapedLineKnownPoints) {
  const Polyline line({{0, 0}, {10, 0}, {10, 10}});
  EXPECT_EQ(line.length(), 20.0);
  EXPECT_EQ(line.Project({5, 1}), 5.0);
  EXPECT_EQ(line.Distance({5, 1}), 1.0);
  EXPECT_EQ(line.Project({12, 5}), 15.0);
  EXPECT_EQ(line.Distance({12, 5}), 2.0);
  // Before the start and past the end.
  EXPECT_EQ(line.Project({-5, 0}), 0.0);
  EXPECT_EQ(line.Distance({-5, 0}), 5.0);
  EXPECT_EQ(line.Project({-3, -4}), 0.0);
  EXPECT_EQ(line.Distance({-3, -4}), 5.0);
  EXPECT_EQ(line.Project({10, 15}), 20.0);
  EXPECT_EQ(line.Distance({10, 15}), 5.0);
  EXPECT_EQ(line.Project({13, 14}), 20.0);
  EXPECT_EQ(line.Distance({13, 14}), 5.0);
  // Outside the corner: both segments end there.
  EXPECT_EQ(line.Project({13, -4}), 10.0);
  EXPECT_EQ(line.Distance({13, -4}), 5.0);
  // Far away (1 km).
  EXPECT_EQ(line.Project({1000, 1000}), 20.0);
  EXPECT_DOUBLE_EQ(line.Distance({1000, 1000}), std::hypot(990.0, 990.0));
  EXPECT_EQ(line.Project({-1000, -1000}), 0.0);
  EXPECT_DOUBLE_EQ(line.Distance({-1000, -1000}), std::hypot(1000.0, 1000.0));
  EXPECT_EQ(line.Project({1000, 5}), 15.0);
  EXPECT_EQ(line.Distance({1000, 5}), 990.0);
  EXPECT_EQ(line.Project({5, -1000}), 5.0);
  EXPECT_EQ(line.Distance({5, -1000}), 1000.0);
  EXPECT_EQ(line.Project({-1000, 5}), 0.0);
  EXPECT_DOUBLE_EQ(line.Distance({-1000, 5}), std::hypot(1000.0, 5.0));
  // On the line.
  EXPECT_EQ(line.Distance({10, 3}), 0.0);
  EXPECT_EQ(line.Project({10, 3}), 13.0);
}

// Equidistant from two segments: the first one wins, as in shapely, whatever
// order the grid visits them in.
TEST(PolylineTest, TiesGoToTheFirstSegment) {
  const Polyline l({{0, 0}, {10, 0}, {10, 10}});
  EXPECT_EQ(l.Distance({5, 5}), 5.0);
  EXPECT_EQ(l.Project({5, 5}), 5.0);
  const Polyline reversed({{10, 10}, {10, 0}, {0, 0}});
  EXPECT_EQ(reversed.Distance({5, 5}), 5.0);
  EXPECT_EQ(reversed.Project({5, 5}), 5.0);
  const Polyline far({{0, 0}, {100, 0}, {100, 100}, {0, 100}});
  EXPECT_EQ(far.Project({50, 50}), 50.0);  // three segments at 50
}

TEST(PolylineTest, LShapedLineMatchesBruteForce) {
  const std::vector<Vec2> pts = {{0, 0}, {10, 0}, {10, 10}};
  const Polyline line(pts);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> near(-20.0, 30.0), far(-1000.0, 1000.0);
  std::vector<Vec2> queries;
  for (int i = 0; i < 5000; ++i) queries.push_back({near(rng), near(rng)});
  for (int i = 0; i < 2000; ++i) queries.push_back({far(rng), far(rng)});
  CompareWithBruteForce(line, pts, queries, 1e-9);
}

// A long winding line spans many grid cells: the ring search must still find
// the nearest segment.
TEST(PolylineTest, WindingLineMatchesBruteForce) {
  std::vector<Vec2> pts;
  for (int i = 0; i <= 400; ++i) {
    const double s = i * 0.5;
    pts.push_back({s, 15.0 * std::sin(s / 9.0) + 3.0 * std::sin(s / 2.1)});
  }
  const Polyline line(pts);
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> x(-30.0, 230.0), y(-50.0, 50.0), far(-1000.0, 1000.0);
  std::vector<Vec2> queries;
  for (int i = 0; i < 3000; ++i) queries.push_back({x(rng), y(rng)});
  for (int i = 0; i < 1000; ++i) queries.push_back({far(rng), far(rng)});
  for (const Vec2& p : pts) queries.push_back(p);
  CompareWithBruteForce(line, pts, queries, 1e-9);
}

TEST(PolylineTest, WithinDistanceAgreesWithDistance) {
  std::vector<Vec2> pts;
  for (int i = 0; i <= 200; ++i) pts.push_back({i * 0.7, 10.0 * std::cos(i * 0.05)});
  for (const std::vector<Vec2>& line_pts : {pts, std::vector<Vec2>{{0, 0}, {10, 0}, {10, 10}}}) {
    const Polyline line(line_pts);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> x(-20.0, 160.0), y(-30.0, 30.0), r(0.0, 12.0);
    for (int i = 0; i < 5000; ++i) {
      const Vec2 q{x(rng), y(rng)};
      const double radius = r(rng);
      const double d = BruteForce(line_pts, q).distance;
      if (std::abs(d - radius) < 1e-9) continue;
      ASSERT_EQ(line.WithinDistance(q, radius), d < radius)
          << q.x << ", " << q.y << " r " << radius << " d " << d;
    }
    // Exactly on the line, radius 0; and far away with a huge radius.
    EXPECT_TRUE(line.WithinDistance(line_pts[1], 0.0));
    EXPECT_TRUE(line.WithinDistance({5000, 5000}, 1e4));
    EXPECT_FALSE(line.WithinDistance({5000, 5000}, 100.0));
  }
  EXPECT_TRUE(Polyline({{3, 4}}).WithinDistance({0, 0}, 5.0));
  EXPECT_FALSE(Polyline({{3, 4}}).WithinDistance({0, 0}, 4.9));
  EXPECT_FALSE(Polyline().WithinDistance({0, 0}, 1e9));
}

TEST(PolylineTest, DegenerateLines) {
  const Polyline one({{3, 4}});
  EXPECT_EQ(one.length(), 0.0);
  EXPECT_EQ(one.Project({10, 10}), 0.0);
  EXPECT_EQ(one.Distance({0, 0}), 5.0);
  const Polyline empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.length(), 0.0);
  // A repeated point makes a zero-length segment; the rest still works.
  const Polyline dup({{0, 0}, {0, 0}, {4, 0}});
  EXPECT_EQ(dup.length(), 4.0);
  EXPECT_EQ(dup.Project({2, 1}), 2.0);
  EXPECT_EQ(dup.Distance({2, 1}), 1.0);
}

// --- GridIndex -----------------------------------------------------------------------------

TEST(GridIndexTest, ForEachNearIsSupersetOfContainingBoxes) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> pos(0.0, 100.0), size(0.0, 15.0), query(-10.0, 120.0);
  std::vector<Aabb> boxes;
  for (int i = 0; i < 300; ++i) {
    Aabb b;
    const Vec2 c{pos(rng), pos(rng)};
    b.Extend(c);
    b.Extend(c + Vec2{size(rng), size(rng)});
    boxes.push_back(b);
  }
  std::vector<Vec2> queries;
  for (int i = 0; i < 3000; ++i) queries.push_back({query(rng), query(rng)});
  // Box corners and edge points: containment is closed.
  for (const Aabb& b : boxes) {
    queries.push_back({b.min_x, b.min_y});
    queries.push_back({b.max_x, b.max_y});
    queries.push_back({b.min_x, b.max_y});
    queries.push_back({b.max_x, 0.5 * (b.min_y + b.max_y)});
  }
  for (const double cell : {0.7, 5.0, 40.0, 1000.0}) {
    SCOPED_TRACE(cell);
    const GridIndex index(boxes, cell);
    ASSERT_FALSE(index.empty());
    std::size_t found_total = 0, containing_total = 0;
    for (const Vec2& q : queries) {
      std::vector<int> found;
      index.ForEachNear(q, [&](int i) { found.push_back(i); });
      const std::set<int> unique(found.begin(), found.end());
      ASSERT_EQ(unique.size(), found.size()) << "an index came twice";
      for (int i : found) ASSERT_TRUE(i >= 0 && i < static_cast<int>(boxes.size()));
      for (int i = 0; i < static_cast<int>(boxes.size()); ++i) {
        if (boxes[i].Contains(q)) {
          ++containing_total;
          ASSERT_TRUE(unique.count(i)) << "box " << i << " misses " << q.x << ", " << q.y;
        }
      }
      found_total += found.size();
    }
    EXPECT_GE(found_total, containing_total);
    EXPECT_GT(containing_total, 0u);
  }
}

TEST(GridIndexTest, EmptyIndex) {
  const GridIndex index({}, 5.0);
  EXPECT_TRUE(index.empty());
  int calls = 0;
  index.ForEachNear({0, 0}, [&](int) { ++calls; });
  EXPECT_EQ(calls, 0);
  const GridIndex def;
  def.ForEachNear({0, 0}, [&](int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace gtrs::core

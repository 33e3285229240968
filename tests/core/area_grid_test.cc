#include "core/area_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace gtrs::core {
namespace {

using Cell = GridAnswer;

bool AnyContains(const std::vector<Polygon>& polys, Vec2 p) {
  for (const Polygon& poly : polys)
    if (PolygonContainsStrict(poly, p)) return true;
  return false;
}

// A curved road as nuPlan draws it: both kerbs sampled every few metres.
Polygon CurvedRoad(Vec2 centre, double radius, double width, double from, double to, int samples) {
  std::vector<Vec2> ring;
  for (int i = 0; i <= samples; ++i) {
    const double a = from + (to - from) * i / samples;
    ring.push_back({centre.x + (radius + width / 2) * std::cos(a),
                    centre.y + (radius + width / 2) * std::sin(a)});
  }
  for (int i = samples; i >= 0; --i) {
    const double a = from + (to - from) * i / samples;
    ring.push_back({centre.x + (radius - width / 2) * std::cos(a),
                    centre.y + (radius - width / 2) * std::sin(a)});
  }
  return Polygon(ring);
}

// Polygons sharing edges (roadblocks meeting an intersection), a dense
// curve, a concave L, a self-touching bow tie and a degenerate sliver, all
// shifted by `offset` (UTM-sized coordinates in one test).
std::vector<Polygon> RoadScene(Vec2 offset) {
  const auto shift = [&](std::vector<Vec2> ring) {
    for (Vec2& v : ring) v = v + offset;
    return Polygon(ring);
  };
  std::vector<Polygon> polys;
  polys.push_back(shift({{-60, -3.5}, {-10, -3.5}, {-10, 3.5}, {-60, 3.5}}));
  polys.push_back(shift({{-10, -10}, {10, -10}, {10, 10}, {-10, 10}}));  // the intersection
  polys.push_back(shift({{10, -3.5}, {60, -3.5}, {60, 3.5}, {10, 3.5}}));
  polys.push_back(shift({{0, 10}, {4, 10}, {4, 40}, {12, 40}, {12, 44}, {0, 44}}));
  polys.push_back(shift({{-40, 20}, {-20, 40}, {-20, 20}, {-40, 40}}));  // bow tie
  polys.push_back(shift({{-50, -20}, {-30, -20}, {-40, -20}}));          // no area
  std::vector<Vec2> curve = CurvedRoad({0, -10}, 30, 7, -std::numbers::pi / 2, 0, 200).ring;
  polys.push_back(shift(curve));
  return polys;
}

constexpr int kUniformProbes = 20000;

// Points where the grid could go wrong: on and just beside every vertex and
// edge, and cell corners, besides uniform ones.
std::vector<Vec2> Probes(const std::vector<Polygon>& polys, std::mt19937_64& rng) {
  Aabb box;  // where the grid reaches
  for (const Polygon& p : polys) box.Extend(p.box);
  std::vector<Vec2> out;
  std::uniform_real_distribution<double> ux(box.min_x, box.max_x), uy(box.min_y, box.max_y);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int i = 0; i < kUniformProbes; ++i) out.push_back({ux(rng), uy(rng)});
  for (const Polygon& poly : polys) {
    const size_t n = poly.ring.size();
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
      const Vec2 a = poly.ring[j], b = poly.ring[i];
      out.push_back(a);
      for (int k = 0; k < 4; ++k) {
        const double t = u01(rng);
        const Vec2 on = a + t * (b - a);
        out.push_back(on);
        for (double d : {1e-12, 1e-9, 1e-7, 1e-3, 0.3}) {
          out.push_back({on.x + d, on.y});
          out.push_back({on.x - d, on.y});
          out.push_back({on.x, on.y + d});
          out.push_back({on.x, on.y - d});
        }
      }
    }
  }
  return out;
}

// (Probes() puts its uniform points first.)
void ExpectExact(const std::vector<Polygon>& polys, const AreaGrid& grid,
                 const std::vector<Vec2>& probes) {
  int decided_uniform = 0, inside = 0, outside = 0;
  for (size_t i = 0; i < probes.size(); ++i) {
    const Vec2 p = probes[i];
    const Cell c = grid.Classify(p);
    if (c == Cell::kNear) continue;
    decided_uniform += i < kUniformProbes;
    (c == Cell::kInside ? inside : outside) += 1;
    ASSERT_EQ(c == Cell::kInside, AnyContains(polys, p))
        << "at (" << p.x << ", " << p.y << ") the grid says "
        << (c == Cell::kInside ? "inside" : "outside");
  }
  // The grid answers most points itself, or it is no index.
  EXPECT_GT(decided_uniform, 0.9 * kUniformProbes);
  EXPECT_GT(inside, 1000);
  EXPECT_GT(outside, 1000);
}

TEST(AreaGrid, AgreesWithTheExactTestEverywhereItAnswers) {
  std::mt19937_64 rng(7);
  const std::vector<Polygon> polys = RoadScene({0, 0});
  const Aabb region{-70, -50, 70, 50};
  const AreaGrid grid(polys, region, 0.5);
  ASSERT_FALSE(grid.empty());
  ExpectExact(polys, grid, Probes(polys, rng));
}

TEST(AreaGrid, StaysExactAtUtmCoordinates) {
  std::mt19937_64 rng(8);
  const Vec2 utm{664'396.0, 3'997'519.0};  // nuPlan's Las Vegas maps
  const std::vector<Polygon> polys = RoadScene(utm);
  const Aabb region{utm.x - 70, utm.y - 50, utm.x + 70, utm.y + 50};
  const AreaGrid grid(polys, region, 0.5);
  ExpectExact(polys, grid, Probes(polys, rng));
}

TEST(AreaGrid, CellsOnABoundaryAreNeverDecided) {
  // A square whose edges run along cell borders: points on them are not
  // strictly inside, and the cells either side must not say so.
  const std::vector<Polygon> polys = {Polygon({{0, 0}, {10, 0}, {10, 10}, {0, 10}})};
  const AreaGrid grid(polys, Aabb{-5, -5, 15, 15}, 0.5);
  for (double t = 0.0; t <= 10.0; t += 0.25) {
    for (const Vec2 p : {Vec2{t, 0}, Vec2{t, 10}, Vec2{0, t}, Vec2{10, t}})
      EXPECT_EQ(grid.Classify(p), Cell::kNear) << p.x << ", " << p.y;
  }
  EXPECT_EQ(grid.Classify({5, 5}), Cell::kInside);
  // Beyond every polygon's box the grid does not reach.
  EXPECT_EQ(grid.Classify({5, 10.75}), Cell::kNear);
  // Inside the box of an L but outside the L.
  const AreaGrid l({Polygon({{0, 0}, {10, 0}, {10, 2}, {2, 2}, {2, 10}, {0, 10}})},
                   Aabb{-5, -5, 15, 15}, 0.5);
  EXPECT_EQ(l.Classify({6, 6}), Cell::kOutside);
  EXPECT_EQ(l.Classify({1, 6}), Cell::kInside);
  EXPECT_EQ(l.Classify({2, 6}), Cell::kNear);
}

TEST(AreaGrid, AnswersNearOutsideItsRegionAndForBadInput) {
  const std::vector<Polygon> polys = RoadScene({0, 0});
  const AreaGrid grid(polys, Aabb{-20, -20, 20, 20}, 0.5);
  EXPECT_EQ(grid.Classify({0, 0}), Cell::kInside);
  EXPECT_EQ(grid.Classify({50, 0}), Cell::kNear);  // inside a polygon, outside the region
  EXPECT_EQ(grid.Classify({std::nan(""), 0}), Cell::kNear);
  EXPECT_TRUE(AreaGrid({}, Aabb{-20, -20, 20, 20}, 0.5).empty());
  EXPECT_TRUE(AreaGrid(polys, Aabb{}, 0.5).empty());  // an empty region
  EXPECT_TRUE(AreaGrid(polys, Aabb{-20, -20, 20, 20}, 0.0).empty());
  EXPECT_EQ(AreaGrid(polys, Aabb{}, 0.5).Classify({0, 0}), Cell::kNear);
}

TEST(AreaGrid, AHugeRegionGetsCoarserCellsNotMoreMemory) {
  const std::vector<Polygon> polys = {Polygon({{0, 0}, {5000, 0}, {5000, 5000}, {0, 5000}})};
  const AreaGrid grid(polys, Aabb{0, 0, 5000, 5000}, 0.5);
  EXPECT_LE(grid.cells_x() * grid.cells_y(), int64_t{1} << 22);
  EXPECT_EQ(grid.Classify({2500, 2500}), Cell::kInside);
}

// A route centerline: a straight, a dense curve and a long diagonal.
std::vector<Vec2> Centerline(Vec2 offset) {
  std::vector<Vec2> line;
  for (int i = 0; i <= 20; ++i) line.push_back(Vec2{-60.0 + 2.5 * i, -7.0} + offset);
  for (int i = 1; i <= 150; ++i) {
    const double a = -std::numbers::pi / 2 + 0.5 * std::numbers::pi * i / 150;
    line.push_back(Vec2{-10.0 + 23 * std::cos(a), 16.0 + 23 * std::sin(a)} + offset);
  }
  line.push_back(Vec2{-40.0, 60.0} + offset);  // 45 m at an angle
  return line;
}

void ExpectBandExact(const std::vector<Vec2>& points, double radius, const Aabb& region) {
  const Polyline line(points);
  const BandGrid grid(points, radius, region, 0.25);
  ASSERT_FALSE(grid.empty());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(region.min_x, region.max_x);
  std::uniform_real_distribution<double> uy(region.min_y, region.max_y);
  std::uniform_real_distribution<double> u01(0.0, 1.0), angle(0.0, 2 * std::numbers::pi);
  std::vector<Vec2> probes;
  for (int i = 0; i < 20000; ++i) probes.push_back({ux(rng), uy(rng)});
  // Around the band's edges: at radius +- tiny amounts from the line.
  for (int i = 0; i < 20000; ++i) {
    const size_t s = static_cast<size_t>(u01(rng) * static_cast<double>(points.size() - 1));
    const Vec2 on = points[s] + u01(rng) * (points[s + 1] - points[s]);
    const double d = radius + (u01(rng) - 0.5) * (i % 2 ? 1e-6 : 0.6);
    const double a = angle(rng);
    probes.push_back({on.x + d * std::cos(a), on.y + d * std::sin(a)});
  }
  int inside = 0, outside = 0;
  for (const Vec2& p : probes) {
    const GridAnswer c = grid.Classify(p);
    if (c == GridAnswer::kNear) continue;
    (c == GridAnswer::kInside ? inside : outside) += 1;
    ASSERT_EQ(c == GridAnswer::kInside, line.WithinDistance(p, radius))
        << "at (" << p.x << ", " << p.y << ")";
  }
  EXPECT_GT(inside, 2000);
  EXPECT_GT(outside, 15000);
}

TEST(BandGrid, AgreesWithWithinDistanceEverywhereItAnswers) {
  ExpectBandExact(Centerline({0, 0}), 0.5, Aabb{-70, -20, 30, 70});
}

TEST(BandGrid, StaysExactAtUtmCoordinates) {
  const Vec2 utm{664'396.0, 3'997'519.0};
  ExpectBandExact(Centerline(utm), 0.5, Aabb{utm.x - 70, utm.y - 20, utm.x + 30, utm.y + 70});
}

TEST(BandGrid, OnePointLinesAndBadInput) {
  const BandGrid dot({{1, 1}}, 0.5, Aabb{-5, -5, 5, 5}, 0.25);
  EXPECT_EQ(dot.Classify({1, 1}), GridAnswer::kInside);
  EXPECT_EQ(dot.Classify({3, 3}), GridAnswer::kOutside);
  EXPECT_EQ(dot.Classify({1.5, 1}), GridAnswer::kNear);  // on the circle
  EXPECT_EQ(dot.Classify({20, 1}), GridAnswer::kNear);   // beyond the grid
  EXPECT_TRUE(BandGrid({}, 0.5, Aabb{-5, -5, 5, 5}, 0.25).empty());
  EXPECT_TRUE(BandGrid({{1, 1}}, 0.0, Aabb{-5, -5, 5, 5}, 0.25).empty());
  EXPECT_TRUE(BandGrid({{1, 1}}, 0.5, Aabb{}, 0.25).empty());
}

}  // namespace
}  // namespace gtrs::core

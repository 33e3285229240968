#pragma once

// Cell grids that answer scoring's hottest geometric questions in constant
// time for points away from every boundary, whatever the vertex counts:
// - AreaGrid: does some polygon of a set strictly contain p? (the drivable
//   area, intersections, route lanes: some 1.3 million questions per scene
//   of 8192 candidates);
// - BandGrid: does p lie within a radius of a polyline? (lane keeping's
//   distance to the route centerline).
// Each cell is known to answer yes everywhere, no everywhere, or is near a
// boundary; only points in near cells (and outside the grid) need the exact
// test.
//
// Exact by construction, with kGridMarginM to spare: it absorbs the rounding of
// a point's cell index and of the cells' corners.

#include <cstdint>
#include <vector>

#include "core/geometry.h"

namespace gtrs::core {

// The square cells of a grid over a region.
struct CellFrame {
  Vec2 origin;
  double cell = 1.0, inv_cell = 1.0;
  int64_t cells_x = 0, cells_y = 0;

  // Covers `region` with cells of `cell_m`, coarser where the region would
  // need more than 2^22 of them; empty for an empty or non-finite region.
  static CellFrame Over(const Aabb& region, double cell_m);
  bool empty() const { return cells_x == 0; }
  size_t size() const { return static_cast<size_t>(cells_x * cells_y); }
  // The cell holding p; false outside the grid (and for NaN).
  bool Index(Vec2 p, size_t* k) const {
    const double fx = (p.x - origin.x) * inv_cell, fy = (p.y - origin.y) * inv_cell;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < cells_x && fy < cells_y)) return false;
    *k = static_cast<size_t>(static_cast<int64_t>(fy) * cells_x + static_cast<int64_t>(fx));
    return true;
  }
  // Column and row of a coordinate, clamped to [-1, cells]; both monotone.
  int64_t Column(double x) const;
  int64_t Row(double y) const;
  Vec2 Centre(int64_t c, int64_t r) const {
    return {origin.x + (static_cast<double>(c) + 0.5) * cell,
            origin.y + (static_cast<double>(r) + 0.5) * cell};
  }
};

enum class GridAnswer : uint8_t { kNear = 0, kInside = 1, kOutside = 2 };
inline constexpr double kGridMarginM = 1e-6;

class AreaGrid {
 public:
  AreaGrid() = default;
  // Covers `region` (clipped to the polygons' boxes) with cells of `cell_m`;
  // an empty or non-finite region gives a grid that answers kNear everywhere.
  // A cell no polygon edge comes within kGridMarginM of is wholly inside or
  // wholly outside each polygon, as its centre is.
  AreaGrid(const std::vector<Polygon>& polygons, Aabb region, double cell_m);

  // kInside: some polygon strictly contains p; kOutside: none does; kNear:
  // the grid cannot tell (ask the polygons).
  GridAnswer Classify(Vec2 p) const {
    size_t k;
    return frame_.Index(p, &k) ? cells_[k] : GridAnswer::kNear;
  }
  bool empty() const { return frame_.empty(); }
  int64_t cells_x() const { return frame_.cells_x; }
  int64_t cells_y() const { return frame_.cells_y; }

 private:
  CellFrame frame_;
  std::vector<GridAnswer> cells_;
};

class BandGrid {
 public:
  BandGrid() = default;
  // Cells of `cell_m` over `region`: kInside where every point lies within
  // `radius` of the polyline (Polyline::WithinDistance true), kOutside where
  // none does. A cell is inside when its four corners lie within radius of
  // one segment (the distance to a segment is convex), outside when its
  // centre is further than radius plus half its diagonal from all of them.
  BandGrid(const std::vector<Vec2>& line, double radius, const Aabb& region, double cell_m);

  GridAnswer Classify(Vec2 p) const {
    size_t k;
    return frame_.Index(p, &k) ? cells_[k] : GridAnswer::kNear;
  }
  bool empty() const { return frame_.empty(); }

 private:
  CellFrame frame_;
  std::vector<GridAnswer> cells_;
};

}  // namespace gtrs::core

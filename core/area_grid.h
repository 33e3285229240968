#pragma once

// "Does some polygon of a set strictly contain p?" in constant time for
// points away from every boundary, whatever the polygons' vertex counts.
// A grid of square cells over a region, each cell known to lie strictly
// inside some polygon, outside all of them, or near an edge; only points in
// near cells (and outside the region) need the exact test. Scoring 8192
// candidates asks this some 1.3 million times per scene.
//
// Exact by construction: a cell is marked near when any edge passes within
// kMarginM of it, so a cell that is not near has no boundary on it and all
// its points share the parity of its centre, which PolygonContainsStrict
// decides. kMarginM also absorbs the rounding of a point's cell index.

#include <cstdint>
#include <vector>

#include "core/geometry.h"

namespace gtrs::core {

class AreaGrid {
 public:
  enum class Cell : uint8_t { kNear = 0, kInside = 1, kOutside = 2 };
  static constexpr double kMarginM = 1e-6;

  AreaGrid() = default;
  // Covers `region` (clipped to the polygons' boxes) with cells of
  // `cell_m`; an empty or non-finite region gives a grid that answers kNear
  // everywhere.
  AreaGrid(const std::vector<Polygon>& polygons, Aabb region, double cell_m);

  // kInside: some polygon strictly contains p; kOutside: none does; kNear:
  // the grid cannot tell (ask the polygons).
  Cell Classify(Vec2 p) const {
    if (cells_x_ == 0) return Cell::kNear;
    const double fx = (p.x - origin_.x) * inv_cell_, fy = (p.y - origin_.y) * inv_cell_;
    // Written so that NaN fails too.
    if (!(fx >= 0.0 && fy >= 0.0 && fx < cells_x_ && fy < cells_y_)) return Cell::kNear;
    return cells_[static_cast<size_t>(static_cast<int64_t>(fy) * cells_x_ +
                                      static_cast<int64_t>(fx))];
  }
  bool empty() const { return cells_x_ == 0; }
  int64_t cells_x() const { return cells_x_; }
  int64_t cells_y() const { return cells_y_; }

 private:
  Vec2 origin_;
  double cell_ = 1.0, inv_cell_ = 1.0;
  int64_t cells_x_ = 0, cells_y_ = 0;
  std::vector<Cell> cells_;
};

}  // namespace gtrs::core

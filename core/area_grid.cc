#include "core/area_grid.h"

#include <algorithm>
#include <cmath>

namespace gtrs::core {

namespace {

// More cells than this (a 1-km square at 0.5 m) and the cells grow instead.
constexpr int64_t kMaxCells = int64_t{1} << 22;

}  // namespace

AreaGrid::AreaGrid(const std::vector<Polygon>& polygons, Aabb region, double cell_m) {
  Aabb all;
  for (const Polygon& p : polygons)
    if (!p.ring.empty()) all.Extend(p.box);
  // Outside every polygon's box the answer is kOutside, but points there
  // are rare enough to be left to the exact test.
  region.min_x = std::max(region.min_x, all.min_x);
  region.min_y = std::max(region.min_y, all.min_y);
  region.max_x = std::min(region.max_x, all.max_x);
  region.max_y = std::min(region.max_y, all.max_y);
  if (!(cell_m > 0.0) || !std::isfinite(region.min_x) || !std::isfinite(region.min_y) ||
      !std::isfinite(region.max_x) || !std::isfinite(region.max_y) ||
      region.max_x <= region.min_x || region.max_y <= region.min_y)
    return;
  const double w = region.max_x - region.min_x, h = region.max_y - region.min_y;
  while (std::ceil(w / cell_m) * std::ceil(h / cell_m) > static_cast<double>(kMaxCells))
    cell_m *= 2.0;
  origin_ = {region.min_x, region.min_y};
  cell_ = cell_m;
  inv_cell_ = 1.0 / cell_m;
  cells_x_ = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(w / cell_m)));
  cells_y_ = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(h / cell_m)));
  const size_t n = static_cast<size_t>(cells_x_ * cells_y_);

  std::vector<uint8_t> near(n, 0), inside(n, 0);
  std::vector<int32_t> stamp(n, -1);  // the last polygon whose boundary came near the cell
  const double m = kMarginM;
  // Cell index ranges, clamped to the grid; empty when lo > hi.
  const auto col = [&](double x) {
    return std::clamp<int64_t>(static_cast<int64_t>(std::floor((x - origin_.x) * inv_cell_)), -1,
                               cells_x_);
  };
  const auto row = [&](double y) {
    return std::clamp<int64_t>(static_cast<int64_t>(std::floor((y - origin_.y) * inv_cell_)), -1,
                               cells_y_);
  };

  for (size_t pi = 0; pi < polygons.size(); ++pi) {
    const Polygon& poly = polygons[pi];
    const size_t nv = poly.ring.size();
    if (nv == 0) continue;
    const int32_t id = static_cast<int32_t>(pi);
    // Every cell whose closed square, grown by m, the edge reaches (a
    // superset of the cells within m of it: x gets 2 m, for the rounding of
    // the clipped ends).
    for (size_t i = 0, j = nv - 1; i < nv; j = i++) {
      const Vec2 a = poly.ring[j], b = poly.ring[i];
      const int64_t r0 = std::max<int64_t>(0, row(std::min(a.y, b.y) - m));
      const int64_t r1 = std::min<int64_t>(cells_y_ - 1, row(std::max(a.y, b.y) + m));
      for (int64_t r = r0; r <= r1; ++r) {
        double x_lo = std::min(a.x, b.x), x_hi = std::max(a.x, b.x);
        const double dy = b.y - a.y;
        if (dy != 0.0) {
          const double band_lo = origin_.y + static_cast<double>(r) * cell_ - m;
          const double band_hi = origin_.y + static_cast<double>(r + 1) * cell_ + m;
          double t0 = (band_lo - a.y) / dy, t1 = (band_hi - a.y) / dy;
          if (t0 > t1) std::swap(t0, t1);
          t0 = std::clamp(t0, 0.0, 1.0);
          t1 = std::clamp(t1, 0.0, 1.0);
          const double xa = a.x + t0 * (b.x - a.x), xb = a.x + t1 * (b.x - a.x);
          x_lo = std::max(x_lo, std::min(xa, xb));
          x_hi = std::min(x_hi, std::max(xa, xb));
        }
        const int64_t c0 = std::max<int64_t>(0, col(x_lo - 2.0 * m));
        const int64_t c1 = std::min<int64_t>(cells_x_ - 1, col(x_hi + 2.0 * m));
        for (int64_t c = c0; c <= c1; ++c) {
          const size_t k = static_cast<size_t>(r * cells_x_ + c);
          near[k] = 1;
          stamp[k] = id;
        }
      }
    }
    // Cells this boundary never came near: runs of them along a row share
    // their centre's side of it.
    const int64_t r0 = std::max<int64_t>(0, row(poly.box.min_y - m));
    const int64_t r1 = std::min<int64_t>(cells_y_ - 1, row(poly.box.max_y + m));
    const int64_t c0 = std::max<int64_t>(0, col(poly.box.min_x - m));
    const int64_t c1 = std::min<int64_t>(cells_x_ - 1, col(poly.box.max_x + m));
    for (int64_t r = r0; r <= r1; ++r) {
      int64_t c = c0;
      while (c <= c1) {
        const size_t k = static_cast<size_t>(r * cells_x_ + c);
        if (stamp[k] == id) {
          ++c;
          continue;
        }
        int64_t end = c;
        while (end + 1 <= c1 && stamp[static_cast<size_t>(r * cells_x_ + end + 1)] != id) ++end;
        const Vec2 centre{origin_.x + (static_cast<double>(c) + 0.5) * cell_,
                          origin_.y + (static_cast<double>(r) + 0.5) * cell_};
        if (PolygonContainsStrict(poly, centre))
          std::fill(inside.begin() + static_cast<ptrdiff_t>(k),
                    inside.begin() + static_cast<ptrdiff_t>(k + (end - c) + 1), uint8_t{1});
        c = end + 1;
      }
    }
  }
  cells_.resize(n);
  for (size_t k = 0; k < n; ++k)
    cells_[k] = inside[k] ? Cell::kInside : near[k] ? Cell::kNear : Cell::kOutside;
}

}  // namespace gtrs::core

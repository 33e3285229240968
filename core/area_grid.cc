#include "core/area_grid.h"

#include <algorithm>
#include <cmath>

namespace gtrs::core {

namespace {

// More cells than this (a 1-km square at 0.5 m) and the cells grow instead.
constexpr int64_t kMaxCells = int64_t{1} << 22;

}  // namespace

CellFrame CellFrame::Over(const Aabb& region, double cell_m) {
  CellFrame f;
  if (!(cell_m > 0.0) || !std::isfinite(region.min_x) || !std::isfinite(region.min_y) ||
      !std::isfinite(region.max_x) || !std::isfinite(region.max_y) ||
      region.max_x <= region.min_x || region.max_y <= region.min_y)
    return f;
  const double w = region.max_x - region.min_x, h = region.max_y - region.min_y;
  while (std::ceil(w / cell_m) * std::ceil(h / cell_m) > static_cast<double>(kMaxCells))
    cell_m *= 2.0;
  f.origin = {region.min_x, region.min_y};
  f.cell = cell_m;
  f.inv_cell = 1.0 / cell_m;
  f.cells_x = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(w / cell_m)));
  f.cells_y = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(h / cell_m)));
  return f;
}

int64_t CellFrame::Column(double x) const {
  return std::clamp<int64_t>(static_cast<int64_t>(std::floor((x - origin.x) * inv_cell)), -1,
                             cells_x);
}

int64_t CellFrame::Row(double y) const {
  return std::clamp<int64_t>(static_cast<int64_t>(std::floor((y - origin.y) * inv_cell)), -1,
                             cells_y);
}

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
  frame_ = CellFrame::Over(region, cell_m);
  if (frame_.empty()) return;
  const CellFrame& f = frame_;
  const size_t n = f.size();

  std::vector<uint8_t> near(n, 0), inside(n, 0);
  std::vector<int32_t> stamp(n, -1);  // the last polygon whose boundary came near the cell
  const double m = kGridMarginM;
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
      const int64_t r0 = std::max<int64_t>(0, f.Row(std::min(a.y, b.y) - m));
      const int64_t r1 = std::min<int64_t>(f.cells_y - 1, f.Row(std::max(a.y, b.y) + m));
      for (int64_t r = r0; r <= r1; ++r) {
        double x_lo = std::min(a.x, b.x), x_hi = std::max(a.x, b.x);
        const double dy = b.y - a.y;
        if (dy != 0.0) {
          const double band_lo = f.origin.y + static_cast<double>(r) * f.cell - m;
          const double band_hi = f.origin.y + static_cast<double>(r + 1) * f.cell + m;
          double t0 = (band_lo - a.y) / dy, t1 = (band_hi - a.y) / dy;
          if (t0 > t1) std::swap(t0, t1);
          t0 = std::clamp(t0, 0.0, 1.0);
          t1 = std::clamp(t1, 0.0, 1.0);
          const double xa = a.x + t0 * (b.x - a.x), xb = a.x + t1 * (b.x - a.x);
          x_lo = std::max(x_lo, std::min(xa, xb));
          x_hi = std::min(x_hi, std::max(xa, xb));
        }
        const int64_t c0 = std::max<int64_t>(0, f.Column(x_lo - 2.0 * m));
        const int64_t c1 = std::min<int64_t>(f.cells_x - 1, f.Column(x_hi + 2.0 * m));
        for (int64_t c = c0; c <= c1; ++c) {
          const size_t k = static_cast<size_t>(r * f.cells_x + c);
          near[k] = 1;
          stamp[k] = id;
        }
      }
    }
    // Cells this boundary never came near: runs of them along a row share
    // their centre's side of it.
    const int64_t r0 = std::max<int64_t>(0, f.Row(poly.box.min_y - m));
    const int64_t r1 = std::min<int64_t>(f.cells_y - 1, f.Row(poly.box.max_y + m));
    const int64_t c0 = std::max<int64_t>(0, f.Column(poly.box.min_x - m));
    const int64_t c1 = std::min<int64_t>(f.cells_x - 1, f.Column(poly.box.max_x + m));
    for (int64_t r = r0; r <= r1; ++r) {
      int64_t c = c0;
      while (c <= c1) {
        const size_t k = static_cast<size_t>(r * f.cells_x + c);
        if (stamp[k] == id) {
          ++c;
          continue;
        }
        int64_t end = c;
        while (end + 1 <= c1 && stamp[static_cast<size_t>(r * f.cells_x + end + 1)] != id) ++end;
        if (PolygonContainsStrict(poly, f.Centre(c, r)))
          std::fill(inside.begin() + static_cast<ptrdiff_t>(k),
                    inside.begin() + static_cast<ptrdiff_t>(k + (end - c) + 1), uint8_t{1});
        c = end + 1;
      }
    }
  }
  cells_.resize(n);
  for (size_t k = 0; k < n; ++k)
    cells_[k] = inside[k] ? GridAnswer::kInside
                : near[k] ? GridAnswer::kNear
                          : GridAnswer::kOutside;
}

BandGrid::BandGrid(const std::vector<Vec2>& line, double radius, const Aabb& region,
                   double cell_m) {
  if (line.empty() || !(radius > kGridMarginM)) return;
  frame_ = CellFrame::Over(region, cell_m);
  if (frame_.empty()) return;
  const CellFrame& f = frame_;
  cells_.assign(f.size(), GridAnswer::kOutside);
  const double m = kGridMarginM;
  const double half_diagonal = 0.5 * std::sqrt(2.0) * f.cell;
  const double reach = radius + half_diagonal + m;  // beyond: no point of the cell is within
  const double reach_sq = reach * reach;
  const double in_sq = (radius - m) * (radius - m);
  // A one-point line is the segment from the point to itself (WithinDistance
  // measures to the point).
  const size_t segments = line.size() == 1 ? 1 : line.size() - 1;
  for (size_t s = 0; s < segments; ++s) {
    const Vec2 a = line[s], b = line[std::min(s + 1, line.size() - 1)];
    // Walked in pieces of at most 2 m, so that a long diagonal segment
    // visits the cells along it and not its whole box.
    const int pieces = std::max(1, static_cast<int>(std::ceil(Norm(b - a) / 2.0)));
    for (int q = 0; q < pieces; ++q) {
      const Vec2 p0 = a + (static_cast<double>(q) / pieces) * (b - a);
      const Vec2 p1 = a + (static_cast<double>(q + 1) / pieces) * (b - a);
      const int64_t c0 = std::max<int64_t>(0, f.Column(std::min(p0.x, p1.x) - reach));
      const int64_t c1 = std::min<int64_t>(f.cells_x - 1, f.Column(std::max(p0.x, p1.x) + reach));
      const int64_t r0 = std::max<int64_t>(0, f.Row(std::min(p0.y, p1.y) - reach));
      const int64_t r1 = std::min<int64_t>(f.cells_y - 1, f.Row(std::max(p0.y, p1.y) + reach));
      for (int64_t r = r0; r <= r1; ++r) {
        for (int64_t c = c0; c <= c1; ++c) {
          GridAnswer& cell = cells_[static_cast<size_t>(r * f.cells_x + c)];
          if (cell == GridAnswer::kInside) continue;
          if (SegmentDistanceSq(a, b, f.Centre(c, r)) > reach_sq) continue;
          const Vec2 lo{f.origin.x + static_cast<double>(c) * f.cell,
                        f.origin.y + static_cast<double>(r) * f.cell};
          const Vec2 hi{lo.x + f.cell, lo.y + f.cell};
          const bool all_in = SegmentDistanceSq(a, b, lo) <= in_sq &&
                              SegmentDistanceSq(a, b, hi) <= in_sq &&
                              SegmentDistanceSq(a, b, {lo.x, hi.y}) <= in_sq &&
                              SegmentDistanceSq(a, b, {hi.x, lo.y}) <= in_sq;
          cell = all_in ? GridAnswer::kInside : GridAnswer::kNear;
        }
      }
    }
  }
}

}  // namespace gtrs::core

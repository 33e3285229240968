#pragma once

// A scene's map drawn as densely as nuPlan's: every lane, roadblock and
// area boundary resampled along its own edges to about `vertices` points
// (the same shapes). With `slabs` false every polygon's edge index is
// removed, so that scoring takes the plain loop over all edges. Used by the
// scoring benchmark and the test that the index changes no score.

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/geometry.h"
#include "core/scene.h"

namespace gtrs::testing {

inline core::Polygon Resampled(const core::Polygon& poly, int vertices, bool slabs) {
  const std::vector<core::Vec2>& r = poly.ring;
  double perimeter = 0.0;
  for (size_t i = 0; i < r.size(); ++i) perimeter += core::Norm(r[(i + 1) % r.size()] - r[i]);
  std::vector<core::Vec2> out;
  for (size_t i = 0; i < r.size(); ++i) {
    const core::Vec2 a = r[i], b = r[(i + 1) % r.size()];
    const int pieces =
        std::max(1, static_cast<int>(std::lround(vertices * core::Norm(b - a) / perimeter)));
    for (int k = 0; k < pieces; ++k) out.push_back(a + (static_cast<double>(k) / pieces) * (b - a));
  }
  core::Polygon dense(out);
  if (!slabs) dense.slabs.reset();
  return dense;
}

inline core::Scene DenseMap(core::Scene s, int vertices, bool slabs) {
  for (auto& l : s.map.lanes) l.polygon = Resampled(l.polygon, vertices, slabs);
  for (auto& r : s.map.roadblocks) r.polygon = Resampled(r.polygon, vertices, slabs);
  for (auto* areas : {&s.map.intersections, &s.map.carparks, &s.map.drivable_areas})
    for (auto& a : *areas) a.polygon = Resampled(a.polygon, vertices, slabs);
  return s;
}

}  // namespace gtrs::testing

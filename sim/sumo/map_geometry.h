#pragma once

// Planar helpers that turn SUMO's lane centre lines and junction outlines
// into the simple polygons the scene model needs (core/scene.h: simple
// rings, not closed, non-zero area). No SUMO types: unit-testable alone.

#include <optional>
#include <vector>

#include "core/geometry.h"

namespace gtrs::sim::internal {

// Drops consecutive points closer than 1e-9 m and exact back-tracking
// spikes (a point where the line reverses onto itself).
std::vector<core::Vec2> CleanPolyline(const std::vector<core::Vec2>& points);

// The polyline moved sideways by `offset` (positive = left of the driving
// direction), mitred at vertices (bevelled where the turn exceeds 120 deg, so
// that spikes stay short), with the loops that the inner side of tight
// curves produces cut out. Needs at least 2 distinct points; else returns
// the input.
std::vector<core::Vec2> OffsetPolyline(const std::vector<core::Vec2>& line, double offset);

// Cuts the loops out of an open polyline: wherever two non-adjacent segments
// cross, the points between them are replaced by the crossing point.
std::vector<core::Vec2> RemoveLoops(std::vector<core::Vec2> line);

// The ring `left` (in driving order) then `right` backwards, when that is a
// simple ring with area; else the convex hull of its points; nullopt when
// even that is degenerate.
std::optional<core::Polygon> RingFromBoundaries(const std::vector<core::Vec2>& left,
                                                const std::vector<core::Vec2>& right);

// A lane's area: its centre line buffered by half its width on each side.
std::optional<core::Polygon> BufferCenterline(const std::vector<core::Vec2>& centerline,
                                              double half_width);

// Convex hull (counter-clockwise, collinear points dropped).
std::vector<core::Vec2> ConvexHull(std::vector<core::Vec2> points);

double SignedArea(const std::vector<core::Vec2>& ring);
// Non-adjacent edges never meet, adjacent ones only at their shared vertex,
// no zero-length edge, at least 3 points and non-zero area.
bool IsSimpleRing(const std::vector<core::Vec2>& ring);

double DistanceToPolyline(const std::vector<core::Vec2>& line, core::Vec2 p);

}  // namespace gtrs::sim::internal

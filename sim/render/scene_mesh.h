#pragma once

// The scene as coloured triangles for the camera renderer: flat ground
// layers (drawn in order, painter's style, as they all lie on z = 0) and
// depth-tested 3-D parts. Colours are final: faces are shaded here by one
// fixed sun, so the GL side needs no lighting. Coordinates are metres
// relative to `origin` (the ego's rear axle), z up.

#include <cstdint>
#include <vector>

#include "core/scene.h"

namespace gtrs::render {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

// A run of triangles (one object, one surface) and its bounding sphere, so
// that each camera draws only the chunks in front of it.
struct Chunk {
  uint32_t first = 0, count = 0;  // triangles
  float centre[3] = {0, 0, 0};
  float radius = 0;
};

struct Mesh {
  std::vector<float> xyz;     // 3 per vertex, 3 vertices per triangle
  std::vector<uint8_t> rgb;   // 3 per vertex
  std::vector<Chunk> chunks;  // cover every triangle, in order
  void Triangle(const double a[3], const double b[3], const double c[3], Rgb color);
  // Closes the chunk of the triangles added since the last call.
  void EndChunk();
  size_t triangles() const { return xyz.size() / 9; }
};

struct SceneMesh {
  core::Vec2 origin;
  Mesh ground;  // grass, road surfaces, crossings, markings: in this order
  Mesh solid;   // sky ring, buildings, lights, road users
};

struct MeshOptions {
  double map_radius_m = 100.0;  // how far the scene's map reaches (buildings stay inside)
  double far_m = 400.0;         // ground and sky extent
  bool buildings = true;
};

SceneMesh BuildSceneMesh(const core::Scene& scene, const MeshOptions& options);

}  // namespace gtrs::render

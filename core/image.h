#pragma once

// A plain 8-bit RGB image (rows top to bottom, pixels left to right,
// interleaved R, G, B), the form camera views take between modules. It
// carries no library type so that the planner interface stays free of
// OpenCV; sim/render/cv_mat.h views it as a cv::Mat without copying.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gtrs::core {

using std::size_t;

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // height * width * 3

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 0) {}
  bool empty() const { return width == 0 || height == 0; }
  uint8_t* pixel(int x, int y) { return rgb.data() + (static_cast<size_t>(y) * width + x) * 3; }
  const uint8_t* pixel(int x, int y) const {
    return rgb.data() + (static_cast<size_t>(y) * width + x) * 3;
  }
  bool operator==(const Image&) const = default;
};

// One class label per pixel (rows top to bottom), e.g. a BEV semantic
// raster; the classes are the producer's (sim/render/bev.h).
struct LabelImage {
  int width = 0, height = 0;
  double resolution_m = 0.0;    // metres per pixel, when the raster is metric
  std::vector<uint8_t> labels;  // height * width
  bool empty() const { return width == 0 || height == 0; }
  uint8_t at(int x, int y) const { return labels[static_cast<size_t>(y) * width + x]; }
  bool operator==(const LabelImage&) const = default;
};

// What a car's cameras show (sim/render): GTRS's stitched front image
// (front-left | front | front-right), the stitched back image, and a BEV
// semantic raster around the ego, all in the rig's frame.
struct CameraViews {
  Image front;
  Image back;
  LabelImage bev;
  // The rig's yaw perturbation (degrees, positive = turned left): the views
  // show the world as if the ego were turned by this much.
  double rotation_deg = 0.0;
};

// Channels-first float copy in [0, 1]: out[c * H * W + y * W + x], the
// layout a network takes (C = 3: R, G, B).
inline std::vector<float> ToChwFloat(const Image& image) {
  const size_t plane = static_cast<size_t>(image.width) * image.height;
  std::vector<float> out(plane * 3);
  for (size_t i = 0; i < plane; ++i)
    for (int c = 0; c < 3; ++c) out[c * plane + i] = image.rgb[i * 3 + c] * (1.0f / 255.0f);
  return out;
}

}  // namespace gtrs::core

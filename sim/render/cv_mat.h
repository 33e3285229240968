#pragma once

// A core::Image seen as a cv::Mat (CV_8UC3, RGB order, no copy): for
// callers that use OpenCV themselves and link it (CMake: gtrs_opencv).
// Kept out of the other headers so that OpenCV stays private to
// gtrs_render.

#include <opencv2/core.hpp>

#include "core/image.h"

namespace gtrs::render {

// Shares the pixels: the Mat is valid while the image lives and keeps its size.
inline cv::Mat AsMat(core::Image& image) {
  return cv::Mat(image.height, image.width, CV_8UC3, image.rgb.data());
}
inline cv::Mat AsMat(const core::Image& image) {
  return cv::Mat(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.rgb.data()))
      .clone();
}

}  // namespace gtrs::render

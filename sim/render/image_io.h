#pragma once

// PNG files and contact sheets of rendered views.

#include <string>
#include <vector>

#include "core/image.h"

namespace gtrs::render {

// Writes a PNG; throws core::InputError naming the file if it cannot.
void WritePng(const core::Image& image, const std::string& path);
core::Image ReadPng(const std::string& path);

// The stitched front view above the back view, the BEV picture to their
// right scaled to their joint height, on a dark background with a margin.
core::Image ViewSheet(const core::Image& front, const core::Image& back, const core::Image& bev);

}  // namespace gtrs::render

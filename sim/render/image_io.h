#pragma once

// PNG files and contact sheets of rendered views.

#include <string>
#include <vector>

#include "core/image.h"

namespace gtrs::render {

// Writes a PNG; throws core::InputError naming the file if it cannot.
void WritePng(const core::Image& image, const std::string& path);
core::Image ReadPng(const std::string& path);

// In-memory PNG, for datasets: RGB images and label rasters (8-bit gray).
// Decoding throws core::InputError naming `where` on bytes that are not a
// PNG of the expected kind.
std::vector<uint8_t> EncodePng(const core::Image& image);
std::vector<uint8_t> EncodePng(const core::LabelImage& labels);
core::Image DecodePng(const std::vector<uint8_t>& bytes, const std::string& where);
core::LabelImage DecodeLabelPng(const std::vector<uint8_t>& bytes, double resolution_m, const std::string& where);

// The stitched front view above the back view, the BEV picture to their
// right scaled to their joint height, on a dark background with a margin.
core::Image ViewSheet(const core::Image& front, const core::Image& back, const core::Image& bev);

}  // namespace gtrs::render

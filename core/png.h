#pragma once

// PNG in memory and on disk (libpng): RGB images and 8-bit label rasters.
// Datasets store their views as PNG bytes, so everything that reads a
// dataset needs this and nothing of the renderer.

#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"

namespace gtrs::core {

std::vector<uint8_t> EncodePng(const Image& image);
std::vector<uint8_t> EncodePng(const LabelImage& labels);
// Decoding throws InputError naming `where` on bytes that are not a PNG of
// the expected kind (an RGB image takes any colour PNG, converted to RGB;
// a label raster needs an 8-bit grayscale PNG).
Image DecodePng(const std::vector<uint8_t>& bytes, const std::string& where);
LabelImage DecodeLabelPng(const std::vector<uint8_t>& bytes, double resolution_m,
                          const std::string& where);

// Files; errors name the file.
void WritePng(const Image& image, const std::string& path);
Image ReadPng(const std::string& path);

}  // namespace gtrs::core

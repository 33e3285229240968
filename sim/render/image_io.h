#pragma once

// Contact sheets of rendered views. PNG files and bytes are core/png.h.

#include "core/image.h"

namespace gtrs::render {

// The stitched front view above the back view, the BEV picture to their
// right scaled to their joint height, on a dark background with a margin.
core::Image ViewSheet(const core::Image& front, const core::Image& back, const core::Image& bev);

}  // namespace gtrs::render

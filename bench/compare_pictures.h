#pragma once

// The pictures of compare's HTML page: the top flipped scenes, each one's
// scenario replayed in both runs (needs the simulator and the renderer, so
// it lives apart from the results commands, which the light gtrs-bench runs).

#include "bench/compare_command.h"
#include "sim/evaluation.h"

namespace gtrs::bench {

FlipPictureMaker ReplayedFlipPictures(const sim::WorldFactory& factory);

}  // namespace gtrs::bench

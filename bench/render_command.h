#pragma once

// `gtrs-bench render (--suite FILE --scene TOKEN | --scene-file FILE)
//  [--rotation DEG] [--pitch DEG] [--roll DEG] [--shift DX,DY,DZ]
//  [--degrade SPEC] [--view-size WxH] --out FILE.png`:
// what a sensor-based planner sees of one scene: the stitched front view
// above the stitched back view, the BEV raster to their right. Scene tokens
// are those of scenes.csv: SCENARIO/a, SCENARIO/b (stage 1) and
// SCENARIO/f<i>/now, SCENARIO/f<i>/prev (stage-2 follow-ups), made by
// running the scenario as `gtrs-bench run` does (PDM-Closed driving).

#include <iosfwd>
#include <string>

#include "bench/run_command.h"
#include "scenarios/scenario.h"
#include "sim/evaluation.h"

namespace CLI {
class App;
}

namespace gtrs::bench {

struct RenderArgs {
  std::string suite_path;
  std::string token;
  std::string scene_file;  // an epdms-scene/1 file instead of a suite scene
  std::string out_path;
  ViewArgs views;  // degrade empty: the suite's spec for the scene's stage (none for a scene file)
  std::string traffic = "reactive";
};

// Writes the picture; throws core::InputError for bad arguments or a token
// the suite does not make.
void RunRender(const RenderArgs& args, const sim::WorldFactory& factory, std::ostream& out);

// Adds `gtrs-bench render` and its flags to `app`; its runs use worlds from `factory`.
void AddRenderCommand(CLI::App& app, const sim::WorldFactory& factory);

}  // namespace gtrs::bench

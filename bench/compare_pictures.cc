#include "bench/compare_pictures.h"

#include <iostream>
#include <map>

#include "bench/replay.h"
#include "core/png.h"

namespace gtrs::bench {

// The top flipped scenes: each one's scenario replayed in both runs, the
// scene as BASE's replay has it, BASE's plan in magenta and NEW's in orange.
FlipPictureMaker ReplayedFlipPictures(const sim::WorldFactory& factory) {
  return [factory](const results::Comparison& c, const results::NamedRun& base,
                   const results::NamedRun& next, int count) {
    std::vector<results::ScenePicture> out;
    std::map<std::string, std::pair<Replay, Replay>> replays;
    for (size_t i = 0; i < c.flips.size() && static_cast<int>(out.size()) < count; ++i) {
      const results::SceneFlip& f = c.flips[i];
      auto it = replays.find(f.scenario);
      if (it == replays.end()) {
        std::cerr << "gtrs-bench: compare: replaying " << f.scenario << " for its pictures\n";
        it = replays
                 .emplace(f.scenario,
                          std::make_pair(ReplayScenario(base.run, base.name, f.scenario, factory),
                                         ReplayScenario(next.run, next.name, f.scenario, factory)))
                 .first;
      }
      const ReplayedScene& b = it->second.first.Scene(f.token);
      const ReplayedScene& n = it->second.second.Scene(f.token);
      const ScenePictures p = DrawScene(b.scene, {{b.plan, 230, 60, 230}, {n.plan, 255, 150, 0}},
                                        it->second.first.views);
      out.push_back({f.token, core::EncodePng(p.views), core::EncodePng(p.bev)});
    }
    return out;
  };
}

}  // namespace gtrs::bench

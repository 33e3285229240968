#pragma once

// Scenario suites: what to simulate (a SUMO network and demand), who the ego
// is, when the scenes are taken, and how many stage-2 follow-ups to build.
// The file format is `gtrs-suite/1` (JSON), documented in scenarios/README.md.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gtrs::scenarios {

// The ego is a SUMO vehicle: either one the scenario inserts, or one that
// already exists in the demand (real-world suites take the ego from there).
struct EgoSpec {
  std::string vehicle_id = "ego";
  // Inserted by the harness when `route` is not empty; otherwise
  // `vehicle_id` must be a vehicle of the demand files.
  std::vector<std::string> route;  // SUMO edge ids
  double depart_s = 0.0;           // simulation time of insertion
  int depart_lane = 0;             // lane index on route[0] (0 = rightmost)
  double depart_pos_m = 0.0;       // along route[0], from its start
  double depart_speed_mps = 0.0;
};

struct Scenario {
  std::string name;               // unique in the suite; scene tokens derive from it
  std::vector<std::string> tags;  // e.g. "signalised", "left-turn", "merge", "pedestrians"
  // Absolute paths (the loader resolves them against the suite file).
  std::string net_file;
  std::vector<std::string> route_files;
  std::vector<std::string> additional_files;
  uint64_t seed = 1;  // SUMO --seed and every random choice of the harness
  EgoSpec ego;
  // Stage-1 scene time t0 (simulation seconds). SUMO's driver drives the ego
  // from its departure to t0 (at least 1.5 s, for the history) and beyond.
  double t0_s = 0.0;
  int followups = 4;         // stage-2 synthetic scenes per stage-1 scene
  double duration_s = 15.0;  // closed-loop length after t0
};

struct Suite {
  std::string name;
  int version = 1;
  std::string file;  // the suite file as given
  std::string hash;  // hex digest over the suite file and every file it names
  std::vector<Scenario> scenarios;
  // Camera-view degradation specs (sim/render/degrade.h) per stage, for
  // sensor-based planners: stage-2 scenes are synthetic renders in NAVSIM,
  // so they are degraded unless the suite says otherwise.
  std::string degrade_stage1 = "none";
  std::string degrade_stage2 = "synthetic";
};

}  // namespace gtrs::scenarios

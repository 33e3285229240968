#pragma once

// Helpers for SUMO 1.15 state files (plain XML, `--save-state.rng`). SUMO
// writes each random number generator as the count of numbers drawn since it
// was seeded and restores it by drawing that many again after seeding. Its
// counters are not reset when libsumo restarts in the same process, so a
// state saved by a second world carries the first world's draws too; the
// backend subtracts what each counter held at the world's start. No SUMO
// types here.

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace gtrs::sim::internal {

// Every generator's count in the <rngState> block: its attributes by name
// ("default", "routeHandler", ...) and its <rngLane> children as
// "rngLane[INDEX]". A value's leading integer is its count.
std::map<std::string, long long> ReadRngCounts(const std::string& state_xml);

// The text with each plain count c replaced by c - base[name] (names missing
// from `base` and values holding a full generator state are kept).
std::string SubtractRngCounts(const std::string& state_xml,
                              const std::map<std::string, long long>& base);

// What the harness did to a world since it opened, written into the state
// file as an XML comment after SUMO's snapshot, so that LoadState can
// rebuild the world exactly by replaying it from the start (SUMO 1.15's
// snapshots leave out the lane-change models' state, among others).
struct ReplayEntry {
  char kind = 'S';  // 'S': `steps` steps; 'X': SetEgoExternal; 'E': SetEgoExpert
  long long steps = 0;
  double x = 0.0, y = 0.0, heading = 0.0, speed_mps = 0.0;  // for 'X'
};
struct ReplayLog {
  std::string scenario_key;  // which scenario the entries belong to
  std::vector<ReplayEntry> entries;
};
// The comment, starting with "<!-- gtrs-replay/1".
std::string FormatReplayLog(const ReplayLog& log);
// The last replay comment in a state file; nullopt without one. Throws
// std::runtime_error when it is malformed.
std::optional<ReplayLog> ParseReplayLog(const std::string& state_xml);

// SUMO 1.15 makes every person (container) of a <personFlow>
// (<containerFlow>) when it parses the flow, saves them all in a state, and
// crashes when it parses the flow again on loading that state. The route
// file's text without the flows whose first member ("<id>.0") the state
// holds; nullopt when there are none. XML comments are kept as they are.
std::optional<std::string> WithoutFlowsInState(const std::string& routes_xml,
                                               const std::string& state_xml);

// The decimal that reads back as exactly `v` (%.17g).
std::string Exact(double v);

// Whole files; both throw std::runtime_error naming the path on failure.
std::string ReadTextFile(const std::string& path);
void WriteTextFile(const std::string& path, const std::string& text);

}  // namespace gtrs::sim::internal

#pragma once

// The SUMO world's class, private to sim/sumo/ (its methods live in
// sumo_world.cc: start-up and lifecycle; sumo_world_ego.cc: stepping and
// ego control; sumo_world_observe.cc: observation and map;
// sumo_world_state.cc: checkpoints and replay).

#include <libsumo/libsumo.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "core/error.h"
#include "sim/sumo/frames.h"
#include "sim/sumo/network.h"
#include "sim/sumo/state_cache.h"
#include "sim/sumo/state_file.h"
#include "sim/sumo/sumo_world.h"

namespace gtrs::sim::internal {

namespace sumo = libsumo;
using core::Vec2;

// libsumo is one simulation per process (defined in sumo_world.cc).
extern std::atomic<bool> g_world_open;

// SUMO's defaults, and the settings that hand the ego to the caller: speed
// mode 32 switches every safety check off, lane change mode 0 every
// autonomous lane change.
inline constexpr int kSpeedModeDefault = 31;
inline constexpr int kSpeedModeExternal = 32;
inline constexpr int kLaneChangeModeDefault = 1621;
inline constexpr int kLaneChangeModeExternal = 0;
// moveToXY keepRoute = 1 | 2: the exact position (even off the lanes),
// mapped onto the nearest lane *of the ego's route* for the other drivers.
// Bit 1 alone maps onto the nearest lane of the whole network and, when
// that lane is off the route, replaces the route with that lane's edge: an
// ego cutting a junction corner then lost its route (the next junction's
// connectors, the centerline and TLC followed the wrong way).
inline constexpr int kKeepRouteExact = 1 | 2;
inline constexpr double kMatchThresholdM = 100.0;
inline constexpr int kStopStateParking = 2;  // getStopState bit: stopped for parking

inline constexpr const char* kEgoTypeId = "gtrs_ego";
// Vehicle parameters travel inside SUMO's state file: the harness' control
// of the ego is saved with it.
inline constexpr const char* kParamControl = "gtrs.control";
inline constexpr const char* kParamSpeed = "gtrs.speed";
inline constexpr const char* kParamPending = "gtrs.pending";
inline constexpr const char* kParamPose = "gtrs.pose";
inline constexpr const char* kParamType = "gtrs.type";

// Exact decimal for a double (round-trips through strtod).
inline std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A number for messages.
inline std::string Text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

inline std::vector<double> ParseNumbers(const std::string& s) {
  std::vector<double> out;
  std::istringstream in(s);
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') return {};
    out.push_back(v);
  }
  return out;
}

inline std::string Join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

inline bool Contains(const std::vector<std::string>& ids, const std::string& id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

class SumoWorld final : public World {
 public:
  SumoWorld(const scenarios::Scenario& scenario, const SumoOptions& options)
      : scenario_(scenario), options_(options), ego_id_(scenario.ego.vehicle_id) {}
  ~SumoWorld() override;

  // Starts SUMO, inserts the ego and runs to t0 (see OpenSumoWorld).
  void Open();

  double time_s() const override;
  void Step() override;
  void SetEgoExternal(const core::Pose2& rear_axle, double speed_mps) override;
  void SetEgoExpert() override;
  Snapshot Observe() const override;
  core::Map MapNear(Vec2 center, double radius_m) const override;
  std::vector<std::string> EgoRouteRoadblocks() const override;
  void SaveState(const std::string& path) override;
  void LoadState(const std::string& path) override;

 private:
  // An ego placement in SUMO's terms, applied at the next Step.
  struct EgoCommand {
    double x = 0.0, y = 0.0, angle_deg = 0.0, speed_mps = 0.0;
  };
  struct SumoPose {
    double x = 0.0, y = 0.0, angle_deg = 0.0;
  };

  // Runs f, turning libsumo's exceptions into SimulatorError (ours pass).
  template <typename F>
  auto Guard(const std::string& what, F&& f) const -> decltype(f());
  void RequireRunning() const;
  std::string LogTail() const;
  std::string TimeText() const;
  std::string Where(const std::string& field) const { return scenario_.name + ": " + field; }

  void ValidateScenario() const;
  // Starts SUMO fresh and brings it to t0 (network caches on the first run).
  void Boot(bool cache_network);
  // SumoOptions::Start::kFromState: the state at t0 from the cache or
  // computed (Boot, then saved), then StartFromBase.
  void OpenFromState();
  // SUMO started afresh from the handover state in base_state_path_.
  void StartFromBase();
  // Rebuilds the world by starting afresh (booting, or from the handover
  // state) and redoing `entries`.
  void Replay(const std::vector<ReplayEntry>& entries);
  // SUMO's state now, with the harness' control of the ego and the
  // generator counts relative to this world's start.
  std::string SnapshotText();
  // LoadState from a snapshot without a replay log: SUMO's own --load-state.
  void LoadSumoSnapshot(const std::string& path);
  // Identifies the scenario a replay log belongs to.
  std::string ScenarioKey() const;
  std::vector<std::string> StartArgs(const std::string& state_file,
                                     const std::vector<std::string>& routes) const;
  void StartSumo(const std::string& state_file);
  // Records each random number generator's count at the start (see
  // sim/sumo/state_file.h); `loaded` holds the counts the state file gave.
  void ProbeRngBase(const std::map<std::string, long long>& loaded);
  void InsertEgo();
  void RunToT0();
  bool EgoPresent() const;
  // Where SUMO has the ego, or where it was saved until the Step after a load.
  SumoPose EgoPose() const;
  void RestoreEgoControl();

  scenarios::Scenario scenario_;
  SumoOptions options_;
  std::string ego_id_;
  std::string stem_;     // this world's temporary files: stem_ + ".log", ...
  pid_t owner_pid_ = 0;  // the process that made them
  std::string log_path_;
  std::string probe_path_;
  bool running_ = false;
  std::map<std::string, long long> rng_base_;
  // kFromState: the handover state this world started from, its digest
  // (replay logs name it) and its generator counts.
  std::string base_state_path_;
  std::string base_digest_;
  std::map<std::string, long long> base_counts_;
  bool network_read_ = false;
  std::vector<std::string> filtered_routes_;  // route files without flows a state holds
  std::vector<ReplayEntry> replay_;           // every Step / SetEgo* since t0
  bool replay_valid_ = true;                  // false after loading a bare SUMO snapshot

  double ego_front_length_m_ = kEgoFrontLengthM;
  bool external_ = false;
  double commanded_speed_mps_ = 0.0;
  std::optional<EgoCommand> pending_;
  // After LoadState, SUMO recomputes positions from lane coordinates; until
  // the next Step the ego is reported where it was when saved.
  std::optional<SumoPose> pose_override_;

  SumoNetwork network_;
};

template <typename F>
auto SumoWorld::Guard(const std::string& what, F&& f) const -> decltype(f()) {
  try {
    return f();
  } catch (const core::InputError&) {
    throw;
  } catch (const SimulatorError&) {
    throw;
  } catch (const std::exception& e) {
    throw SimulatorError("SUMO (" + scenario_.name + ", t=" + TimeText() + " s): " + what + ": " +
                         e.what() + LogTail());
  }
}

}  // namespace gtrs::sim::internal

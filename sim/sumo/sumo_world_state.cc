#include "core/files.h"
#include "core/sha256.h"
#include "sim/sumo/sumo_world_impl.h"

namespace gtrs::sim::internal {

void SumoWorld::ProbeRngBase(const std::map<std::string, long long>& loaded) {
  sumo::Simulation::saveState(probe_path_);
  const std::map<std::string, long long> now = ReadRngCounts(ReadTextFile(probe_path_));
  std::error_code ec;
  std::filesystem::remove(probe_path_, ec);
  rng_base_.clear();
  for (const auto& [name, count] : now) {
    const auto it = loaded.find(name);
    rng_base_[name] = count - (it == loaded.end() ? 0 : it->second);
  }
}

std::string SumoWorld::ScenarioKey() const {
  // FNV-1a over what makes the run: names of the files (not their folders,
  // so that a suite can move), seed, t0 and the ego.
  std::string text =
      scenario_.name + "|" + std::filesystem::path(scenario_.net_file).filename().string();
  for (const std::string& f : scenario_.route_files)
    text += "|r:" + std::filesystem::path(f).filename().string();
  for (const std::string& f : scenario_.additional_files)
    text += "|a:" + std::filesystem::path(f).filename().string();
  const scenarios::EgoSpec& e = scenario_.ego;
  text += "|" + std::to_string(scenario_.seed) + "|" + Num(scenario_.t0_s) + "|" + e.vehicle_id +
          "|" + Join(e.route, ",") + "|" + Num(e.depart_s) + "|" + std::to_string(e.depart_lane) +
          "|" + Num(e.depart_pos_m) + "|" + Num(e.depart_speed_mps) + "|" + base_digest_;
  uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string SumoWorld::SnapshotText() {
  if (EgoPresent()) {
    sumo::Vehicle::setParameter(ego_id_, kParamType, sumo::Vehicle::getTypeID(ego_id_));
    sumo::Vehicle::setParameter(ego_id_, kParamControl, external_ ? "external" : "expert");
    sumo::Vehicle::setParameter(ego_id_, kParamSpeed, Num(commanded_speed_mps_));
    sumo::Vehicle::setParameter(ego_id_, kParamPending,
                                pending_
                                    ? Num(pending_->x) + " " + Num(pending_->y) + " " +
                                          Num(pending_->angle_deg) + " " + Num(pending_->speed_mps)
                                    : "");
    const SumoPose pose = EgoPose();
    sumo::Vehicle::setParameter(ego_id_, kParamPose,
                                Num(pose.x) + " " + Num(pose.y) + " " + Num(pose.angle_deg));
  }
  const std::string path = stem_ + ".snapshot.xml";
  sumo::Simulation::saveState(path);
  if (!std::filesystem::is_regular_file(path))
    throw SimulatorError("SUMO (" + scenario_.name + "): saveState wrote no file '" + path + "'" +
                         LogTail());
  std::string text = ReadTextFile(path);
  std::error_code ec;
  std::filesystem::remove(path, ec);
  // SUMO's header comment holds the date and this world's temporary file
  // names: without it, the same state is the same text.
  const size_t header = text.find("<!-- generated on");
  const size_t header_end = header == std::string::npos ? header : text.find("-->", header);
  if (header_end != std::string::npos) text.erase(header, header_end + 3 - header);
  // Counts relative to this world's start: right for a fresh SUMO.
  return SubtractRngCounts(text, rng_base_);
}

void SumoWorld::SaveState(const std::string& path) {
  if (path.ends_with(".gz"))
    throw core::ProgrammerError("SaveState: state files are plain XML; '" + path + "' ends in .gz");
  RequireRunning();
  Guard("SaveState('" + path + "')", [&] {
    // The replay log after SUMO's snapshot: LoadState prefers it (exact).
    WriteTextFile(
        path, SnapshotText() + (replay_valid_ ? FormatReplayLog({ScenarioKey(), replay_}) : ""));
  });
}

namespace {

// What a cached handover state of `scenario` must have been made from.
HandoverKey KeyFor(const scenarios::Scenario& scenario) {
  return {InputsDigest(scenario), sumo::Simulation::getVersion().second, BackendRevision()};
}

}  // namespace

void SumoWorld::OpenFromState() {
  std::string xml;
  std::string entry;
  HandoverKey key;
  if (!options_.cache_dir.empty()) {
    key = KeyFor(scenario_);
    entry = CacheEntryPath(options_.cache_dir, scenario_.name);
    CheckCacheEntry(entry, key, &xml);
  }
  if (xml.empty()) {
    // Computed here, then loaded like a cached one: SUMO started from a
    // state file gives the same run whatever ran in the process before.
    Boot(true);
    xml = Guard("saving the handover state", [&] { return SnapshotText(); });
    Guard("closing after the warm-up", [&] {
      running_ = false;
      sumo::Simulation::close();
    });
    if (!entry.empty()) {
      core::CreateFolders(options_.cache_dir);
      core::WriteFileAtomic(entry, FormatCacheEntry(xml, key), core::Durability::kCached);
    }
  }
  base_state_path_ = stem_ + ".handover.xml";
  WriteTextFile(base_state_path_, xml);
  base_digest_ = core::Sha256Hex(xml);
  base_counts_ = Guard("reading the handover state", [&] { return ReadRngCounts(xml); });
  StartFromBase();
}

void SumoWorld::StartFromBase() {
  StartSumo(base_state_path_);
  Guard("starting from the handover state", [&] {
    if (!network_read_) {
      network_ = SumoNetwork::Read();
      network_read_ = true;
    }
    ProbeRngBase(base_counts_);
    RestoreEgoControl();
  });
  replay_.clear();
  replay_valid_ = true;
}

void SumoWorld::LoadState(const std::string& path) {
  RequireRunning();
  if (!std::filesystem::is_regular_file(path))
    throw SimulatorError("SUMO (" + scenario_.name + "): LoadState: no state file '" + path + "'");
  const std::string where = "LoadState('" + path + "')";
  const std::optional<ReplayLog> log =
      Guard(where, [&] { return ParseReplayLog(ReadTextFile(path)); });
  if (!log) {
    LoadSumoSnapshot(path);
    return;
  }
  if (log->scenario_key != ScenarioKey())
    throw SimulatorError("SUMO (" + scenario_.name + "): " + where +
                         ": the state was saved by another scenario (or other seed, t0 or ego)");
  Replay(log->entries);
}

void SumoWorld::Replay(const std::vector<ReplayEntry>& entries) {
  Guard("LoadState (replay)", [&] {
    running_ = false;
    sumo::Simulation::close();
  });
  external_ = false;
  pending_.reset();
  pose_override_.reset();
  commanded_speed_mps_ = 0.0;
  ego_front_length_m_ = kEgoFrontLengthM;
  replay_.clear();
  replay_valid_ = true;
  // The same calls on a freshly started SUMO give the same world, bit for
  // bit (SUMO is deterministic for a seed, also across restarts).
  if (base_state_path_.empty()) {
    Boot(false);
  } else {
    StartFromBase();
  }
  for (const ReplayEntry& e : entries) {
    switch (e.kind) {
      case 'S':
        for (long long k = 0; k < e.steps; ++k) Step();
        break;
      case 'X':
        SetEgoExternal({e.x, e.y, e.heading}, e.speed_mps);
        break;
      default:
        SetEgoExpert();
        break;
    }
  }
}

void SumoWorld::LoadSumoSnapshot(const std::string& path) {
  // SUMO 1.15's in-process loadState restores a random number generator by
  // drawing the saved count of numbers from its *current* state, so the
  // run after it differs from the saved one. A fresh start that loads the
  // state (--load-state) draws from freshly seeded generators.
  const std::string where = "LoadState('" + path + "')";
  const std::map<std::string, long long> counts =
      Guard(where, [&] { return ReadRngCounts(ReadTextFile(path)); });
  Guard(where, [&] {
    running_ = false;
    sumo::Simulation::close();
  });
  StartSumo(path);
  Guard(where, [&] {
    ProbeRngBase(counts);
    RestoreEgoControl();
  });
  // What led here is unknown: later saves are bare snapshots.
  replay_.clear();
  replay_valid_ = false;
}

}  // namespace gtrs::sim::internal

namespace gtrs::sim {

CachedStateCheck CheckCachedState(const scenarios::Scenario& scenario,
                                  const std::string& cache_dir) {
  const std::string path = internal::CacheEntryPath(cache_dir, scenario.name);
  std::string xml;
  CachedStateCheck check = internal::CheckCacheEntry(path, internal::KeyFor(scenario), &xml);
  check.path = path;
  return check;
}

}  // namespace gtrs::sim

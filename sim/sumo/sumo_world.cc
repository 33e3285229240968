#include "sim/sumo/sumo_world.h"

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
#include "sim/sumo/state_file.h"

namespace gtrs::sim {
namespace internal {
namespace {

namespace sumo = libsumo;
using core::Vec2;

// libsumo is one simulation per process.
std::atomic<bool> g_world_open{false};

// SUMO's defaults, and the settings that hand the ego to the caller: speed
// mode 32 switches every safety check off, lane change mode 0 every
// autonomous lane change.
constexpr int kSpeedModeDefault = 31;
constexpr int kSpeedModeExternal = 32;
constexpr int kLaneChangeModeDefault = 1621;
constexpr int kLaneChangeModeExternal = 0;
// moveToXY keepRoute = 1 | 2: the exact position (even off the lanes),
// mapped onto the nearest lane *of the ego's route* for the other drivers.
// Bit 1 alone maps onto the nearest lane of the whole network and, when
// that lane is off the route, replaces the route with that lane's edge: an
// ego cutting a junction corner then lost its route (the next junction's
// connectors, the centerline and TLC followed the wrong way).
constexpr int kKeepRouteExact = 1 | 2;
constexpr double kMatchThresholdM = 100.0;
constexpr int kStopStateParking = 2;  // getStopState bit: stopped for parking

const char* const kEgoTypeId = "gtrs_ego";
// Vehicle parameters travel inside SUMO's state file: the harness' control
// of the ego is saved with it.
const char* const kParamControl = "gtrs.control";
const char* const kParamSpeed = "gtrs.speed";
const char* const kParamPending = "gtrs.pending";
const char* const kParamPose = "gtrs.pose";
const char* const kParamType = "gtrs.type";

// Exact decimal for a double (round-trips through strtod).
std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A number for messages.
std::string Text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::vector<double> ParseNumbers(const std::string& s) {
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

std::string Join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

core::LightState LightFromChar(char c) {
  switch (c) {
    case 'r':
    case 'u':  // red-yellow: still red
      return core::LightState::kRed;
    case 'y':
    case 'Y':
      return core::LightState::kYellow;
    case 'g':
    case 'G':
    case 's':  // green right-turn arrow (stop first, then go)
      return core::LightState::kGreen;
    default:  // 'o', 'O': off; anything else unknown
      return core::LightState::kUnknown;
  }
}

bool Contains(const std::vector<std::string>& ids, const std::string& id) {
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
  // Rebuilds the world by booting afresh and redoing `entries`.
  void Replay(const std::vector<ReplayEntry>& entries);
  // LoadState from a snapshot without a replay log: SUMO's own --load-state.
  void LoadSumoSnapshot(const std::string& path);
  // Identifies the scenario a replay log belongs to.
  std::string ScenarioKey() const;
  std::vector<std::string> StartArgs(const std::string& state_file) const;
  void StartSumo(const std::string& state_file);
  // Records each random number generator's count at the start (see
  // sim/sumo/state_file.h); `loaded` holds the counts the state file gave.
  void ProbeRngBase(const std::map<std::string, long long>& loaded);
  void InsertEgo();
  void RunToT0();
  bool EgoPresent() const;
  void RestoreEgoControl();

  scenarios::Scenario scenario_;
  SumoOptions options_;
  std::string ego_id_;
  std::string log_path_;
  std::string probe_path_;
  bool running_ = false;
  std::map<std::string, long long> rng_base_;
  std::vector<ReplayEntry> replay_;  // every Step / SetEgo* since t0
  bool replay_valid_ = true;         // false after loading a bare SUMO snapshot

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

void SumoWorld::RequireRunning() const {
  if (!running_)
    throw SimulatorError("SUMO (" + scenario_.name +
                         ") is not running: an earlier start or "
                         "LoadState failed");
}

std::string SumoWorld::TimeText() const {
  if (!running_) return "?";
  try {
    return Text(sumo::Simulation::getTime());
  } catch (...) {
    return "?";
  }
}

std::string SumoWorld::LogTail() const {
  std::ifstream in(log_path_);
  if (!in) return "";
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (text.empty()) return "";
  constexpr size_t kMax = 2000;
  if (text.size() > kMax) text = "..." + text.substr(text.size() - kMax);
  return " [SUMO log: " + text + "]";
}

SumoWorld::~SumoWorld() {
  try {
    if (running_) sumo::Simulation::close();
  } catch (...) {
    // Nothing sensible to do while destroying.
  }
  std::error_code ec;
  if (!log_path_.empty()) std::filesystem::remove(log_path_, ec);
  if (!probe_path_.empty()) std::filesystem::remove(probe_path_, ec);
  g_world_open.store(false);
}

void SumoWorld::ValidateScenario() const {
  const auto check_file = [&](const std::string& path, const std::string& field) {
    core::Require(!path.empty(), Where(field), "no file given");
    core::Require(path.find(',') == std::string::npos, Where(field),
                  "'" + path + "': SUMO cannot take a file name with a comma");
    core::Require(std::filesystem::is_regular_file(path), Where(field),
                  "'" + path + "' is not a readable file");
  };
  check_file(scenario_.net_file, "net_file");
  for (size_t i = 0; i < scenario_.route_files.size(); ++i)
    check_file(scenario_.route_files[i], "route_files[" + std::to_string(i) + "]");
  for (size_t i = 0; i < scenario_.additional_files.size(); ++i)
    check_file(scenario_.additional_files[i], "additional_files[" + std::to_string(i) + "]");
  core::Require(scenario_.seed <= 2147483647u, Where("seed"),
                "must be at most 2147483647 (SUMO's --seed is an int), got " +
                    std::to_string(scenario_.seed));
  core::Require(!ego_id_.empty(), Where("ego.vehicle_id"), "must not be empty");
  const double t0 = scenario_.t0_s;
  core::Require(std::isfinite(t0) && t0 >= 0.0, Where("t0_s"),
                "must be a finite time >= 0, got " + Text(t0));
  core::Require(std::abs(t0 * 10.0 - std::round(t0 * 10.0)) < 1e-6, Where("t0_s"),
                "must be a multiple of the 0.1 s step, got " + Text(t0));
}

std::vector<std::string> SumoWorld::StartArgs(const std::string& state_file) const {
  std::vector<std::string> args = {"sumo", "-n", scenario_.net_file};
  if (!scenario_.route_files.empty()) {
    args.insert(args.end(), {"-r", Join(scenario_.route_files, ",")});
  }
  if (!scenario_.additional_files.empty()) {
    args.insert(args.end(), {"-a", Join(scenario_.additional_files, ",")});
  }
  args.insert(args.end(), {"--step-length", "0.1", "--seed", std::to_string(scenario_.seed),
                           "--collision.action", "warn", "--time-to-teleport", "-1",
                           "--no-step-log", "true", "--error-log", log_path_,
                           // Snapshots as exact as SUMO allows: full precision,
                           // the random number generators and the persons.
                           "--save-state.precision", "17", "--save-state.rng", "true",
                           "--save-state.transportables", "true"});
  if (options_.quiet) args.insert(args.end(), {"--no-warnings", "true"});
  if (std::getenv("SUMO_HOME") == nullptr) args.insert(args.end(), {"--xml-validation", "never"});
  if (state_file.empty()) {
    args.insert(args.end(), {"--begin", "0"});
  } else {
    // Without --begin SUMO takes the time from the state.
    args.insert(args.end(), {"--load-state", state_file});
  }
  return args;
}

void SumoWorld::StartSumo(const std::string& state_file) {
  if (sumo::Simulation::isLoaded())
    throw SimulatorError("SUMO (" + scenario_.name +
                         "): a libsumo simulation is already loaded in "
                         "this process");
  try {
    sumo::Simulation::start(StartArgs(state_file));
  } catch (const std::exception& e) {
    // A start that fails half-way leaves libsumo loaded: free it for the
    // next world.
    try {
      if (sumo::Simulation::isLoaded()) sumo::Simulation::close();
    } catch (...) {
    }
    throw SimulatorError("SUMO failed to start scenario '" + scenario_.name + "'" +
                         (state_file.empty() ? "" : " from state '" + state_file + "'") + ": " +
                         e.what() + LogTail());
  }
  running_ = true;
}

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

void SumoWorld::Open() {
  ValidateScenario();
  static std::atomic<int> counter{0};
  const std::string stem =
      (std::filesystem::temp_directory_path() /
       ("gtrs_sumo_" + std::to_string(::getpid()) + "_" + std::to_string(counter++)))
          .string();
  log_path_ = stem + ".log";
  probe_path_ = stem + ".probe.xml";
  // SUMO 1.15 warns without SUMO_HOME (it locates the XML schemas there).
  if (std::getenv("SUMO_HOME") == nullptr && std::filesystem::is_directory("/usr/share/sumo"))
    ::setenv("SUMO_HOME", "/usr/share/sumo", 0);
  Boot(true);
}

void SumoWorld::Boot(bool cache_network) {
  StartSumo("");
  Guard("reading the network", [&] {
    ProbeRngBase({});
    if (cache_network) network_ = SumoNetwork::Read();
  });
  if (!scenario_.ego.route.empty()) InsertEgo();
  RunToT0();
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
          "|" + Num(e.depart_pos_m) + "|" + Num(e.depart_speed_mps);
  uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void SumoWorld::InsertEgo() {
  const scenarios::EgoSpec& ego = scenario_.ego;
  const auto& route = ego.route;
  for (size_t i = 0; i < route.size(); ++i) {
    const std::string where = Where("ego.route[" + std::to_string(i) + "]");
    core::Require(network_.HasEdge(route[i]), where, "unknown edge '" + route[i] + "'");
    core::Require(!IsInternalId(route[i]), where,
                  "'" + route[i] + "' is an internal junction edge; routes list normal edges");
    if (i > 0) {
      core::Require(network_.Connectors(route[i - 1], route[i]) != nullptr, where,
                    "no connection from '" + route[i - 1] + "' to '" + route[i] + "'");
    }
  }
  const std::string lane_id = route[0] + "_" + std::to_string(ego.depart_lane);
  core::Require(ego.depart_lane >= 0 && network_.HasRoadLane(lane_id), Where("ego.depart_lane"),
                "edge '" + route[0] + "' has no road lane " + std::to_string(ego.depart_lane));
  core::Require(std::isfinite(ego.depart_s) && ego.depart_s >= 0.0, Where("ego.depart_s"),
                "must be a finite time >= 0, got " + Text(ego.depart_s));
  core::Require(std::isfinite(ego.depart_speed_mps) && ego.depart_speed_mps >= 0.0,
                Where("ego.depart_speed_mps"),
                "must be finite and >= 0, got " + Text(ego.depart_speed_mps));
  const double lane_length =
      Guard("reading the departure lane", [&] { return sumo::Lane::getLength(lane_id); });
  core::Require(
      std::isfinite(ego.depart_pos_m) && ego.depart_pos_m >= 0.0 && ego.depart_pos_m <= lane_length,
      Where("ego.depart_pos_m"),
      "must lie on lane '" + lane_id + "' (0 ... " + Text(lane_length) + " m), got " +
          Text(ego.depart_pos_m));
  Guard("creating the ego type and route", [&] {
    sumo::VehicleType::copy("DEFAULT_VEHTYPE", kEgoTypeId);
    sumo::VehicleType::setLength(kEgoTypeId, kEgoLengthM);
    sumo::VehicleType::setWidth(kEgoTypeId, kEgoWidthM);
    // The expert accelerates within HC's comfort bound (2.4 m/s^2) and
    // without Krauss's random dawdling; SUMO's braking (4.5 m/s^2) is kept,
    // as insertion checks depend on it.
    sumo::VehicleType::setAccel(kEgoTypeId, 2.0);
    sumo::VehicleType::setImperfection(kEgoTypeId, 0.0);
    sumo::Route::add("gtrs_route_" + ego_id_, route);
  });
  try {
    // departPos is SUMO's: the front bumper's distance from the lane start.
    sumo::Vehicle::add(ego_id_, "gtrs_route_" + ego_id_, kEgoTypeId, Num(ego.depart_s),
                       std::to_string(ego.depart_lane), Num(ego.depart_pos_m),
                       Num(ego.depart_speed_mps));
  } catch (const std::exception& e) {
    throw core::InputError(Where("ego"), std::string("SUMO cannot insert the ego: ") + e.what());
  }
}

void SumoWorld::RunToT0() {
  const long long t0_ms = std::llround(scenario_.t0_s * 1000.0);
  // The harness records the history itself after the world is handed over
  // (sim/evaluation.h), so the ego only has to be driving by t0_s.
  const long long latest_depart_ms = t0_ms;
  const bool demand_ego = scenario_.ego.route.empty();
  std::optional<long long> depart_ms;
  const auto not_departed = [&](long long now_ms) -> core::InputError {
    // Loaded but not departed vehicles are known to libsumo's getters.
    bool known = true;
    try {
      sumo::Vehicle::getTypeID(ego_id_);
    } catch (const std::exception&) {
      known = false;
    }
    if (demand_ego && !known) {
      return core::InputError(Where("ego.vehicle_id"), "no vehicle '" + ego_id_ +
                                                           "' was loaded from the demand by t=" +
                                                           Text(now_ms / 1000.0) + " s");
    }
    return core::InputError(Where("t0_s"), "the ego '" + ego_id_ +
                                               "' has not departed by the handover at " +
                                               Text(latest_depart_ms / 1000.0) +
                                               " s (SUMO may have delayed its insertion)");
  };
  Guard("running to t0", [&] {
    while (true) {
      const long long now_ms = sumo::Simulation::getCurrentTime();
      if (!depart_ms && now_ms > latest_depart_ms) throw not_departed(now_ms);
      if (now_ms >= t0_ms) {
        if (!depart_ms) throw not_departed(now_ms);
        break;
      }
      sumo::Simulation::step();
      if (!depart_ms && Contains(sumo::Simulation::getDepartedIDList(), ego_id_)) {
        depart_ms = now_ms;  // inserted in the step that began at now_ms
        // A demand ego keeps its own size (the demand runs the same whoever
        // is the ego); its rear axle follows the Pacifica's proportions.
        ego_front_length_m_ = EgoFrontLength(sumo::Vehicle::getLength(ego_id_));
      }
      if (depart_ms && Contains(sumo::Simulation::getArrivedIDList(), ego_id_)) {
        throw core::InputError(Where("t0_s"), "the ego '" + ego_id_ + "' left the network at t=" +
                                                  Text(sumo::Simulation::getTime()) +
                                                  " s, before t0_s = " + Text(scenario_.t0_s));
      }
    }
  });
}

bool SumoWorld::EgoPresent() const { return Contains(sumo::Vehicle::getIDList(), ego_id_); }

double SumoWorld::time_s() const {
  RequireRunning();
  return Guard("time", [] { return sumo::Simulation::getTime(); });
}

void SumoWorld::Step() {
  RequireRunning();
  Guard("Step", [&] {
    if (pending_) {
      sumo::Vehicle::moveToXY(ego_id_, "", -1, pending_->x, pending_->y, pending_->angle_deg,
                              kKeepRouteExact, kMatchThresholdM);
      sumo::Vehicle::setSpeed(ego_id_, pending_->speed_mps);
      commanded_speed_mps_ = pending_->speed_mps;
      pending_.reset();
    }
    sumo::Simulation::step();
    pose_override_.reset();
  });
  if (!replay_.empty() && replay_.back().kind == 'S') {
    ++replay_.back().steps;
  } else {
    replay_.push_back({'S', 1});
  }
}

void SumoWorld::SetEgoExternal(const core::Pose2& rear_axle, double speed_mps) {
  if (!std::isfinite(rear_axle.x) || !std::isfinite(rear_axle.y) ||
      !std::isfinite(rear_axle.heading) || !std::isfinite(speed_mps)) {
    throw core::ProgrammerError("SetEgoExternal: pose and speed must be finite");
  }
  RequireRunning();
  Guard("SetEgoExternal", [&] {
    if (!EgoPresent())
      throw SimulatorError("SetEgoExternal: the ego '" + ego_id_ +
                           "' is not in the simulation at t=" + Text(sumo::Simulation::getTime()) +
                           " s");
    if (!external_) {
      sumo::Vehicle::setSpeedMode(ego_id_, kSpeedModeExternal);
      sumo::Vehicle::setLaneChangeMode(ego_id_, kLaneChangeModeExternal);
      external_ = true;
    }
    const double heading = rear_axle.heading;
    const Vec2 front{rear_axle.x + ego_front_length_m_ * std::cos(heading),
                     rear_axle.y + ego_front_length_m_ * std::sin(heading)};
    // SUMO cannot reverse: a (slightly) negative speed becomes a stop.
    pending_ = EgoCommand{front.x, front.y, YawToNaviDegrees(heading), std::max(0.0, speed_mps)};
  });
  replay_.push_back({'X', 0, rear_axle.x, rear_axle.y, rear_axle.heading, speed_mps});
}

void SumoWorld::SetEgoExpert() {
  RequireRunning();
  replay_.push_back({'E'});
  Guard("SetEgoExpert", [&] {
    pending_.reset();
    if (!external_) return;
    external_ = false;
    if (!EgoPresent()) return;  // gone (arrived): nothing to hand back
    sumo::Vehicle::setSpeed(ego_id_, -1.0);
    sumo::Vehicle::setSpeedMode(ego_id_, kSpeedModeDefault);
    sumo::Vehicle::setLaneChangeMode(ego_id_, kLaneChangeModeDefault);
  });
}

Snapshot SumoWorld::Observe() const {
  RequireRunning();
  return Guard("Observe", [&] {
    Snapshot s;
    s.time_s = sumo::Simulation::getTime();
    if (!EgoPresent())
      throw SimulatorError("Observe: the ego '" + ego_id_ + "' is not in the simulation at t=" +
                           Text(s.time_s) + " s (arrived or removed)");
    SumoPose ego;
    if (pose_override_) {
      ego = *pose_override_;
    } else {
      const sumo::TraCIPosition p = sumo::Vehicle::getPosition(ego_id_);
      ego = {p.x, p.y, sumo::Vehicle::getAngle(ego_id_)};
    }
    const double yaw = NaviDegreesToYaw(ego.angle_deg);
    const Vec2 rear = Behind({ego.x, ego.y}, yaw, ego_front_length_m_);
    s.ego.rear_axle = {rear.x, rear.y, yaw};
    s.ego.vx = sumo::Vehicle::getSpeed(ego_id_);
    s.ego.vy = sumo::Vehicle::getLateralSpeed(ego_id_);
    s.ego.ax = sumo::Vehicle::getAcceleration(ego_id_);
    s.ego.ay = 0.0;
    s.ego.edge = sumo::Vehicle::getRoadID(ego_id_);
    s.ego.lane_index = sumo::Vehicle::getLaneIndex(ego_id_);

    // Sorted ids: the order survives LoadState, which re-creates vehicles.
    std::vector<std::string> vehicles = sumo::Vehicle::getIDList();
    std::sort(vehicles.begin(), vehicles.end());
    for (const std::string& id : vehicles) {
      if (id == ego_id_) continue;
      ObjectSnapshot o;
      o.id = id;
      const std::string vclass = sumo::Vehicle::getVehicleClass(id);
      if ((sumo::Vehicle::getStopState(id) & kStopStateParking) != 0) {
        o.type = core::ObjectType::kStatic;
      } else if (vclass == "pedestrian") {
        o.type = core::ObjectType::kPedestrian;
      } else if (vclass == "bicycle") {
        o.type = core::ObjectType::kBicycle;
      }
      o.length = sumo::Vehicle::getLength(id);
      o.width = sumo::Vehicle::getWidth(id);
      const sumo::TraCIPosition p = sumo::Vehicle::getPosition(id);
      const double heading = NaviDegreesToYaw(sumo::Vehicle::getAngle(id));
      const Vec2 c = Behind({p.x, p.y}, heading, 0.5 * o.length);
      o.center = {c.x, c.y, heading};
      const double v = sumo::Vehicle::getSpeed(id);
      o.vx = v * std::cos(heading);
      o.vy = v * std::sin(heading);
      s.objects.push_back(std::move(o));
    }
    std::vector<std::string> persons = sumo::Person::getIDList();
    std::sort(persons.begin(), persons.end());
    for (const std::string& id : persons) {
      if (!sumo::Person::getVehicle(id).empty()) continue;  // riding: inside that vehicle
      ObjectSnapshot o;
      o.id = id;
      o.type = core::ObjectType::kPedestrian;
      o.length = sumo::Person::getLength(id);
      o.width = sumo::Person::getWidth(id);
      const sumo::TraCIPosition p = sumo::Person::getPosition(id);  // centre, for persons
      const double heading = NaviDegreesToYaw(sumo::Person::getAngle(id));
      o.center = {p.x, p.y, heading};
      const double v = sumo::Person::getSpeed(id);
      o.vx = v * std::cos(heading);
      o.vy = v * std::sin(heading);
      s.objects.push_back(std::move(o));
    }

    for (const SumoNetwork::TrafficLight& tls : network_.traffic_lights()) {
      const std::string state = sumo::TrafficLight::getRedYellowGreenState(tls.id);
      for (size_t i = 0; i < tls.via.size() && i < state.size(); ++i) {
        for (const std::string& via : tls.via[i])
          s.lights.push_back({via, LightFromChar(state[i])});
      }
    }
    return s;
  });
}

core::Map SumoWorld::MapNear(Vec2 center, double radius_m) const {
  if (!std::isfinite(center.x) || !std::isfinite(center.y) || !(radius_m >= 0.0))
    throw core::ProgrammerError("MapNear: centre must be finite and radius >= 0");
  RequireRunning();
  return Guard("MapNear", [&] { return network_.Near(center, radius_m); });
}

std::vector<std::string> SumoWorld::EgoRouteRoadblocks() const {
  RequireRunning();
  return Guard("EgoRouteRoadblocks", [&] {
    const std::vector<std::string> route = sumo::Vehicle::getRoute(ego_id_);
    const int index = std::max(0, sumo::Vehicle::getRouteIndex(ego_id_));
    const std::string road = sumo::Vehicle::getRoadID(ego_id_);
    const auto roadblocks_from = [&](size_t first) {
      std::vector<std::string> out;
      for (size_t k = first; k < route.size(); ++k) {
        out.push_back(route[k]);
        if (k + 1 >= route.size()) break;
        if (const auto* connectors = network_.Connectors(route[k], route[k + 1]))
          out.insert(out.end(), connectors->begin(), connectors->end());
      }
      return out;
    };
    std::vector<std::string> out = roadblocks_from(static_cast<size_t>(index));
    if (IsInternalId(road)) {
      // On a junction the route index names the edge before it, or, for an
      // externally placed ego, already the edge after it: start at the
      // connector the ego is on, looking one edge back if need be.
      auto at = std::find(out.begin(), out.end(), road);
      if (at == out.end() && index > 0) {
        out = roadblocks_from(static_cast<size_t>(index - 1));
        at = std::find(out.begin(), out.end(), road);
        if (at == out.end()) out = roadblocks_from(static_cast<size_t>(index));
      }
      if (at != out.end()) out.erase(out.begin(), at);
    }
    return out;
  });
}

void SumoWorld::SaveState(const std::string& path) {
  if (path.ends_with(".gz"))
    throw core::ProgrammerError("SaveState: state files are plain XML; '" + path + "' ends in .gz");
  RequireRunning();
  Guard("SaveState('" + path + "')", [&] {
    if (EgoPresent()) {
      sumo::Vehicle::setParameter(ego_id_, kParamType, sumo::Vehicle::getTypeID(ego_id_));
      sumo::Vehicle::setParameter(ego_id_, kParamControl, external_ ? "external" : "expert");
      sumo::Vehicle::setParameter(ego_id_, kParamSpeed, Num(commanded_speed_mps_));
      sumo::Vehicle::setParameter(ego_id_, kParamPending,
                                  pending_ ? Num(pending_->x) + " " + Num(pending_->y) + " " +
                                                 Num(pending_->angle_deg) + " " +
                                                 Num(pending_->speed_mps)
                                           : "");
      SumoPose pose;
      if (pose_override_) {
        pose = *pose_override_;
      } else {
        const sumo::TraCIPosition p = sumo::Vehicle::getPosition(ego_id_);
        pose = {p.x, p.y, sumo::Vehicle::getAngle(ego_id_)};
      }
      sumo::Vehicle::setParameter(ego_id_, kParamPose,
                                  Num(pose.x) + " " + Num(pose.y) + " " + Num(pose.angle_deg));
    }
    sumo::Simulation::saveState(path);
    if (!std::filesystem::is_regular_file(path))
      throw SimulatorError("SUMO (" + scenario_.name + "): SaveState wrote no file '" + path + "'" +
                           LogTail());
    // Counts relative to this world's start: right for a fresh SUMO. Then
    // the replay log, which LoadState prefers (exact).
    WriteTextFile(path, SubtractRngCounts(ReadTextFile(path), rng_base_) +
                            (replay_valid_ ? FormatReplayLog({ScenarioKey(), replay_}) : ""));
  });
}

void SumoWorld::RestoreEgoControl() {
  external_ = false;
  pending_.reset();
  pose_override_.reset();
  commanded_speed_mps_ = 0.0;
  if (!EgoPresent()) return;
  // SUMO 1.15 saves the type of a vehicle added through libsumo but not
  // the vehicle's reference to it: such an ego comes back as
  // DEFAULT_VEHTYPE. Put it back on its own type before anything moves.
  const std::string type = sumo::Vehicle::getParameter(ego_id_, kParamType);
  if (!type.empty() && type != sumo::Vehicle::getTypeID(ego_id_))
    sumo::Vehicle::setType(ego_id_, type);
  ego_front_length_m_ = EgoFrontLength(sumo::Vehicle::getLength(ego_id_));
  const std::vector<double> speed = ParseNumbers(sumo::Vehicle::getParameter(ego_id_, kParamSpeed));
  if (speed.size() == 1) commanded_speed_mps_ = speed[0];
  if (sumo::Vehicle::getParameter(ego_id_, kParamControl) == "external") {
    // SUMO's state keeps neither speed nor lane change modes nor setSpeed.
    sumo::Vehicle::setSpeedMode(ego_id_, kSpeedModeExternal);
    sumo::Vehicle::setLaneChangeMode(ego_id_, kLaneChangeModeExternal);
    sumo::Vehicle::setSpeed(ego_id_, commanded_speed_mps_);
    external_ = true;
    const std::vector<double> p = ParseNumbers(sumo::Vehicle::getParameter(ego_id_, kParamPending));
    if (p.size() == 4) pending_ = EgoCommand{p[0], p[1], p[2], p[3]};
  }
  const std::vector<double> pose = ParseNumbers(sumo::Vehicle::getParameter(ego_id_, kParamPose));
  if (pose.size() == 3) pose_override_ = SumoPose{pose[0], pose[1], pose[2]};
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
  Boot(false);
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

}  // namespace
}  // namespace internal

std::unique_ptr<World> OpenSumoWorld(const scenarios::Scenario& scenario,
                                     const SumoOptions& options) {
  if (internal::g_world_open.exchange(true)) {
    throw SimulatorError("OpenSumoWorld('" + scenario.name +
                         "'): a SUMO world is already open in this process (libsumo holds one "
                         "simulation per process; use worker processes)");
  }
  std::unique_ptr<internal::SumoWorld> world;
  try {
    world = std::make_unique<internal::SumoWorld>(scenario, options);
  } catch (...) {
    internal::g_world_open.store(false);
    throw;
  }
  // On failure the world's destructor closes SUMO and frees the slot.
  world->Open();
  return world;
}

}  // namespace gtrs::sim

#include "sim/sumo/sumo_world_impl.h"

namespace gtrs::sim::internal {
std::atomic<bool> g_world_open{false};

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
  g_world_open.store(false);
  // A forked copy of the world (a rollout, one planner of several) leaves
  // the files to the world that made them.
  if (::getpid() != owner_pid_) return;
  std::error_code ec;
  if (!log_path_.empty()) std::filesystem::remove(log_path_, ec);
  if (!probe_path_.empty()) std::filesystem::remove(probe_path_, ec);
  if (!base_state_path_.empty()) std::filesystem::remove(base_state_path_, ec);
  for (const std::string& f : filtered_routes_) std::filesystem::remove(f, ec);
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

std::vector<std::string> SumoWorld::StartArgs(const std::string& state_file,
                                              const std::vector<std::string>& routes) const {
  std::vector<std::string> args = {"sumo", "-n", scenario_.net_file};
  if (!routes.empty()) {
    args.insert(args.end(), {"-r", Join(routes, ",")});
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
  std::vector<std::string> routes = scenario_.route_files;
  if (!state_file.empty()) {
    // Person flows the state already holds stay out (state_file.h).
    const std::string state = ReadTextFile(state_file);
    for (size_t i = 0; i < routes.size(); ++i) {
      const std::optional<std::string> kept = WithoutFlowsInState(ReadTextFile(routes[i]), state);
      if (!kept) continue;
      routes[i] = stem_ + ".routes" + std::to_string(i) + ".xml";
      WriteTextFile(routes[i], *kept);
      filtered_routes_.push_back(routes[i]);
    }
  }
  try {
    sumo::Simulation::start(StartArgs(state_file, routes));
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

void SumoWorld::Open() {
  ValidateScenario();
  static std::atomic<int> counter{0};
  owner_pid_ = ::getpid();
  stem_ = (std::filesystem::temp_directory_path() /
           ("gtrs_sumo_" + std::to_string(::getpid()) + "_" + std::to_string(counter++)))
              .string();
  log_path_ = stem_ + ".log";
  probe_path_ = stem_ + ".probe.xml";
  // SUMO 1.15 warns without SUMO_HOME (it locates the XML schemas there).
  if (std::getenv("SUMO_HOME") == nullptr && std::filesystem::is_directory("/usr/share/sumo"))
    ::setenv("SUMO_HOME", "/usr/share/sumo", 0);
  if (options_.start == SumoOptions::Start::kFromState) {
    OpenFromState();
  } else {
    Boot(true);
  }
}

void SumoWorld::Boot(bool cache_network) {
  StartSumo("");
  Guard("reading the network", [&] {
    ProbeRngBase({});
    if (cache_network) {
      network_ = SumoNetwork::Read();
      network_read_ = true;
    }
  });
  if (!scenario_.ego.route.empty()) InsertEgo();
  RunToT0();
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

}  // namespace gtrs::sim::internal

namespace gtrs::sim {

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

// Runs every scenario of the shipped suites in the `sumo` binary (a
// subprocess, not libsumo) with SUMO's own driver for the ego, and checks
// that the ego is in the network, without teleporting or colliding, at every
// 0.1 s step from t0 - 2 s (where the runner takes over, sim/evaluation.h;
// the loader only asks for 1.5 s) to t0 + duration_s + 4 s. CTest label
// `sumo`.
// The run mirrors the harness (sim/sumo): step 0.1 s, the scenario's seed,
// no teleports, collisions only warned, and an inserted ego of the harness'
// expert type (5.176 x 2.297 m, accel 2.0, decel 3.0 m/s^2, no dawdling).
//
// Environment: SUMO_BINARY (default "sumo"); GTRS_SUMO_SCENARIOS (a
// substring: only scenarios whose name holds it run); GTRS_SUMO_SUITES
// (comma-separated suite files to check as well, for suite authors).

#include <gtest/gtest.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "scenarios/scenario.h"
#include "scenarios/suite_io.h"

namespace gtrs::scenarios {
namespace {

namespace fs = std::filesystem;

constexpr double kAfterS = 4.0;     // the ego must outlive t0 + duration_s by this
constexpr double kHandoverS = 2.0;  // ... and be in the network from t0 - this

// The harness' expert ego type, as sim/sumo sets it up for an inserted ego.
constexpr char kEgoType[] =
    R"(<vType id="gtrs_check_ego" length="5.176" width="2.297" accel="2.0" decel="3.0" )"
    R"(sigma="0"/>)";

struct EgoSample {
  double x = 0.0, y = 0.0, speed = 0.0;
  std::string lane;
};

// Steps (time x 10) at which each traced vehicle was in the network.
using Traces = std::map<std::string, std::map<int64_t, EgoSample>>;

int64_t Step(double t) { return std::llround(t * 10.0); }

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string JoinComma(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ",") + item;
  return out;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Traces ReadFcd(const std::string& path) {
  Traces traces;
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) return traces;
  const tinyxml2::XMLElement* root = doc.RootElement();
  for (const auto* ts = root ? root->FirstChildElement("timestep") : nullptr; ts;
       ts = ts->NextSiblingElement("timestep")) {
    const int64_t step = Step(ts->DoubleAttribute("time"));
    for (const auto* v = ts->FirstChildElement("vehicle"); v;
         v = v->NextSiblingElement("vehicle")) {
      EgoSample s;
      s.x = v->DoubleAttribute("x");
      s.y = v->DoubleAttribute("y");
      s.speed = v->DoubleAttribute("speed");
      s.lane = v->Attribute("lane") ? v->Attribute("lane") : "";
      traces[v->Attribute("id")][step] = s;
    }
  }
  return traces;
}

// Scenarios that can share one SUMO run: egos taken from the same demand
// with the same seed do not change the simulation.
std::string GroupKey(const Scenario& s, size_t index) {
  if (!s.ego.route.empty()) return "inserted#" + std::to_string(index);
  return s.net_file + "|" + JoinComma(s.route_files) + "|" + JoinComma(s.additional_files) + "|" +
         std::to_string(s.seed);
}

std::string EgoRouteFile(const std::vector<const Scenario*>& group, const fs::path& dir) {
  const fs::path file = dir / "ego.rou.xml";
  std::ofstream out(file);
  out << "<routes>\n  " << kEgoType << "\n";
  for (const Scenario* s : group) {
    const EgoSpec& e = s->ego;
    std::string edges;
    for (const std::string& edge : e.route) edges += (edges.empty() ? "" : " ") + edge;
    out << "  <vehicle id=\"" << e.vehicle_id << "\" type=\"gtrs_check_ego\" depart=\""
        << e.depart_s << "\" departLane=\"" << e.depart_lane << "\" departPos=\"" << e.depart_pos_m
        << "\" departSpeed=\"" << e.depart_speed_mps << "\"><route edges=\"" << edges
        << "\"/></vehicle>\n";
  }
  out << "</routes>\n";
  return file.string();
}

// Runs each scenario (or group) of the suite at `path` and checks the ego.
void CheckSuiteInSumo(const std::string& path) {
  const Suite suite = LoadSuite(path);
  const char* binary_env = std::getenv("SUMO_BINARY");
  const std::string binary = binary_env ? binary_env : "sumo";
  const char* filter_env = std::getenv("GTRS_SUMO_SCENARIOS");
  const std::string filter = filter_env ? filter_env : "";
  if (!std::getenv("SUMO_HOME")) setenv("SUMO_HOME", "/usr/share/sumo", 0);

  std::map<std::string, std::vector<const Scenario*>> groups;
  std::vector<std::string> order;
  for (size_t i = 0; i < suite.scenarios.size(); ++i) {
    const Scenario& s = suite.scenarios[i];
    if (!filter.empty() && s.name.find(filter) == std::string::npos) continue;
    const std::string key = GroupKey(s, i);
    if (!groups.count(key)) order.push_back(key);
    groups[key].push_back(&s);
  }

  const fs::path root = fs::path(::testing::TempDir()) /
                        ("suite_sumo_" + std::to_string(::getpid()) + "_" + suite.name);
  const auto started = std::chrono::steady_clock::now();
  int checked = 0;
  for (const std::string& key : order) {
    const std::vector<const Scenario*>& group = groups[key];
    const Scenario& first = *group.front();
    const fs::path dir = root / first.name;
    fs::remove_all(dir);
    fs::create_directories(dir);

    std::vector<std::string> routes = first.route_files;
    std::vector<std::string> ids;
    double end_s = 0.0;
    for (const Scenario* s : group) {
      ids.push_back(s->ego.vehicle_id);
      end_s = std::max(end_s, s->t0_s + s->duration_s + kAfterS + 1.0);
    }
    if (!first.ego.route.empty()) routes.push_back(EgoRouteFile(group, dir));
    const std::string fcd = (dir / "fcd.xml").string();
    const std::string log = (dir / "sumo.log").string();
    std::string cmd = ShellQuote(binary) + " --net-file " + ShellQuote(first.net_file);
    if (!routes.empty()) cmd += " --route-files " + ShellQuote(JoinComma(routes));
    if (!first.additional_files.empty()) {
      cmd += " --additional-files " + ShellQuote(JoinComma(first.additional_files));
    }
    std::ostringstream end_text;
    end_text << end_s;
    cmd += " --seed " + std::to_string(first.seed) + " --step-length 0.1 --begin 0 --end " +
           end_text.str() + " --fcd-output " + ShellQuote(fcd) + " --device.fcd.explicit " +
           ShellQuote(JoinComma(ids)) +
           " --time-to-teleport -1 --collision.action warn"
           " --no-step-log true --duration-log.disable true --xml-validation never > " +
           ShellQuote(log) + " 2>&1";
    const int rc = std::system(cmd.c_str());
    const std::string log_text = ReadText(log);
    ASSERT_EQ(rc, 0) << first.name << ": sumo failed:\n" << cmd << "\n" << log_text;
    const Traces traces = ReadFcd(fcd);

    for (const Scenario* s : group) {
      ++checked;
      const std::string& id = s->ego.vehicle_id;
      std::istringstream lines(log_text);
      for (std::string line; std::getline(lines, line);) {
        const bool about_ego = line.find("'" + id + "'") != std::string::npos;
        const bool bad = line.find("Teleporting") != std::string::npos ||
                         line.find("collision") != std::string::npos;
        EXPECT_FALSE(about_ego && bad) << s->name << ": " << line;
      }
      auto it = traces.find(id);
      if (it == traces.end()) {
        ADD_FAILURE() << s->name << ": ego '" << id << "' never in the network";
        continue;
      }
      const std::map<int64_t, EgoSample>& trace = it->second;
      const int64_t from = Step(s->t0_s - kHandoverS);
      const int64_t to = Step(s->t0_s + s->duration_s + kAfterS);
      int64_t missing = -1;
      for (int64_t k = from; k <= to && missing < 0; ++k) {
        if (!trace.count(k)) missing = k;
      }
      std::ostringstream where;
      where << std::fixed << std::setprecision(1) << "not in the network at " << missing / 10.0
            << " s (needed from " << from / 10.0 << " to " << to / 10.0
            << " s; in the network from " << trace.begin()->first / 10.0 << " to "
            << trace.rbegin()->first / 10.0 << " s)";
      EXPECT_LT(missing, 0) << s->name << ": ego '" << id << "' " << where.str();
      // What the ego did in the closed-loop window, for the record.
      double distance = 0.0, vmin = 0.0, vmax = 0.0;
      std::vector<std::string> lanes;
      const EgoSample* prev = nullptr;
      for (int64_t k = Step(s->t0_s); k <= Step(s->t0_s + s->duration_s); ++k) {
        auto sample = trace.find(k);
        if (sample == trace.end()) continue;
        if (prev) distance += std::hypot(sample->second.x - prev->x, sample->second.y - prev->y);
        vmin = prev ? std::min(vmin, sample->second.speed) : sample->second.speed;
        vmax = std::max(vmax, sample->second.speed);
        if (lanes.empty() || lanes.back() != sample->second.lane)
          lanes.push_back(sample->second.lane);
        prev = &sample->second;
      }
      std::printf(
          "%-28s departed %7.1f s (+%4.1f) t0 %7.1f  window: %6.1f m, v %4.1f..%4.1f m/s, %s\n",
          s->name.c_str(), trace.begin()->first / 10.0,
          trace.begin()->first / 10.0 - s->ego.depart_s, s->t0_s, distance, vmin, vmax,
          JoinComma(lanes).c_str());
    }
    fs::remove_all(dir);
  }
  fs::remove_all(root);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf("%s: %d scenarios in %zu SUMO runs, %.1f s\n", suite.name.c_str(), checked,
              order.size(), seconds);
  if (filter.empty()) {
    EXPECT_GT(checked, 0);
  }
}

class ShippedSuiteInSumo : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedSuiteInSumo, EgoDrivesFromDepartureToTheEnd) {
  CheckSuiteInSumo(std::string(GTRS_SOURCE_DIR) + "/scenarios/suites/" + GetParam());
}

INSTANTIATE_TEST_SUITE_P(Shipped, ShippedSuiteInSumo,
                         ::testing::Values("default.json", "bologna.json", "train.json"),
                         [](const auto& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

// Suites being written: GTRS_SUMO_SUITES=a.json,b.json checks those too.
TEST(SuiteInSumo, SuitesFromTheEnvironment) {
  const char* env = std::getenv("GTRS_SUMO_SUITES");
  if (!env || !*env) GTEST_SKIP() << "GTRS_SUMO_SUITES not set";
  std::stringstream list(env);
  for (std::string path; std::getline(list, path, ',');) {
    if (!path.empty()) CheckSuiteInSumo(path);
  }
}

}  // namespace
}  // namespace gtrs::scenarios

#include "core/scene_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/npy.h"
#include "core/scene.h"
#include "tests/support/scene_builder.h"
#include "tests/support/test_support.h"

#ifndef GTRS_TEST_FIXTURES
#error "GTRS_TEST_FIXTURES must be defined as the absolute path of tests/fixtures"
#endif

namespace gtrs::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Shape = std::vector<std::size_t>;

std::string NpyFixture(const std::string& name) {
  return std::string(GTRS_TEST_FIXTURES) + "/npy/" + name;
}

// A valid scene with history, a junction, 4 objects (one of each type), a
// traffic light, 3 named candidates, the human and PDM-Closed.
Scene BaseScene() {
  gtrs::testing::SceneBuilder b(8.0);
  b.WithJunction(40.0, 60.0).WithHistory(8.0, 0.5);
  b.AddObject("veh0", ObjectType::kVehicle, 20.0, 0.0, 0.0, 5.0);
  b.AddObject("ped1", ObjectType::kPedestrian, 30.0, 4.0, 1.5, 0.0, 1.2, 0.6, 0.6);
  b.AddObject("bike2", ObjectType::kBicycle, 10.0, 3.5, 0.0, 4.0, 0.0, 1.8, 0.7);
  b.AddObject("cone3", ObjectType::kStatic, 35.0, 1.0, 0.3, 0.0, 0.0, 0.5, 0.5, 0.0);
  b.AddLight("j_c0", LightState::kRed);
  b.scene.traffic_lights[0].states[3].state = LightState::kGreen;
  b.Candidates({gtrs::testing::StraightTrajectory(8.0),
                gtrs::testing::StraightTrajectory(8.0, -2.0),
                gtrs::testing::LaneChangeTrajectory(8.0, 3.5, 3.0)});
  b.scene.candidates.names = {"keep", "brake", "change"};
  b.scene.ego.pose = {1.25, -0.5, 0.125};
  b.scene.ego.ax = 0.5;
  b.scene.ego.steering_angle = -0.03;
  return b.scene;
}

using gtrs::testing::ExpectInputError;

class SceneIoTest : public gtrs::testing::TempDirTest {
 protected:
  static json BaseJson() { return json::parse(SceneToJson(BaseScene())); }

  std::string WriteText(const std::string& text, const std::string& name = "scene.json") const {
    const std::string path = Temp(name);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    EXPECT_TRUE(out.good()) << path;
    return path;
  }
  std::string WriteJson(const json& j, const std::string& name = "scene.json") const {
    return WriteText(j.dump(1), name);
  }

  // Writes j as scene.json and expects ReadScene to fail at `field`, e.g.
  // "scene.json: objects[3].states[2].t: times must increase".
  void ExpectSceneError(const json& j, const std::string& field,
                        const std::vector<std::string>& fragments) const {
    const std::string path = WriteJson(j);
    SCOPED_TRACE(field);
    ExpectInputError([&] { ReadScene(path); }, path + ": " + field, fragments);
  }
};

// --- Top-level fields ------------------------------------------------------------

TEST_F(SceneIoTest, RejectsUnknownFormat) {
  json j = BaseJson();
  j["format"] = "epdms-scene/2";
  ExpectSceneError(j, "format",
                   {"unknown format 'epdms-scene/2'", "this reader reads 'epdms-scene/1'"});
  j["format"] = 1;
  ExpectSceneError(j, "format", {"expected a string, got an integer"});
}

TEST_F(SceneIoTest, RejectsMissingFields) {
  struct Case {
    std::function<void(json&)> edit;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j["ego"].erase("vx"); }, "ego.vx"},
      {[](json& j) { j.erase("format"); }, "format"},
      {[](json& j) { j.erase("candidates"); }, "candidates"},
      {[](json& j) { j["ego"]["vehicle"].erase("wheel_base"); }, "ego.vehicle.wheel_base"},
      {[](json& j) { j["history"][2].erase("heading"); }, "history[2].heading"},
      {[](json& j) { j["map"]["lanes"][4].erase("polygon"); }, "map.lanes[4].polygon"},
      {[](json& j) { j["objects"][2]["states"][5].erase("vy"); }, "objects[2].states[5].vy"},
      {[](json& j) { j["traffic_lights"][0]["states"][1].erase("state"); },
       "traffic_lights[0].states[1].state"},
      {[](json& j) { j["candidates"].erase("interval"); }, "candidates.interval"},
      {[](json& j) { j["human"].erase("poses"); }, "human.poses"},
  };
  for (const Case& c : cases) {
    json j = BaseJson();
    c.edit(j);
    ExpectSceneError(j, c.field, {"missing field"});
  }
}

TEST_F(SceneIoTest, RejectsMistypedFields) {
  struct Case {
    std::function<void(json&)> edit;
    std::string field;
    std::string problem;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j["objects"][0]["length"] = "4.5"; }, "objects[0].length",
       "expected a number, got a string"},
      {[](json& j) { j["ego"]["x"] = nullptr; }, "ego.x", "expected a number, got null"},
      {[](json& j) { j["token"] = 5; }, "token", "expected a string, got an integer"},
      {[](json& j) { j["map"]["lanes"][2]["connector"] = 1; }, "map.lanes[2].connector",
       "expected true or false, got an integer"},
      {[](json& j) { j["horizon_steps"] = 40.5; }, "horizon_steps",
       "expected an integer, got a number"},
      {[](json& j) { j["history"] = json::object(); }, "history",
       "expected an array, got an object"},
      {[](json& j) { j["ego"] = json::array(); }, "ego", "expected an object, got an array"},
      {[](json& j) {
         j["map"]["lanes"][0]["polygon"][1] = {1.0, 2.0, 3.0};
       },
       "map.lanes[0].polygon[1]", "expected [x, y], got 3 values"},
      {[](json& j) {
         j["candidates"]["poses"][2][7] = {1.0, 2.0};
       },
       "candidates.poses[2][7]", "expected [x, y, heading], got 2 values"},
      {[](json& j) { j["candidates"]["poses"][1][3][2] = true; }, "candidates.poses[1][3][2]",
       "expected a number, got a boolean"},
      {[](json& j) { j["objects"][1]["width"] = -0.6; }, "objects[1].width", "must be positive"},
      {[](json& j) { j["ego"]["vehicle"]["width"] = 0; }, "ego.vehicle.width", "must be positive"},
  };
  for (const Case& c : cases) {
    json j = BaseJson();
    c.edit(j);
    ExpectSceneError(j, c.field, {c.problem});
  }
}

// NaN and Infinity are not JSON: the parser rejects the literal, and the
// message gives the file, the line and the column, and says why.
TEST_F(SceneIoTest, RejectsNanAndInfinityLiterals) {
  const std::string marker = "\"@@VALUE@@\"";
  for (const bool pretty : {true, false}) {
    json j = BaseJson();
    j["objects"][1]["states"][2]["x"] = "@@VALUE@@";
    const std::string text = pretty ? j.dump(1) : j.dump();
    const std::size_t pos = text.find(marker);
    ASSERT_NE(pos, std::string::npos);
    const std::size_t line_start =
        text.rfind('\n', pos) == std::string::npos ? 0 : text.rfind('\n', pos) + 1;
    const std::size_t line = 1 + std::count(text.begin(), text.begin() + pos, '\n');
    const std::size_t column = pos - line_start + 1;
    for (const std::string literal : {"NaN", "Infinity", "-Infinity"}) {
      SCOPED_TRACE(literal + (pretty ? " pretty" : " compact"));
      std::string bad = text;
      bad.replace(pos, marker.size(), literal);
      const std::string path = WriteText(bad);
      // For "-Infinity" the parser stops at the 'I' after the sign.
      const std::size_t col = literal[0] == '-' ? column + 1 : column;
      ExpectInputError(
          [&] { ReadScene(path); }, path,
          {"invalid JSON at line " + std::to_string(line) + ", column " + std::to_string(col) + ":",
           "(NaN and Infinity are not JSON numbers)"});
      // ParseScene names the file it is given.
      ExpectInputError([&] { ParseScene(bad, "inline.json", dir_.string()); }, "inline.json",
                       {"invalid JSON at line " + std::to_string(line)});
    }
  }
}

TEST_F(SceneIoTest, RejectsOtherInvalidJson) {
  ExpectInputError([&] { ParseScene("", "empty.json", "."); }, "empty.json",
                   {"invalid JSON at line 1, column 1", "unexpected end of input"});
  const std::string text = BaseJson().dump(1);
  const std::string cut = text.substr(0, text.size() / 2);
  ExpectInputError([&] { ParseScene(cut, "cut.json", "."); }, "cut.json",
                   {"invalid JSON at line "});
  ExpectInputError([&] { ParseScene("[1, 2]", "array.json", "."); }, "array.json",
                   {"expected an object, got an array"});
}

// 1e999 is valid JSON syntax but overflows a double: a clear InputError, not
// an infinity and not a foreign exception.
TEST_F(SceneIoTest, RejectsOverflowingNumbers) {
  for (const std::string literal : {"1e999", "-1e999"}) {
    SCOPED_TRACE(literal);
    json j = BaseJson();
    j["objects"][0]["states"][0]["x"] = "@@VALUE@@";
    std::string text = j.dump(1);
    const std::size_t pos = text.find("\"@@VALUE@@\"");
    ASSERT_NE(pos, std::string::npos);
    text.replace(pos, 11, literal);
    const std::string path = WriteText(text);
    ExpectInputError([&] { ReadScene(path); }, path,
                     {"invalid JSON", "number overflow parsing '" + literal + "'", "finite"});
  }
  // The largest finite double is fine.
  json j = BaseJson();
  j["objects"][0]["states"][0]["x"] = std::numeric_limits<double>::max();
  const Scene scene = ReadScene(WriteJson(j));
  EXPECT_EQ(scene.objects[0].states[0].pose.x, std::numeric_limits<double>::max());
}

TEST_F(SceneIoTest, RejectsWrongDtAndHorizonAndKind) {
  json j = BaseJson();
  j["dt"] = 0.5;
  ExpectSceneError(j, "dt", {"dt must be 0.1"});
  j = BaseJson();
  j["horizon_steps"] = 41;
  ExpectSceneError(j, "horizon_steps", {"horizon_steps must be 40"});
  // 2^32 + 40 must not wrap around to 40.
  j["horizon_steps"] = 4294967336LL;
  ExpectSceneError(j, "horizon_steps", {"integer out of range"});
  j = BaseJson();
  j["kind"] = "replay";
  ExpectSceneError(j, "kind", {"unknown kind 'replay'"});
}

// --- Times ---------------------------------------------------------------------------

TEST_F(SceneIoTest, RejectsNonIncreasingObjectTimes) {
  json j = BaseJson();
  ASSERT_EQ(j["objects"].size(), 4u);
  j["objects"][3]["states"] = BaseJson()["objects"][0]["states"];
  j["objects"][3]["states"][2]["t"] = j["objects"][3]["states"][1]["t"];
  const std::string path = WriteJson(j);
  try {
    ReadScene(path);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": objects[3].states[2].t: times must increase");
  }
  // Decreasing also fails.
  j["objects"][3]["states"][2]["t"] = 0.2;
  ExpectSceneError(j, "objects[3].states[2].t", {"times must increase"});
}

TEST_F(SceneIoTest, RejectsNonIncreasingHistoryAndLightTimes) {
  json j = BaseJson();
  j["history"][2]["t"] = -1.5;
  ExpectSceneError(j, "history[2].t", {"times must increase"});
  j = BaseJson();
  j["traffic_lights"][0]["states"][4]["t"] = 0.5;
  ExpectSceneError(j, "traffic_lights[0].states[4].t", {"times must increase"});
}

TEST_F(SceneIoTest, RejectsHistoryNotEndingAtZero) {
  json j = BaseJson();
  ASSERT_EQ(j["history"].size(), 4u);
  j["history"][3]["t"] = -0.1;
  ExpectSceneError(j, "history[3].t", {"history must end at t = 0"});
  j["history"][3]["t"] = 0.5;
  ExpectSceneError(j, "history[3].t", {"history must end at t = 0"});
  j["history"] = json::array({BaseJson()["history"][3]});
  ExpectSceneError(j, "history", {"needs at least 2 states, or none"});
  // No history at all is fine.
  j["history"] = json::array();
  EXPECT_TRUE(ReadScene(WriteJson(j)).history.empty());
}

TEST_F(SceneIoTest, RejectsObjectsWithoutStates) {
  json j = BaseJson();
  j["objects"][2]["states"] = json::array();
  ExpectSceneError(j, "objects[2].states", {"an object needs at least one state"});
}

// --- Map and cross references ------------------------------------------------------------

TEST_F(SceneIoTest, RejectsPolygonsWithFewerThanThreePoints) {
  json j = BaseJson();
  j["map"]["lanes"][1]["polygon"] = {{0.0, 0.0}, {1.0, 0.0}};
  ExpectSceneError(j, "map.lanes[1].polygon", {"a polygon needs at least 3 points, got 2"});
  j = BaseJson();
  j["map"]["roadblocks"][0]["polygon"] = json::array();
  ExpectSceneError(j, "map.roadblocks[0].polygon", {"a polygon needs at least 3 points, got 0"});
  j = BaseJson();
  j["map"]["intersections"][0]["polygon"] = {{0.0, 0.0}};
  ExpectSceneError(j, "map.intersections[0].polygon", {"a polygon needs at least 3 points, got 1"});
}

TEST_F(SceneIoTest, RejectsPolygonsEnclosingNoArea) {
  json j = BaseJson();
  j["map"]["lanes"][0]["polygon"] = {{0.0, 0.0}, {1.0, 0.0}, {2.0, 0.0}};
  ExpectSceneError(j, "map.lanes[0].polygon", {"enclose no area"});
  j = BaseJson();
  j["map"]["roadblocks"][1]["polygon"] = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 0.0}};
  ExpectSceneError(j, "map.roadblocks[1].polygon", {"enclose no area"});
}

TEST_F(SceneIoTest, RejectsLightsOnLanesThatAreNotConnectors) {
  json j = BaseJson();
  j["traffic_lights"][0]["lane"] = "e1_0";
  ExpectSceneError(j, "traffic_lights[0].lane", {"'e1_0' is not a lane connector"});
}

TEST_F(SceneIoTest, ToleratesClosedPolygonRing) {
  json j = BaseJson();
  json ring = j["map"]["lanes"][1]["polygon"];
  ASSERT_EQ(ring.size(), 4u);
  ring.push_back(ring[0]);
  j["map"]["lanes"][1]["polygon"] = ring;
  const Scene scene = ReadScene(WriteJson(j));
  EXPECT_EQ(scene.map.lanes[1].polygon.ring.size(), 4u);
}

TEST_F(SceneIoTest, RejectsUnknownRouteRoadblock) {
  json j = BaseJson();
  ASSERT_GE(j["route"]["roadblocks"].size(), 2u);
  j["route"]["roadblocks"][1] = "nowhere";
  ExpectSceneError(j, "route.roadblocks[1]", {"unknown roadblock 'nowhere'"});
}

TEST_F(SceneIoTest, RejectsBadMapReferences) {
  json j = BaseJson();
  j["map"]["lanes"][3]["roadblock"] = "e9";
  ExpectSceneError(j, "map.lanes[3].roadblock", {"unknown roadblock 'e9'"});
  j = BaseJson();
  j["map"]["lanes"][2]["id"] = "e1_0";
  ExpectSceneError(j, "map.lanes[2].id", {"duplicate lane id 'e1_0'"});
  j = BaseJson();
  j["map"]["roadblocks"][1]["id"] = "e1";
  ExpectSceneError(j, "map.roadblocks[1].id", {"duplicate roadblock id 'e1'"});
  j = BaseJson();
  j["route"]["centerline"] = {{0.0, 0.0, 0.0}};
  ExpectSceneError(j, "route.centerline", {"a centerline needs at least 2 points"});
}

TEST_F(SceneIoTest, RejectsUnknownTrafficLightLane) {
  json j = BaseJson();
  j["traffic_lights"][0]["lane"] = "j_c9";
  ExpectSceneError(j, "traffic_lights[0].lane", {"unknown lane 'j_c9'"});
  j = BaseJson();
  j["traffic_lights"][0]["states"][2]["state"] = "blue";
  ExpectSceneError(j, "traffic_lights[0].states[2].state", {"unknown light state 'blue'"});
}

TEST_F(SceneIoTest, RejectsUnknownObjectType) {
  json j = BaseJson();
  j["objects"][0]["type"] = "truck";
  ExpectSceneError(j, "objects[0].type",
                   {"unknown object type 'truck'", "vehicle, pedestrian, bicycle or static"});
}

// --- Inline candidates and trajectories ------------------------------------------------

TEST_F(SceneIoTest, RejectsRaggedInlineCandidates) {
  json j = BaseJson();
  j["candidates"]["poses"][1].erase(39);
  ExpectSceneError(j, "candidates.poses[1]", {"expected 40 poses like candidate 0, got 39"});
  j = BaseJson();
  j["candidates"]["poses"][2].push_back({1.0, 2.0, 0.0});
  ExpectSceneError(j, "candidates.poses[2]", {"expected 40 poses like candidate 0, got 41"});
  j = BaseJson();
  j["candidates"]["poses"][0] = json::array();
  ExpectSceneError(j, "candidates.poses[0]", {"a candidate needs at least one pose"});
  j = BaseJson();
  j["candidates"]["poses"] = json::array();
  ExpectSceneError(j, "candidates.poses", {"no candidates"});
}

TEST_F(SceneIoTest, RejectsCandidateIntervalMismatch) {
  json j = BaseJson();
  j["candidates"]["interval"] = 0.5;
  ExpectSceneError(j, "candidates.interval",
                   {"40 poses at interval 0.5 s span 20 s, expected 4.0 s"});
  j["candidates"]["interval"] = 0.0;
  ExpectSceneError(j, "candidates.interval", {"interval must be positive"});
  // 3 poses at 4/3 s span 4.0 s but miss the 0.1 s grid.
  j = BaseJson();
  j["candidates"]["interval"] = 4.0 / 3.0;
  for (json& traj : j["candidates"]["poses"]) {
    while (traj.size() > 3) traj.erase(traj.size() - 1);
  }
  ExpectSceneError(j, "candidates.interval", {"is not a multiple or divisor of 0.1 s"});
}

TEST_F(SceneIoTest, RejectsBadCandidateSourcesAndNames) {
  json j = BaseJson();
  j["candidates"]["npy"] = "c.npy";
  ExpectSceneError(j, "candidates", {"give exactly one of 'poses' or 'npy'"});
  j["candidates"].erase("npy");
  j["candidates"].erase("poses");
  ExpectSceneError(j, "candidates", {"give exactly one of 'poses' or 'npy'"});
  j = BaseJson();
  j["candidates"]["names"] = {"a", "b"};
  ExpectSceneError(j, "candidates.names", {"expected 3 names (one per candidate), got 2"});
}

TEST_F(SceneIoTest, RejectsBadHumanAndPdmClosed) {
  json j = BaseJson();
  j["human"]["interval"] = 0.1;  // 8 poses
  ExpectSceneError(j, "human.interval", {"8 poses at interval 0.1 s span 0.8 s"});
  j = BaseJson();
  j["pdm_closed"]["poses"] = json::array();
  ExpectSceneError(j, "pdm_closed.poses", {"a trajectory needs at least one pose"});
}

// --- Candidates from .npy ----------------------------------------------------------------

TEST_F(SceneIoTest, RejectsNpyWithWrongDtype) {
  fs::copy_file(NpyFixture("int32_5.npy"), dir_ / "int32_5.npy");
  json j = BaseJson();
  j["candidates"] = {{"interval", 0.1}, {"npy", "int32_5.npy"}};
  const std::string path = WriteJson(j);
  ExpectInputError([&] { ReadScene(path); }, path + ": candidates.npy",
                   {Temp("int32_5.npy"), "dtype '<i4' is not supported"});
  // An absolute path is used as is.
  j["candidates"]["npy"] = NpyFixture("int32_5.npy");
  const std::string path2 = WriteJson(j);
  ExpectInputError([&] { ReadScene(path2); }, path2 + ": candidates.npy",
                   {NpyFixture("int32_5.npy"), "dtype '<i4' is not supported"});
}

TEST_F(SceneIoTest, RejectsNpyInFortranOrder) {
  fs::copy_file(NpyFixture("fortran_f32_2x3.npy"), dir_ / "fortran.npy");
  json j = BaseJson();
  j["candidates"] = {{"interval", 0.1}, {"npy", "fortran.npy"}};
  const std::string path = WriteJson(j);
  ExpectInputError([&] { ReadScene(path); }, path + ": candidates.npy",
                   {Temp("fortran.npy"), "fortran_order True is not supported"});
}

TEST_F(SceneIoTest, RejectsNpyWithWrongShape) {
  WriteNpy(Temp("c.npy"), {4, 40, 2}, std::vector<float>(4 * 40 * 2, 0.5f));
  json j = BaseJson();
  j["candidates"] = {{"interval", 0.1}, {"npy", "c.npy"}};
  const std::string path = WriteJson(j);
  ExpectInputError([&] { ReadScene(path); }, path + ": candidates.npy",
                   {Temp("c.npy"), "candidates must have shape (N, P, 3), got (4, 40, 2)"});
  WriteNpy(Temp("c.npy"), {40, 3}, std::vector<float>(40 * 3, 0.5f));
  ExpectInputError([&] { ReadScene(path); }, path + ": candidates.npy",
                   {Temp("c.npy"), "candidates must have shape (N, P, 3), got (40, 3)"});
  WriteNpy(Temp("c.npy"), {0, 40, 3}, std::vector<float>{});
  ExpectInputError([&] { ReadScene(path); }, path + ": candidates.npy",
                   {Temp("c.npy"), "candidates must have shape (N, P, 3), got (0, 40, 3)"});
  // Right shape, wrong timing: the interval check still applies.
  WriteNpy(Temp("c.npy"), {2, 20, 3}, std::vector<float>(2 * 20 * 3, 0.5f));
  ExpectInputError([&] { ReadScene(path); }, path + ": candidates.interval",
                   {"20 poses at interval 0.1 s span 2 s"});
}

TEST_F(SceneIoTest, RejectsNonFiniteValuesInNpy) {
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    std::vector<double> data(3 * 40 * 3, 1.0);
    data[(2 * 40 + 17) * 3 + 1] = bad;  // candidate 2, pose 17, y
    WriteNpy(Temp("c.npy"), {3, 40, 3}, data, /*as_float32=*/true);
    json j = BaseJson();
    j["candidates"] = {{"interval", 0.1}, {"npy", "c.npy"}};
    const std::string path = WriteJson(j);
    ExpectInputError([&] { ReadScene(path); }, path + ": candidates.npy",
                     {Temp("c.npy"), "candidate 2, pose 17: value is not finite"});
  }
}

TEST_F(SceneIoTest, RejectsMissingNpy) {
  json j = BaseJson();
  j["candidates"] = {{"interval", 0.1}, {"npy", "vocab/none.npy"}};
  const std::string path = WriteJson(j);
  ExpectInputError([&] { ReadScene(path); }, path + ": candidates.npy",
                   {Temp("vocab/none.npy"), "cannot open file"});
}

// --- Scene files -----------------------------------------------------------------------------

TEST_F(SceneIoTest, RejectsMissingSceneFile) {
  const std::string path = Temp("missing/scene.json");
  ExpectInputError([&] { ReadScene(path); }, path, {"cannot open file"});
  // A directory cannot be read as a scene.
  ExpectInputError([&] { ReadScene(dir_.string()); }, dir_.string(), {});
}

TEST_F(SceneIoTest, RejectsUnreadableSceneFile) {
  const std::string path = WriteJson(BaseJson());
  fs::permissions(path, fs::perms::none);
  if (::access(path.c_str(), R_OK) == 0) GTEST_SKIP() << "running as root: permissions ignored";
  ExpectInputError([&] { ReadScene(path); }, path, {"cannot open file"});
}

// --- Happy paths -------------------------------------------------------------------------

TEST_F(SceneIoTest, RoundTripsThroughWriteScene) {
  Scene scene = BaseScene();
  scene.kind = SceneKind::kSynthetic;
  scene.map.lanes[1].speed_limit_mps.reset();
  scene.map.carparks.push_back({"p1", gtrs::testing::Rect(0.1, 20.0, 10.3, 30.7)});
  const std::string path = Temp("scene.json");
  WriteScene(scene, path);
  const Scene back = ReadScene(path);

  EXPECT_EQ(back.token, "test-scene");
  EXPECT_EQ(back.kind, SceneKind::kSynthetic);
  EXPECT_EQ(back.ego.pose.x, 1.25);
  EXPECT_EQ(back.ego.pose.y, -0.5);
  EXPECT_EQ(back.ego.pose.heading, 0.125);
  EXPECT_EQ(back.ego.vx, 8.0);
  EXPECT_EQ(back.ego.ax, 0.5);
  EXPECT_EQ(back.ego.steering_angle, -0.03);
  EXPECT_EQ(back.ego.vehicle.wheel_base, 3.089);
  EXPECT_EQ(back.ego.vehicle.front_length, 4.049);

  ASSERT_EQ(back.history.size(), 4u);
  EXPECT_EQ(back.history[0].t, -1.5);
  EXPECT_EQ(back.history[1].pose.x, scene.history[1].pose.x);
  EXPECT_EQ(back.history[1].vx, scene.history[1].vx);

  ASSERT_EQ(back.map.lanes.size(), scene.map.lanes.size());
  const Lane& turn = back.map.lanes[5];
  EXPECT_EQ(turn.id, "j_c1");
  EXPECT_EQ(turn.roadblock, "j_c");
  EXPECT_TRUE(turn.connector);
  ASSERT_EQ(turn.polygon.ring.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(turn.polygon.ring[i].x, scene.map.lanes[5].polygon.ring[i].x) << i;
    EXPECT_EQ(turn.polygon.ring[i].y, scene.map.lanes[5].polygon.ring[i].y) << i;
  }
  EXPECT_EQ(turn.polygon.box.max_y, 12.0);
  EXPECT_EQ(back.map.lanes[0].successors, std::vector<std::string>{"j_c0"});
  EXPECT_EQ(back.map.lanes[0].speed_limit_mps.value_or(-1.0), 13.9);
  EXPECT_FALSE(back.map.lanes[1].speed_limit_mps.has_value());
  ASSERT_EQ(back.map.carparks.size(), 1u);
  EXPECT_EQ(back.map.carparks[0].polygon.ring[2].y, 30.7);
  EXPECT_EQ(back.route.roadblocks, (std::vector<std::string>{"e1", "j_c", "e3"}));
  EXPECT_EQ(back.route.centerline.size(), scene.route.centerline.size());

  ASSERT_EQ(back.objects.size(), 4u);
  EXPECT_EQ(back.objects[1].id, "ped1");
  EXPECT_EQ(back.objects[1].type, ObjectType::kPedestrian);
  EXPECT_EQ(back.objects[1].length, 0.6);
  ASSERT_EQ(back.objects[1].states.size(), 9u);
  const ObjectState& st = back.objects[1].states[3];
  EXPECT_EQ(st.t, scene.objects[1].states[3].t);
  EXPECT_EQ(st.pose.y, scene.objects[1].states[3].pose.y);
  EXPECT_EQ(st.pose.heading, 1.5);
  EXPECT_EQ(st.vy, 1.2);
  EXPECT_EQ(back.objects[3].type, ObjectType::kStatic);
  EXPECT_EQ(back.objects[3].states.size(), 1u);

  ASSERT_EQ(back.traffic_lights.size(), 1u);
  EXPECT_EQ(back.traffic_lights[0].lane, "j_c0");
  ASSERT_EQ(back.traffic_lights[0].states.size(), 9u);
  EXPECT_EQ(back.traffic_lights[0].states[2].state, LightState::kRed);
  EXPECT_EQ(back.traffic_lights[0].states[3].state, LightState::kGreen);
  EXPECT_EQ(back.traffic_lights[0].states[3].t, scene.traffic_lights[0].states[3].t);

  EXPECT_EQ(back.candidates.interval, 0.1);
  EXPECT_EQ(back.candidates.num_poses, 40);
  ASSERT_EQ(back.candidates.size(), 3);
  EXPECT_EQ(back.candidates.names, (std::vector<std::string>{"keep", "brake", "change"}));
  for (std::size_t i = 0; i < scene.candidates.poses.size(); ++i) {
    ASSERT_EQ(back.candidates.poses[i].x, scene.candidates.poses[i].x) << i;
    ASSERT_EQ(back.candidates.poses[i].y, scene.candidates.poses[i].y) << i;
    ASSERT_EQ(back.candidates.poses[i].heading, scene.candidates.poses[i].heading) << i;
  }
  EXPECT_EQ(back.candidates.Get(2).poses[39].y, scene.candidates.poses[2 * 40 + 39].y);

  ASSERT_TRUE(back.human.has_value());
  EXPECT_EQ(back.human->interval, 0.5);
  ASSERT_EQ(back.human->poses.size(), 8u);
  EXPECT_EQ(back.human->poses[7].x, scene.human->poses[7].x);
  ASSERT_TRUE(back.pdm_closed.has_value());
  EXPECT_EQ(back.pdm_closed->interval, 0.1);
  ASSERT_EQ(back.pdm_closed->poses.size(), 40u);
  EXPECT_EQ(back.pdm_closed->poses[20].x, scene.pdm_closed->poses[20].x);

  // Every value survives: writing again gives the same text.
  EXPECT_EQ(SceneToJson(back), SceneToJson(scene));
}

// The writer prints what nlohmann's dump(1) of the same document prints:
// key order, indentation, empty containers, null, and its shortest
// round-trip numbers (zeros, -0, integral doubles, tiny and huge values).
TEST_F(SceneIoTest, WritesWhatTheJsonLibraryPrints) {
  Scene scene = BaseScene();
  scene.map.lanes[1].speed_limit_mps.reset();
  scene.map.lanes[0].successors.clear();
  scene.map.crosswalks.push_back({"x\"1\\\u00e9", gtrs::testing::Rect(0.1, 20.0, 10.3, 30.7)});
  scene.candidates.names = {"a", "b\n", "c"};
  scene.ego.vy = -0.0;
  scene.ego.ax = 5.0;
  scene.ego.ay = 1e-300;
  scene.ego.steering_angle = 123456789012345678.0;
  scene.objects[0].states[0].vx = 0.1 + 0.2;
  scene.objects[0].states[0].vy = -2.5e-5;
  scene.history.clear();
  scene.human.reset();
  for (const Scene& s : {scene, BaseScene()}) {
    const std::string text = SceneToJson(s);
    EXPECT_EQ(text, json::parse(text).dump(1));
  }
  scene.route.centerline.clear();
  scene.traffic_lights.clear();
  const std::string text = SceneToJson(scene);
  EXPECT_EQ(text, json::parse(text).dump(1));
  EXPECT_NE(text.find("\"traffic_lights\": []"), std::string::npos);
  EXPECT_NE(text.find("\"history\": []"), std::string::npos);
  EXPECT_NE(text.find("\"vy\": -0.0"), std::string::npos);
  EXPECT_NE(text.find("\"ax\": 5.0"), std::string::npos);  // a double, not an integer
}

TEST_F(SceneIoTest, ReadsCandidatesFromNpy) {
  std::vector<float> data(3 * 40 * 3);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<float>(i) * 0.1f - 7.0f;
  fs::create_directories(dir_ / "vocab");
  WriteNpy(Temp("vocab/c.npy"), {3, 40, 3}, data);
  json j = BaseJson();
  j["candidates"] = {{"interval", 0.1}, {"npy", "vocab/c.npy"}, {"names", {"a", "b", "c"}}};
  const Scene scene = ReadScene(WriteJson(j));
  EXPECT_EQ(scene.candidates.interval, 0.1);
  EXPECT_EQ(scene.candidates.num_poses, 40);
  ASSERT_EQ(scene.candidates.size(), 3);
  ASSERT_EQ(scene.candidates.poses.size(), 120u);
  for (std::size_t i = 0; i < 120; ++i) {
    ASSERT_EQ(scene.candidates.poses[i].x, static_cast<double>(data[3 * i])) << i;
    ASSERT_EQ(scene.candidates.poses[i].y, static_cast<double>(data[3 * i + 1])) << i;
    ASSERT_EQ(scene.candidates.poses[i].heading, static_cast<double>(data[3 * i + 2])) << i;
  }
  EXPECT_EQ(scene.candidates.names, (std::vector<std::string>{"a", "b", "c"}));

  // ParseScene resolves the relative path against base_dir.
  const Scene parsed = ParseScene(j.dump(), "inline.json", dir_.string());
  EXPECT_EQ(parsed.candidates.poses.size(), 120u);
}

TEST_F(SceneIoTest, HumanAndPdmClosedNullOrAbsentAreNullopt) {
  json j = BaseJson();
  j["human"] = nullptr;
  j.erase("pdm_closed");
  Scene scene = ReadScene(WriteJson(j));
  EXPECT_FALSE(scene.human.has_value());
  EXPECT_FALSE(scene.pdm_closed.has_value());

  j.erase("human");
  j["pdm_closed"] = nullptr;
  scene = ReadScene(WriteJson(j));
  EXPECT_FALSE(scene.human.has_value());
  EXPECT_FALSE(scene.pdm_closed.has_value());

  // And the writer writes null for them.
  const json written = json::parse(SceneToJson(scene));
  EXPECT_TRUE(written["human"].is_null());
  EXPECT_TRUE(written["pdm_closed"].is_null());
}

TEST_F(SceneIoTest, AcceptsOtherIntervalsThatSpanFourSeconds) {
  struct Case {
    int poses;
    double interval;
  };
  for (const Case c : {Case{8, 0.5}, Case{20, 0.2}, Case{4, 1.0}, Case{80, 0.05}}) {
    SCOPED_TRACE(c.poses);
    Scene base = BaseScene();
    gtrs::testing::SceneBuilder b;
    b.scene = base;
    b.Candidates({gtrs::testing::StraightTrajectory(8.0, 0.0, 0.0, c.poses, c.interval),
                  gtrs::testing::StraightTrajectory(6.0, 0.0, 1.0, c.poses, c.interval)});
    const std::string path = Temp("scene.json");
    WriteScene(b.scene, path);
    const Scene scene = ReadScene(path);
    EXPECT_EQ(scene.candidates.interval, c.interval);
    EXPECT_EQ(scene.candidates.num_poses, c.poses);
    ASSERT_EQ(scene.candidates.size(), 2);
    EXPECT_DOUBLE_EQ(scene.candidates.Get(1).poses.back().x, 24.0);
    EXPECT_EQ(scene.candidates.Get(1).poses.back().y, 1.0);
  }
}

TEST_F(SceneIoTest, StaticObjectsMayOmitVelocitiesAgentsMayNot) {
  // NAVSIM reads velocities of agents only: a static object without vx/vy
  // stands still; an agent without them is refused.
  json j = BaseJson();
  int static_index = -1, agent_index = -1;
  for (size_t i = 0; i < j["objects"].size(); ++i) {
    if (j["objects"][i]["type"] == "static" && static_index < 0) static_index = static_cast<int>(i);
    if (j["objects"][i]["type"] == "vehicle" && agent_index < 0) agent_index = static_cast<int>(i);
  }
  ASSERT_GE(static_index, 0);
  ASSERT_GE(agent_index, 0);
  for (auto& st : j["objects"][static_index]["states"]) {
    st.erase("vx");
    st.erase("vy");
  }
  const Scene scene = ReadScene(WriteJson(j));
  for (const auto& st : scene.objects[static_index].states) {
    EXPECT_EQ(st.vx, 0.0);
    EXPECT_EQ(st.vy, 0.0);
  }
  j["objects"][agent_index]["states"][0].erase("vy");
  ExpectSceneError(j, "objects[" + std::to_string(agent_index) + "].states[0].vy",
                   {"missing field"});
}

TEST_F(SceneIoTest, AcceptsObjectWithSingleStateAndScenesWithoutOptionals) {
  json j = BaseJson();
  while (j["objects"][0]["states"].size() > 1) j["objects"][0]["states"].erase(1);
  j["ego"].erase("vehicle");
  j["ego"].erase("steering_angle");
  j["route"].erase("centerline");
  j["map"].erase("carparks");
  j["map"].erase("drivable_areas");
  j["map"]["lanes"][0].erase("centerline");
  j["map"]["lanes"][0].erase("successors");
  j["map"]["lanes"][0]["speed_limit"] = nullptr;
  j["candidates"].erase("names");
  const Scene scene = ReadScene(WriteJson(j));
  EXPECT_EQ(scene.objects[0].states.size(), 1u);
  EXPECT_EQ(scene.ego.vehicle.wheel_base, VehicleParams().wheel_base);
  EXPECT_EQ(scene.ego.steering_angle, 0.0);
  EXPECT_TRUE(scene.route.centerline.empty());
  EXPECT_TRUE(scene.map.carparks.empty());
  EXPECT_TRUE(scene.map.lanes[0].centerline.empty());
  EXPECT_FALSE(scene.map.lanes[0].speed_limit_mps.has_value());
  EXPECT_TRUE(scene.candidates.names.empty());
}

TEST(ValidateCandidatesTest, ChecksShapeAndFiniteness) {
  CandidateSet set;
  set.num_poses = 2;
  set.poses = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  EXPECT_NO_THROW(ValidateCandidates(set, "here"));
  set.poses[3].heading = std::numeric_limits<double>::quiet_NaN();
  ExpectInputError([&] { ValidateCandidates(set, "here"); }, "here",
                   {"candidate 1, pose 1: value is not finite"});
  set.poses.pop_back();
  ExpectInputError([&] { ValidateCandidates(set, "here"); }, "here",
                   {"candidates must have shape (N, P, 3)"});
}

}  // namespace
}  // namespace gtrs::core

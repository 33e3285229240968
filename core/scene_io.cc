#include "core/scene_io.h"

#include <sys/mman.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <unordered_set>

#include "core/error.h"
#include "core/files.h"
#include "core/json_reader.h"
#include "core/npy.h"

namespace gtrs::core {

using nlohmann::json;

namespace {

// Each enum's names in its order: written by *Name, read by ParseName.
constexpr const char* kObjectTypeNames[] = {"vehicle", "pedestrian", "bicycle", "static"};
constexpr const char* kLightStateNames[] = {"red", "yellow", "green", "unknown"};

template <typename Enum, size_t N>
Enum ParseName(const JsonField& node, const char* const (&names)[N], const char* what) {
  const std::string s = node.String();
  std::string expected;
  for (size_t i = 0; i < N; ++i) {
    if (s == names[i]) return static_cast<Enum>(i);
    expected += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + names[i];
  }
  node.Fail(std::string("unknown ") + what + " '" + s + "' (expected " + expected + ")");
}

}  // namespace

const char* ObjectTypeName(ObjectType type) { return kObjectTypeNames[static_cast<int>(type)]; }
const char* LightStateName(LightState state) { return kLightStateNames[static_cast<int>(state)]; }

Trajectory CandidateSet::Get(int i) const {
  Trajectory t;
  t.interval = interval;
  t.poses.assign(poses.begin() + static_cast<std::ptrdiff_t>(i) * num_poses,
                 poses.begin() + static_cast<std::ptrdiff_t>(i + 1) * num_poses);
  return t;
}

namespace {

std::vector<Vec2> ParsePoints(const JsonField& node) {
  std::vector<Vec2> out;
  for (const JsonField& p : node.Array()) {
    const auto xy = p.Array();
    if (xy.size() != 2) p.Fail("expected [x, y], got " + std::to_string(xy.size()) + " values");
    out.push_back({xy[0].Number(), xy[1].Number()});
  }
  return out;
}

Polygon ParsePolygon(const JsonField& node) {
  std::vector<Vec2> pts = ParsePoints(node);
  if (pts.size() < 3)
    node.Fail("a polygon needs at least 3 points, got " + std::to_string(pts.size()));
  // Tolerate an explicitly closed ring; the format says not closed.
  if (pts.size() > 3 && pts.front().x == pts.back().x && pts.front().y == pts.back().y)
    pts.pop_back();
  double twice_area = 0.0;
  for (size_t i = 0, j = pts.size() - 1; i < pts.size(); j = i++)
    twice_area += pts[j].x * pts[i].y - pts[i].x * pts[j].y;
  if (twice_area == 0.0) node.Fail("the polygon's points enclose no area");
  return Polygon(std::move(pts));
}

Pose2 ParsePoseArray(const JsonField& node) {
  const auto v = node.Array();
  if (v.size() != 3)
    node.Fail("expected [x, y, heading], got " + std::to_string(v.size()) + " values");
  return {v[0].Number(), v[1].Number(), v[2].Number()};
}

void RequireIncreasing(const std::vector<JsonField>& items, const std::vector<double>& times) {
  for (size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] > times[i - 1])) items[i]["t"].Fail("times must increase");
  }
}

// Trajectory timing shared by candidates, the human and PDM-Closed.
void CheckInterval(const JsonField& where, double interval, size_t num_poses) {
  if (!(interval > 0.0)) where.Fail("interval must be positive, got " + std::to_string(interval));
  const double span = interval * static_cast<double>(num_poses);
  if (std::abs(span - kHorizonS) > 1e-6) {
    std::ostringstream os;
    os << num_poses << " poses at interval " << interval << " s span " << span
       << " s, expected 4.0 s (t = interval ... 4.0, t = 0 excluded)";
    where.Fail(os.str());
  }
  // The scoring grid samples every 0.1 s; intervals must divide it evenly or
  // be a multiple of it, so that interpolation lands on knots.
  const double ratio = interval / kSceneDt;
  const double inv = kSceneDt / interval;
  if (std::abs(ratio - std::round(ratio)) > 1e-6 && std::abs(inv - std::round(inv)) > 1e-6)
    where.Fail("interval " + std::to_string(interval) + " s is not a multiple or divisor of 0.1 s");
}

Trajectory ParseTrajectory(const JsonField& node) {
  Trajectory t;
  t.interval = node["interval"].Number();
  const JsonField poses = node["poses"];
  for (const JsonField& p : poses.Array()) t.poses.push_back(ParsePoseArray(p));
  if (t.poses.empty()) poses.Fail("a trajectory needs at least one pose");
  CheckInterval(node["interval"], t.interval, t.poses.size());
  return t;
}

// Asks for transparent huge pages under a buffer of megabytes: filling a
// vocabulary's poses otherwise takes one page fault per 4 KiB, each costly
// on a virtual machine. Only whole 2-MiB pages inside the buffer qualify;
// advice the system does not take changes nothing.
void AdviseHugePages(const void* data, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

CandidateSet ParseCandidates(const JsonField& node, const std::string& base_dir) {
  CandidateSet set;
  set.interval = node["interval"].Number();
  const bool inline_poses = node.Has("poses"), from_npy = node.Has("npy");
  if (inline_poses == from_npy) node.Fail("give exactly one of 'poses' or 'npy'");
  if (inline_poses) {
    const auto trajs = node["poses"].Array();
    if (trajs.empty()) node["poses"].Fail("no candidates");
    size_t p = 0;
    for (const JsonField& traj : trajs) {
      const auto poses = traj.Array();
      if (poses.empty()) traj.Fail("a candidate needs at least one pose");
      if (p == 0) p = poses.size();
      if (poses.size() != p)
        traj.Fail("expected " + std::to_string(p) + " poses like candidate 0, got " +
                  std::to_string(poses.size()));
      for (const JsonField& pose : poses) set.poses.push_back(ParsePoseArray(pose));
    }
    set.num_poses = static_cast<int>(p);
  } else {
    const JsonField npy = node["npy"];
    std::filesystem::path file(npy.String());
    if (file.is_relative()) file = std::filesystem::path(base_dir) / file;
    // Straight into the poses (a vocabulary is 8192 x 40 x 3 values: one
    // array of them, not three).
    try {
      VisitNpy(
          file.string(),
          [&](const NpyHeader& header) {
            const std::vector<size_t>& shape = header.shape;
            if (shape.size() != 3 || shape[2] != 3 || shape[0] == 0 || shape[1] == 0)
              throw InputError(file.string(),
                               "candidates must have shape (N, P, 3), got " + FormatShape(shape));
            set.num_poses = static_cast<int>(shape[1]);
            set.poses.reserve(shape[0] * shape[1]);
            AdviseHugePages(set.poses.data(), set.poses.capacity() * sizeof(Pose2));
          },
          // Chunks hold whole poses (rows of the last axis).
          [&](const double* v, size_t n) {
            for (size_t i = 0; i + 2 < n; i += 3) set.poses.push_back({v[i], v[i + 1], v[i + 2]});
          });
    } catch (const InputError& e) {
      npy.Fail(e.what());  // "<scene>: candidates.npy: <npy file>: <problem>"
    }
    try {
      ValidateCandidates(set, file.string());
    } catch (const InputError& e) {
      npy.Fail(e.what());
    }
  }
  CheckInterval(node["interval"], set.interval, static_cast<size_t>(set.num_poses));
  if (auto names = node.Optional("names")) {
    const auto list = names->Array();
    if (static_cast<int>(list.size()) != set.size())
      names->Fail("expected " + std::to_string(set.size()) + " names (one per candidate), got " +
                  std::to_string(list.size()));
    for (const JsonField& n : list) set.names.push_back(n.String());
  }
  return set;
}

ObjectType ParseObjectType(const JsonField& node) {
  return ParseName<ObjectType>(node, kObjectTypeNames, "object type");
}

LightState ParseLightState(const JsonField& node) {
  return ParseName<LightState>(node, kLightStateNames, "light state");
}

double PositiveNumber(const JsonField& node) {
  const double v = node.Number();
  if (!(v > 0.0)) node.Fail("must be positive, got " + std::to_string(v));
  return v;
}

std::vector<Area> ParseAreas(const JsonField& node) {
  std::vector<Area> out;
  for (const JsonField& a : node.Array())
    out.push_back({a["id"].String(), ParsePolygon(a["polygon"])});
  return out;
}

Map ParseMap(const JsonField& node) {
  Map map;
  for (const JsonField& l : node["lanes"].Array()) {
    Lane lane;
    lane.id = l["id"].String();
    lane.roadblock = l["roadblock"].String();
    lane.connector = l["connector"].Bool();
    lane.polygon = ParsePolygon(l["polygon"]);
    if (auto c = l.Optional("centerline")) lane.centerline = ParsePoints(*c);
    if (auto s = l.Optional("speed_limit")) lane.speed_limit_mps = s->Number();
    if (auto s = l.Optional("successors"))
      for (const JsonField& id : s->Array()) lane.successors.push_back(id.String());
    map.lanes.push_back(std::move(lane));
  }
  for (const JsonField& r : node["roadblocks"].Array())
    map.roadblocks.push_back({r["id"].String(), r["connector"].Bool(), ParsePolygon(r["polygon"])});
  map.intersections = ParseAreas(node["intersections"]);
  if (auto c = node.Optional("carparks")) map.carparks = ParseAreas(*c);
  if (auto d = node.Optional("drivable_areas")) map.drivable_areas = ParseAreas(*d);
  if (auto c = node.Optional("crosswalks")) map.crosswalks = ParseAreas(*c);

  // Cross references: ids unique, lanes name existing roadblocks.
  std::unordered_set<std::string> roadblock_ids, lane_ids;
  const auto roadblocks = node["roadblocks"].Array();
  for (size_t i = 0; i < map.roadblocks.size(); ++i) {
    if (!roadblock_ids.insert(map.roadblocks[i].id).second)
      roadblocks[i]["id"].Fail("duplicate roadblock id '" + map.roadblocks[i].id + "'");
  }
  const auto lanes = node["lanes"].Array();
  for (size_t i = 0; i < map.lanes.size(); ++i) {
    if (!lane_ids.insert(map.lanes[i].id).second)
      lanes[i]["id"].Fail("duplicate lane id '" + map.lanes[i].id + "'");
    if (!roadblock_ids.count(map.lanes[i].roadblock))
      lanes[i]["roadblock"].Fail("unknown roadblock '" + map.lanes[i].roadblock + "'");
  }
  return map;
}

EgoState ParseEgo(const JsonField& node) {
  EgoState ego;
  ego.pose = {node["x"].Number(), node["y"].Number(), node["heading"].Number()};
  ego.vx = node["vx"].Number();
  ego.vy = node["vy"].Number();
  ego.ax = node["ax"].Number();
  ego.ay = node["ay"].Number();
  if (auto s = node.Optional("steering_angle")) ego.steering_angle = s->Number();
  if (auto v = node.Optional("vehicle")) {
    ego.vehicle.width = PositiveNumber((*v)["width"]);
    ego.vehicle.front_length = PositiveNumber((*v)["front_length"]);
    ego.vehicle.rear_length = PositiveNumber((*v)["rear_length"]);
    ego.vehicle.wheel_base = PositiveNumber((*v)["wheel_base"]);
  }
  return ego;
}

Scene ParseRoot(const JsonField& root, const std::string& base_dir) {
  Scene scene;
  const JsonField format = root["format"];
  if (format.String() != kSceneFormat)
    format.Fail("unknown format '" + format.String() + "' (this reader reads '" + kSceneFormat +
                "')");
  scene.token = root["token"].String();
  const JsonField kind = root["kind"];
  const std::string k = kind.String();
  if (k == "original")
    scene.kind = SceneKind::kOriginal;
  else if (k == "synthetic")
    scene.kind = SceneKind::kSynthetic;
  else
    kind.Fail("unknown kind '" + k + "' (expected original or synthetic)");
  const JsonField dt = root["dt"];
  if (std::abs(dt.Number() - kSceneDt) > 1e-9) dt.Fail("dt must be 0.1");
  const JsonField steps = root["horizon_steps"];
  if (steps.Int() != kHorizonSteps) steps.Fail("horizon_steps must be 40");

  scene.ego = ParseEgo(root["ego"]);

  const auto history = root["history"].Array();
  std::vector<double> times;
  for (const JsonField& h : history) {
    HistoryState s;
    s.t = h["t"].Number();
    s.pose = {h["x"].Number(), h["y"].Number(), h["heading"].Number()};
    s.vx = h["vx"].Number();
    s.vy = h["vy"].Number();
    s.ax = h["ax"].Number();
    s.ay = h["ay"].Number();
    times.push_back(s.t);
    scene.history.push_back(s);
  }
  RequireIncreasing(history, times);
  if (history.size() == 1) root["history"].Fail("needs at least 2 states, or none");
  if (!history.empty() && std::abs(times.back()) > 1e-6)
    history.back()["t"].Fail("history must end at t = 0");

  scene.map = ParseMap(root["map"]);
  std::unordered_set<std::string> roadblock_ids, lane_ids;
  for (const Roadblock& r : scene.map.roadblocks) roadblock_ids.insert(r.id);
  std::unordered_set<std::string> connector_ids;
  for (const Lane& l : scene.map.lanes) {
    lane_ids.insert(l.id);
    if (l.connector) connector_ids.insert(l.id);
  }

  const JsonField route = root["route"];
  const auto route_blocks = route["roadblocks"].Array();
  for (const JsonField& r : route_blocks) {
    scene.route.roadblocks.push_back(r.String());
    if (!roadblock_ids.count(scene.route.roadblocks.back()))
      r.Fail("unknown roadblock '" + scene.route.roadblocks.back() + "'");
  }
  if (auto c = route.Optional("centerline")) {
    for (const JsonField& p : c->Array()) scene.route.centerline.push_back(ParsePoseArray(p));
    if (scene.route.centerline.size() < 2) c->Fail("a centerline needs at least 2 points");
  }

  for (const JsonField& o : root["objects"].Array()) {
    SceneObject obj;
    obj.id = o["id"].String();
    obj.type = ParseObjectType(o["type"]);
    obj.length = PositiveNumber(o["length"]);
    obj.width = PositiveNumber(o["width"]);
    const auto states = o["states"].Array();
    if (states.empty()) o["states"].Fail("an object needs at least one state");
    std::vector<double> ts;
    for (const JsonField& s : states) {
      ObjectState st;
      st.t = s["t"].Number();
      st.pose = {s["x"].Number(), s["y"].Number(), s["heading"].Number()};
      if (obj.type == ObjectType::kStatic) {
        // NAVSIM reads velocities of agents only; a static object may omit them.
        const auto vx = s.Optional("vx"), vy = s.Optional("vy");
        st.vx = vx ? vx->Number() : 0.0;
        st.vy = vy ? vy->Number() : 0.0;
      } else {
        st.vx = s["vx"].Number();
        st.vy = s["vy"].Number();
      }
      ts.push_back(st.t);
      obj.states.push_back(st);
    }
    RequireIncreasing(states, ts);
    scene.objects.push_back(std::move(obj));
  }

  for (const JsonField& l : root["traffic_lights"].Array()) {
    TrafficLight light;
    const JsonField lane = l["lane"];
    light.lane = lane.String();
    if (!lane_ids.count(light.lane)) lane.Fail("unknown lane '" + light.lane + "'");
    if (!connector_ids.count(light.lane))
      lane.Fail("'" + light.lane + "' is not a lane connector (lights control connectors)");
    const auto states = l["states"].Array();
    std::vector<double> ts;
    for (const JsonField& s : states) {
      light.states.push_back({s["t"].Number(), ParseLightState(s["state"])});
      ts.push_back(light.states.back().t);
    }
    RequireIncreasing(states, ts);
    scene.traffic_lights.push_back(std::move(light));
  }

  scene.candidates = ParseCandidates(root["candidates"], base_dir);
  if (auto h = root.Optional("human")) scene.human = ParseTrajectory(*h);
  if (auto p = root.Optional("pdm_closed")) scene.pdm_closed = ParseTrajectory(*p);
  return scene;
}

}  // namespace

void ValidateCandidates(const CandidateSet& set, const std::string& where) {
  if (set.num_poses <= 0 || set.poses.empty() ||
      set.poses.size() % static_cast<size_t>(set.num_poses) != 0)
    throw InputError(where, "candidates must have shape (N, P, 3) with N, P > 0");
  for (size_t i = 0; i < set.poses.size(); ++i) {
    const Pose2& p = set.poses[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.heading)) {
      throw InputError(where, "candidate " + std::to_string(i / set.num_poses) + ", pose " +
                                  std::to_string(i % set.num_poses) + ": value is not finite");
    }
  }
}

Scene ParseScene(const std::string& text, const std::string& name, const std::string& base_dir) {
  const json doc = ParseJson(text, name);
  return ParseRoot(JsonField(doc, name, ""), base_dir);
}

Scene ReadScene(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "cannot open file: not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "cannot read file");
  const std::filesystem::path p(path);
  return ParseScene(ss.str(), path, p.has_parent_path() ? p.parent_path().string() : ".");
}

namespace {

// JSON text exactly as nlohmann's dump(1) of the scene's DOM prints it
// (keys in its sorted order, one value per line, its shortest round-trip
// numbers), written straight into one string: a rollout writes one scene
// per 4-s drive, and the DOM took most of that time.
class JsonOut {
 public:
  explicit JsonOut(std::string* out) : out_(*out) {}

  void BeginObject() { Open('{'); }
  void BeginArray() { Open('['); }
  void End() {
    const Level level = stack_.back();
    stack_.pop_back();
    if (level.count > 0) {
      out_ += '\n';
      out_.append(stack_.size(), ' ');
    }
    out_ += level.object ? '}' : ']';
  }
  // The next member's key (callers give them in sorted order).
  void Key(const char* key) {
    Separate();
    out_ += '"';
    out_ += key;
    out_ += "\": ";
    key_pending_ = true;
  }
  // A member whose value is a string.
  void Text(const char* key, const std::string& v) {
    Key(key);
    String(v);
  }
  // A member whose value is a number.
  void Field(const char* key, double v) {
    Key(key);
    Number(v);
  }
  void Number(double v) {
    Value();
    if (!std::isfinite(v)) {
      out_ += "null";
      return;
    }
    char buf[64];
    out_.append(buf, nlohmann::detail::to_chars(buf, buf + sizeof buf, v));
  }
  void Integer(long long v) {
    Value();
    out_ += std::to_string(v);
  }
  void Bool(bool v) {
    Value();
    out_ += v ? "true" : "false";
  }
  void Null() {
    Value();
    out_ += "null";
  }
  void String(const std::string& v) {
    Value();
    out_ += json(v).dump();  // nlohmann's escaping
  }
  void Strings(const std::vector<std::string>& items) {
    BeginArray();
    for (const std::string& item : items) String(item);
    End();
  }
  void Point(Vec2 p) {
    BeginArray();
    Number(p.x);
    Number(p.y);
    End();
  }
  void Points(const std::vector<Vec2>& points) {
    BeginArray();
    for (const Vec2& p : points) Point(p);
    End();
  }
  void Pose(const Pose2& p) {
    BeginArray();
    Number(p.x);
    Number(p.y);
    Number(p.heading);
    End();
  }

 private:
  struct Level {
    bool object = false;
    int count = 0;
  };
  // Before an array element or a key: the comma and the line.
  void Separate() {
    if (stack_.empty()) return;
    Level& level = stack_.back();
    out_ += level.count++ > 0 ? ",\n" : "\n";
    out_.append(stack_.size(), ' ');
  }
  void Value() {
    if (key_pending_)
      key_pending_ = false;
    else
      Separate();
  }
  void Open(char bracket) {
    Value();
    out_ += bracket;
    stack_.push_back({bracket == '{', 0});
  }

  std::string& out_;
  std::vector<Level> stack_;
  bool key_pending_ = false;
};

void WriteTrajectory(JsonOut& j, const Trajectory& t) {
  j.BeginObject();
  j.Field("interval", t.interval);
  j.Key("poses");
  j.BeginArray();
  for (const Pose2& p : t.poses) j.Pose(p);
  j.End();
  j.End();
}

void WriteAreas(JsonOut& j, const std::vector<Area>& areas) {
  j.BeginArray();
  for (const Area& a : areas) {
    j.BeginObject();
    j.Text("id", a.id);
    j.Key("polygon");
    j.Points(a.polygon.ring);
    j.End();
  }
  j.End();
}

}  // namespace

std::string SceneToJson(const Scene& s) {
  std::string text;
  text.reserve(4096 + 64 * (s.objects.size() * 41 + s.map.lanes.size() * 24) +
               48 * s.candidates.poses.size());
  JsonOut j(&text);
  j.BeginObject();
  j.Key("candidates");
  j.BeginObject();
  j.Field("interval", s.candidates.interval);
  if (!s.candidates.names.empty()) {
    j.Key("names");
    j.Strings(s.candidates.names);
  }
  j.Key("poses");
  j.BeginArray();
  for (int i = 0; i < s.candidates.size(); ++i) {
    j.BeginArray();
    for (int k = 0; k < s.candidates.num_poses; ++k)
      j.Pose(s.candidates.poses[static_cast<size_t>(i) * s.candidates.num_poses + k]);
    j.End();
  }
  j.End();
  j.End();
  j.Field("dt", kSceneDt);
  const EgoState& e = s.ego;
  j.Key("ego");
  j.BeginObject();
  j.Field("ax", e.ax);
  j.Field("ay", e.ay);
  j.Field("heading", e.pose.heading);
  j.Field("steering_angle", e.steering_angle);
  j.Key("vehicle");
  j.BeginObject();
  j.Field("front_length", e.vehicle.front_length);
  j.Field("rear_length", e.vehicle.rear_length);
  j.Field("wheel_base", e.vehicle.wheel_base);
  j.Field("width", e.vehicle.width);
  j.End();
  j.Field("vx", e.vx);
  j.Field("vy", e.vy);
  j.Field("x", e.pose.x);
  j.Field("y", e.pose.y);
  j.End();
  j.Text("format", kSceneFormat);
  j.Key("history");
  j.BeginArray();
  for (const HistoryState& h : s.history) {
    j.BeginObject();
    j.Field("ax", h.ax);
    j.Field("ay", h.ay);
    j.Field("heading", h.pose.heading);
    j.Field("t", h.t);
    j.Field("vx", h.vx);
    j.Field("vy", h.vy);
    j.Field("x", h.pose.x);
    j.Field("y", h.pose.y);
    j.End();
  }
  j.End();
  j.Key("horizon_steps");
  j.Integer(kHorizonSteps);
  j.Key("human");
  if (s.human) {
    WriteTrajectory(j, *s.human);
  } else {
    j.Null();
  }
  j.Text("kind", s.kind == SceneKind::kOriginal ? "original" : "synthetic");
  j.Key("map");
  j.BeginObject();
  j.Key("carparks");
  WriteAreas(j, s.map.carparks);
  j.Key("crosswalks");
  WriteAreas(j, s.map.crosswalks);
  j.Key("drivable_areas");
  WriteAreas(j, s.map.drivable_areas);
  j.Key("intersections");
  WriteAreas(j, s.map.intersections);
  j.Key("lanes");
  j.BeginArray();
  for (const Lane& l : s.map.lanes) {
    j.BeginObject();
    j.Key("centerline");
    j.Points(l.centerline);
    j.Key("connector");
    j.Bool(l.connector);
    j.Text("id", l.id);
    j.Key("polygon");
    j.Points(l.polygon.ring);
    j.Text("roadblock", l.roadblock);
    j.Key("speed_limit");
    if (l.speed_limit_mps) {
      j.Number(*l.speed_limit_mps);
    } else {
      j.Null();
    }
    j.Key("successors");
    j.Strings(l.successors);
    j.End();
  }
  j.End();
  j.Key("roadblocks");
  j.BeginArray();
  for (const Roadblock& r : s.map.roadblocks) {
    j.BeginObject();
    j.Key("connector");
    j.Bool(r.connector);
    j.Text("id", r.id);
    j.Key("polygon");
    j.Points(r.polygon.ring);
    j.End();
  }
  j.End();
  j.End();
  j.Key("objects");
  j.BeginArray();
  for (const SceneObject& o : s.objects) {
    j.BeginObject();
    j.Text("id", o.id);
    j.Field("length", o.length);
    j.Key("states");
    j.BeginArray();
    for (const ObjectState& st : o.states) {
      j.BeginObject();
      j.Field("heading", st.pose.heading);
      j.Field("t", st.t);
      j.Field("vx", st.vx);
      j.Field("vy", st.vy);
      j.Field("x", st.pose.x);
      j.Field("y", st.pose.y);
      j.End();
    }
    j.End();
    j.Text("type", ObjectTypeName(o.type));
    j.Field("width", o.width);
    j.End();
  }
  j.End();
  j.Key("pdm_closed");
  if (s.pdm_closed) {
    WriteTrajectory(j, *s.pdm_closed);
  } else {
    j.Null();
  }
  j.Key("route");
  j.BeginObject();
  if (!s.route.centerline.empty()) {
    j.Key("centerline");
    j.BeginArray();
    for (const Pose2& p : s.route.centerline) j.Pose(p);
    j.End();
  }
  j.Key("roadblocks");
  j.Strings(s.route.roadblocks);
  j.End();
  j.Text("token", s.token);
  j.Key("traffic_lights");
  j.BeginArray();
  for (const TrafficLight& l : s.traffic_lights) {
    j.BeginObject();
    j.Text("lane", l.lane);
    j.Key("states");
    j.BeginArray();
    for (const auto& st : l.states) {
      j.BeginObject();
      j.Text("state", LightStateName(st.state));
      j.Field("t", st.t);
      j.End();
    }
    j.End();
    j.End();
  }
  j.End();
  j.End();
  return text;
}

void WriteScene(const Scene& scene, const std::string& path, Durability durability) {
  WriteFileAtomic(path, SceneToJson(scene) + "\n", durability);
}

}  // namespace gtrs::core

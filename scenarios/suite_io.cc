#include "scenarios/suite_io.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/json_reader.h"
#include "core/sha256.h"
#include "scenarios/vehicle_classes.h"

namespace gtrs::scenarios {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr int64_t kMaxSeed = 2147483647;  // SUMO's --seed is an int
constexpr int kMaxRepeat = 1000;
constexpr int kMaxFollowups = 1000;

using core::CheckKeys;
using core::JsonIndex;
using core::JsonPath;
using core::JsonTypeName;
using core::Problems;
using core::ReadBoundedInteger;
using core::ReadInteger;
using core::ReadNumber;
using core::ReadString;
using core::ReadStringList;

std::string Num(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

// Simulation times are whole milliseconds, as in SUMO.
double RoundMs(double t) { return std::round(t * 1000.0) / 1000.0; }

bool IsStepMultiple(double t) {
  const double steps = t * 10.0;
  return std::abs(steps - std::round(steps)) < 1e-6;
}

// A simulation time: >= 0 and on the 0.1 s step grid.
std::optional<double> ReadTime(const json& v, const std::string& where, Problems& p) {
  auto t = ReadNumber(v, where, p);
  if (!t) return std::nullopt;
  if (*t < 0.0) {
    p.Add(where, "must be >= 0, got " + Num(*t));
    return std::nullopt;
  }
  if (!IsStepMultiple(*t)) {
    p.Add(where, "must be a multiple of the 0.1 s step, got " + Num(*t));
    return std::nullopt;
  }
  return RoundMs(*t);
}

bool IsNameChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.';
}

bool IsTagChar(char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-'; }

// ---- One scenario entry (or the defaults) as written: every field optional.

struct RepeatSpec {
  int count = 1;
  double t0_step_s = 0.0;
  int64_t seed_step = 0;
};

struct EgoDraft {
  std::optional<std::string> vehicle_id;
  std::optional<std::vector<std::string>> route;
  std::optional<double> depart_s;
  std::optional<int> depart_lane;
  std::optional<double> depart_pos_m;
  std::optional<double> depart_speed_mps;
};

struct Draft {
  std::optional<std::string> name;
  std::optional<std::vector<std::string>> tags;
  std::optional<std::string> net;
  std::optional<std::vector<std::string>> routes;
  std::optional<std::vector<std::string>> additional;
  std::optional<uint64_t> seed;
  EgoDraft ego;
  std::optional<double> t0_s;
  std::optional<int> followups;
  std::optional<double> duration_s;
  std::optional<RepeatSpec> repeat;
  // Fields that were given but are unusable (already reported): later
  // checks neither call them missing nor look further.
  std::set<std::string> invalid;
  std::set<std::string> given;  // every key present, "ego.x" for ego fields
};

std::optional<std::string> ReadName(const json& v, const std::string& where, Problems& p) {
  auto name = ReadString(v, where, p);
  if (!name) return std::nullopt;
  if (name->size() > 100 || !std::all_of(name->begin(), name->end(), IsNameChar)) {
    p.Add(where, "'" + *name + "': use at most 100 of A-Z a-z 0-9 _ - .");
    return std::nullopt;
  }
  return name;
}

std::optional<std::vector<std::string>> ReadTags(const json& v, const std::string& where,
                                                 Problems& p) {
  auto tags = ReadStringList(v, where, p);
  if (!tags) return std::nullopt;
  std::set<std::string> seen;
  bool ok = true;
  for (size_t i = 0; i < tags->size(); ++i) {
    const std::string& tag = (*tags)[i];
    if (!std::all_of(tag.begin(), tag.end(), IsTagChar)) {
      p.Add(JsonIndex(where, i), "'" + tag + "': tags use a-z 0-9 -");
      ok = false;
    } else if (!seen.insert(tag).second) {
      p.Add(JsonIndex(where, i), "duplicate tag '" + tag + "'");
      ok = false;
    }
  }
  if (!ok) return std::nullopt;
  return tags;
}

EgoDraft ParseEgo(const json& v, const std::string& where, Problems& p) {
  EgoDraft ego;
  if (!v.is_object()) {
    p.Add(where, "expected an object, got " + JsonTypeName(v));
    return ego;
  }
  CheckKeys(v, where,
            {"vehicle_id", "route", "depart_s", "depart_lane", "depart_pos_m", "depart_speed_mps"},
            p);
  if (v.contains("vehicle_id")) {
    const std::string w = JsonPath(where, "vehicle_id");
    auto id = ReadString(v["vehicle_id"], w, p);
    if (id && std::any_of(id->begin(), id->end(), [](char c) {
          return std::isspace(static_cast<unsigned char>(c)) || c == ',';
        })) {
      p.Add(w, "'" + *id + "': no spaces or commas in a SUMO id");
      id.reset();
    }
    ego.vehicle_id = id;
  }
  if (v.contains("route")) ego.route = ReadStringList(v["route"], JsonPath(where, "route"), p);
  if (v.contains("depart_s"))
    ego.depart_s = ReadTime(v["depart_s"], JsonPath(where, "depart_s"), p);
  if (v.contains("depart_lane")) {
    auto lane = ReadBoundedInteger(v["depart_lane"], JsonPath(where, "depart_lane"), 0, 99, p);
    if (lane) ego.depart_lane = static_cast<int>(*lane);
  }
  for (auto [key, out] : {std::pair{"depart_pos_m", &ego.depart_pos_m},
                          std::pair{"depart_speed_mps", &ego.depart_speed_mps}}) {
    if (!v.contains(key)) continue;
    const std::string w = JsonPath(where, key);
    auto x = ReadNumber(v[key], w, p);
    if (x && *x < 0.0) {
      p.Add(w, "must be >= 0, got " + Num(*x));
      x.reset();
    }
    *out = x;
  }
  return ego;
}

std::optional<RepeatSpec> ParseRepeat(const json& v, const std::string& where, Problems& p) {
  if (!v.is_object()) {
    p.Add(where, "expected an object, got " + JsonTypeName(v));
    return std::nullopt;
  }
  CheckKeys(v, where, {"count", "t0_step_s", "seed_step"}, p);
  RepeatSpec r;
  bool ok = true;
  if (!v.contains("count")) {
    p.Add(JsonPath(where, "count"), "missing field");
    ok = false;
  } else if (auto n = ReadBoundedInteger(v["count"], JsonPath(where, "count"), 1, kMaxRepeat, p)) {
    r.count = static_cast<int>(*n);
  } else {
    ok = false;
  }
  if (v.contains("t0_step_s")) {
    if (auto t = ReadTime(v["t0_step_s"], JsonPath(where, "t0_step_s"), p)) {
      r.t0_step_s = *t;
    } else {
      ok = false;
    }
  }
  if (v.contains("seed_step")) {
    if (auto s = ReadBoundedInteger(v["seed_step"], JsonPath(where, "seed_step"), 0, kMaxSeed, p)) {
      r.seed_step = *s;
    } else {
      ok = false;
    }
  }
  if (ok && r.count > 1 && r.t0_step_s == 0.0 && r.seed_step == 0) {
    p.Add(where, "every copy would be the same scenario: set t0_step_s or seed_step");
    ok = false;
  }
  if (!ok) return std::nullopt;
  return r;
}

// Reads a scenario entry, or the suite defaults (no name, no repeat).
Draft ParseDraft(const json& v, const std::string& where, bool is_defaults, Problems& p) {
  Draft d;
  if (!v.is_object()) {
    p.Add(where, "expected an object, got " + JsonTypeName(v));
    return d;
  }
  std::set<std::string> keys = {"tags", "net",  "routes",    "additional", "seed",
                                "ego",  "t0_s", "followups", "duration_s"};
  if (!is_defaults) keys.insert({"name", "description", "repeat"});
  CheckKeys(v, where, keys, p);

  if (!is_defaults) {
    if (v.contains("name")) {
      d.name = ReadName(v["name"], JsonPath(where, "name"), p);
    } else {
      p.Add(JsonPath(where, "name"), "missing field");
    }
    if (v.contains("description") && !v["description"].is_string()) {
      p.Add(JsonPath(where, "description"),
            "expected a string, got " + JsonTypeName(v["description"]));
    }
    if (v.contains("repeat")) d.repeat = ParseRepeat(v["repeat"], JsonPath(where, "repeat"), p);
  }
  if (v.contains("tags")) d.tags = ReadTags(v["tags"], JsonPath(where, "tags"), p);
  if (v.contains("net")) d.net = ReadString(v["net"], JsonPath(where, "net"), p);
  if (v.contains("routes")) d.routes = ReadStringList(v["routes"], JsonPath(where, "routes"), p);
  if (v.contains("additional")) {
    d.additional = ReadStringList(v["additional"], JsonPath(where, "additional"), p);
  }
  if (v.contains("seed")) {
    if (auto s = ReadBoundedInteger(v["seed"], JsonPath(where, "seed"), 0, kMaxSeed, p))
      d.seed = *s;
  }
  if (v.contains("ego")) d.ego = ParseEgo(v["ego"], JsonPath(where, "ego"), p);
  if (v.contains("t0_s")) d.t0_s = ReadTime(v["t0_s"], JsonPath(where, "t0_s"), p);
  if (v.contains("followups")) {
    auto n = ReadBoundedInteger(v["followups"], JsonPath(where, "followups"), 0, kMaxFollowups, p);
    if (n) d.followups = static_cast<int>(*n);
  }
  if (v.contains("duration_s")) {
    const std::string w = JsonPath(where, "duration_s");
    auto t = ReadNumber(v["duration_s"], w, p);
    if (t && *t <= 0.0) {
      p.Add(w, "must be > 0, got " + Num(*t));
      t.reset();
    } else if (t && !IsStepMultiple(*t)) {
      p.Add(w, "must be a multiple of the 0.1 s step, got " + Num(*t));
      t.reset();
    }
    if (t) d.duration_s = RoundMs(*t);
  }
  const std::pair<const char*, bool> parsed[] = {{"name", d.name.has_value()},
                                                 {"tags", d.tags.has_value()},
                                                 {"net", d.net.has_value()},
                                                 {"routes", d.routes.has_value()},
                                                 {"additional", d.additional.has_value()},
                                                 {"seed", d.seed.has_value()},
                                                 {"t0_s", d.t0_s.has_value()},
                                                 {"followups", d.followups.has_value()},
                                                 {"duration_s", d.duration_s.has_value()},
                                                 {"repeat", d.repeat.has_value()}};
  for (const auto& [key, ok] : parsed) {
    if (v.contains(key)) d.given.insert(key);
    if (v.contains(key) && !ok) d.invalid.insert(key);
  }
  if (v.contains("ego")) {
    const json& ego = v["ego"];
    if (!ego.is_object()) {
      d.invalid.insert({"ego.vehicle_id", "ego.route"});
      d.given.insert({"ego.vehicle_id", "ego.route"});
    } else {
      for (auto it = ego.begin(); it != ego.end(); ++it) d.given.insert("ego." + it.key());
      if (ego.contains("vehicle_id") && !d.ego.vehicle_id) d.invalid.insert("ego.vehicle_id");
      if (ego.contains("route") && !d.ego.route) d.invalid.insert("ego.route");
    }
  }
  return d;
}

// Whether `key` was given, in the entry or the defaults, but is unusable.
bool Invalid(const Draft& d, const Draft& defaults, const std::string& key) {
  return d.invalid.count(key) > 0 || (!d.given.count(key) && defaults.invalid.count(key) > 0);
}

template <typename T>
std::optional<T> Pick(const std::optional<T>& own, const std::optional<T>& fallback) {
  return own ? own : fallback;
}

// ---- SUMO files: network edges and demand ids, read once per file.

struct LaneInfo {
  double length_m = 0.0;
  bool allows_passenger = true;
};

struct NetInfo {
  std::string error;                                             // empty when read
  std::unordered_map<std::string, std::vector<LaneInfo>> edges;  // normal edges only
};

struct DemandVehicle {
  std::string element;  // "vehicle" or "trip"
  std::string depart;
  std::string type;
};

struct DemandInfo {
  std::string error;
  std::unordered_map<std::string, DemandVehicle> vehicles;                  // <vehicle> and <trip>
  std::unordered_set<std::string> flows;                                    // <flow> ids
  std::unordered_map<std::string, std::string> type_class;                  // <vType> id -> vClass
  std::unordered_map<std::string, std::vector<std::string>> distributions;  // -> member types
};

std::vector<std::string> SplitSpaces(const char* text) {
  std::vector<std::string> out;
  if (!text) return out;
  std::istringstream in(text);
  for (std::string token; in >> token;) out.push_back(token);
  return out;
}

// Loads `path` into `doc`; the error for the file when it is not XML.
std::string LoadXml(const std::string& path, tinyxml2::XMLDocument& doc) {
  if (doc.LoadFile(path.c_str()) == tinyxml2::XML_SUCCESS) return "";
  return std::string("not readable XML: ") + doc.ErrorStr();
}

NetInfo ReadNet(const std::string& path) {
  NetInfo info;
  tinyxml2::XMLDocument doc;
  if (info.error = LoadXml(path, doc); !info.error.empty()) return info;
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "net") {
    info.error = std::string("not a SUMO network (root element <") + (root ? root->Name() : "") +
                 ">, expected <net>)";
    return info;
  }
  for (const auto* edge = root->FirstChildElement("edge"); edge;
       edge = edge->NextSiblingElement("edge")) {
    const char* function = edge->Attribute("function");
    if (function && std::string(function) != "normal" && std::string(function) != "connector") {
      continue;  // internal, crossing and walking-area edges
    }
    const char* id = edge->Attribute("id");
    if (!id) continue;
    std::vector<std::pair<int, LaneInfo>> lanes;
    for (const auto* lane = edge->FirstChildElement("lane"); lane;
         lane = lane->NextSiblingElement("lane")) {
      LaneInfo li;
      li.length_m = lane->DoubleAttribute("length", 0.0);
      li.allows_passenger =
          PassengerCarMayUse(AllowedClasses(lane->Attribute("allow"), lane->Attribute("disallow")));
      lanes.emplace_back(lane->IntAttribute("index", static_cast<int>(lanes.size())), li);
    }
    std::sort(lanes.begin(), lanes.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<LaneInfo>& out = info.edges[id];
    for (const auto& [index, li] : lanes) out.push_back(li);
  }
  if (info.edges.empty()) info.error = "no edges in the network";
  return info;
}

void ReadTypeElement(const tinyxml2::XMLElement& vtype, DemandInfo& info) {
  if (const char* id = vtype.Attribute("id")) {
    const char* vclass = vtype.Attribute("vClass");
    info.type_class[id] = vclass ? vclass : "passenger";
  }
}

DemandInfo ReadDemand(const std::string& path) {
  DemandInfo info;
  tinyxml2::XMLDocument doc;
  if (info.error = LoadXml(path, doc); !info.error.empty()) return info;
  // SUMO does not look at the root's name (<routes>, <additional>, <add> all
  // occur); only a network given as demand is caught here.
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string(root->Name()) == "net") {
    info.error = "a network, not a route or additional file";
    return info;
  }
  for (const auto* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string name = e->Name();
    const char* id = e->Attribute("id");
    if (name == "vehicle" || name == "trip") {
      if (!id) continue;
      DemandVehicle v;
      v.element = name;
      v.depart = e->Attribute("depart") ? e->Attribute("depart") : "";
      v.type = e->Attribute("type") ? e->Attribute("type") : "";
      info.vehicles.emplace(id, v);
    } else if (name == "flow") {
      if (id) info.flows.insert(id);
    } else if (name == "vType") {
      ReadTypeElement(*e, info);
    } else if (name == "vTypeDistribution" && id) {
      std::vector<std::string>& members = info.distributions[id];
      for (const std::string& t : SplitSpaces(e->Attribute("vTypes"))) members.push_back(t);
      for (const auto* t = e->FirstChildElement("vType"); t; t = t->NextSiblingElement("vType")) {
        ReadTypeElement(*t, info);
        if (const char* tid = t->Attribute("id")) members.push_back(tid);
      }
    }
  }
  return info;
}

// Reads each file once per LoadSuite.
class FileCache {
 public:
  const NetInfo& Net(const std::string& path) {
    auto it = nets_.find(path);
    if (it == nets_.end()) it = nets_.emplace(path, ReadNet(path)).first;
    return it->second;
  }
  const DemandInfo& Demand(const std::string& path) {
    auto it = demand_.find(path);
    if (it == demand_.end()) it = demand_.emplace(path, ReadDemand(path)).first;
    return it->second;
  }

 private:
  std::map<std::string, NetInfo> nets_;
  std::map<std::string, DemandInfo> demand_;
};

std::string FileName(const std::string& path) { return fs::path(path).filename().string(); }

// Absolute, normalised; relative paths are taken from the suite's folder.
std::string Resolve(const fs::path& base_dir, const std::string& path) {
  fs::path p(path);
  if (p.is_relative()) p = base_dir / p;
  return p.lexically_normal().string();
}

// Checks that the file exists; records a problem otherwise.
bool CheckFile(const std::string& given, const std::string& resolved, const std::string& where,
               Problems& p) {
  std::error_code ec;
  if (!fs::is_regular_file(resolved, ec)) {
    p.AddForFile(resolved, where, "file not found: '" + given + "' (" + resolved + ")");
    return false;
  }
  return true;
}

// The vehicle classes a type id stands for (several for a distribution);
// empty when no file defines it.
std::set<std::string> TypeClasses(const std::string& type,
                                  const std::vector<const DemandInfo*>& files) {
  std::set<std::string> classes;
  if (type.empty() || type == "DEFAULT_VEHTYPE") return {"passenger"};
  for (const DemandInfo* f : files) {
    if (auto it = f->type_class.find(type); it != f->type_class.end()) classes.insert(it->second);
    if (auto it = f->distributions.find(type); it != f->distributions.end()) {
      for (const std::string& member : it->second) {
        for (const DemandInfo* g : files) {
          if (auto m = g->type_class.find(member); m != g->type_class.end()) {
            classes.insert(m->second);
          }
        }
      }
    }
  }
  return classes;
}

// A flow's vehicles are named "<flow id>.<n>".
bool IsFlowVehicle(const std::string& id, const DemandInfo& f) {
  const size_t dot = id.rfind('.');
  if (dot == std::string::npos || dot + 1 == id.size()) return false;
  if (!std::all_of(id.begin() + dot + 1, id.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return false;
  }
  return f.flows.count(id.substr(0, dot)) > 0;
}

// ---- Digest.

using core::Sha256;

std::optional<std::string> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return std::nullopt;
  return bytes;
}

// One entry of the suite, merged with the defaults and checked, before
// `repeat` expands it.
struct Entry {
  Scenario scenario;
  std::string where;  // "scenarios[3](name)"
  RepeatSpec repeat;
};

std::string ZeroPadded(int i, int width) {
  std::string s = std::to_string(i);
  return std::string(s.size() < static_cast<size_t>(width) ? width - s.size() : 0, '0') + s;
}

// Merges `d` over `defaults`, resolves and checks files, the ego and times.
Entry BuildEntry(const Draft& d, const Draft& defaults, const std::string& where,
                 const fs::path& base_dir, FileCache& cache, Problems& p) {
  Entry entry;
  entry.where = where;
  Scenario& s = entry.scenario;
  s.name = d.name.value_or("");
  s.tags = Pick(d.tags, defaults.tags).value_or(std::vector<std::string>{});
  if (auto seed = Pick(d.seed, defaults.seed)) s.seed = *seed;
  if (auto f = Pick(d.followups, defaults.followups)) s.followups = *f;
  if (auto t = Pick(d.duration_s, defaults.duration_s)) s.duration_s = *t;
  if (d.repeat) entry.repeat = *d.repeat;

  // Files.
  auto net = Pick(d.net, defaults.net);
  const NetInfo* net_info = nullptr;
  if (!net) {
    if (!Invalid(d, defaults, "net")) p.Add(JsonPath(where, "net"), "missing field");
  } else {
    s.net_file = Resolve(base_dir, *net);
    if (CheckFile(*net, s.net_file, JsonPath(where, "net"), p)) {
      net_info = &cache.Net(s.net_file);
      if (!net_info->error.empty()) {
        p.AddForFile(s.net_file, JsonPath(where, "net"),
                     FileName(s.net_file) + ": " + net_info->error);
        net_info = nullptr;
      }
    }
  }
  std::vector<const DemandInfo*> demand;  // route files, then additional files
  std::vector<std::string> demand_names;
  auto add_files = [&](const std::optional<std::vector<std::string>>& list, const char* field,
                       std::vector<std::string>& out) {
    if (!list) return;
    for (size_t i = 0; i < list->size(); ++i) {
      const std::string w = JsonIndex(JsonPath(where, field), i);
      const std::string resolved = Resolve(base_dir, (*list)[i]);
      out.push_back(resolved);
      if (!CheckFile((*list)[i], resolved, w, p)) continue;
      const DemandInfo& info = cache.Demand(resolved);
      if (!info.error.empty()) {
        p.AddForFile(resolved, w, FileName(resolved) + ": " + info.error);
        continue;
      }
      demand.push_back(&info);
      demand_names.push_back(FileName(resolved));
    }
  };
  add_files(Pick(d.routes, defaults.routes), "routes", s.route_files);
  add_files(Pick(d.additional, defaults.additional), "additional", s.additional_files);

  // Ego.
  const EgoDraft& e = d.ego;
  const EgoDraft& de = defaults.ego;
  s.ego.vehicle_id = Pick(e.vehicle_id, de.vehicle_id).value_or("ego");
  s.ego.route = Pick(e.route, de.route).value_or(std::vector<std::string>{});
  const std::string ego_where = JsonPath(where, "ego");
  const bool ego_usable =
      !Invalid(d, defaults, "ego.route") && !Invalid(d, defaults, "ego.vehicle_id");
  if (!ego_usable) {
    // Already reported.
  } else if (!s.ego.route.empty()) {
    // Inserted by the harness.
    s.ego.depart_s = Pick(e.depart_s, de.depart_s).value_or(0.0);
    s.ego.depart_lane = Pick(e.depart_lane, de.depart_lane).value_or(0);
    s.ego.depart_pos_m = Pick(e.depart_pos_m, de.depart_pos_m).value_or(0.0);
    s.ego.depart_speed_mps = Pick(e.depart_speed_mps, de.depart_speed_mps).value_or(0.0);
    if (net_info) {
      for (size_t i = 0; i < s.ego.route.size(); ++i) {
        if (!net_info->edges.count(s.ego.route[i])) {
          p.Add(JsonIndex(JsonPath(ego_where, "route"), i),
                "unknown edge '" + s.ego.route[i] + "' in " + FileName(s.net_file));
        }
      }
      auto first = net_info->edges.find(s.ego.route.front());
      if (first != net_info->edges.end()) {
        const std::vector<LaneInfo>& lanes = first->second;
        const int lane = s.ego.depart_lane;
        if (lane >= static_cast<int>(lanes.size())) {
          p.Add(JsonPath(ego_where, "depart_lane"), std::to_string(lane) + " but edge '" +
                                                        first->first + "' has " +
                                                        std::to_string(lanes.size()) + " lane(s)");
        } else if (!lanes[lane].allows_passenger) {
          p.Add(JsonPath(ego_where, "depart_lane"), "lane " + first->first + "_" +
                                                        std::to_string(lane) +
                                                        " does not allow passenger cars");
        } else if (s.ego.depart_pos_m > lanes[lane].length_m) {
          p.Add(JsonPath(ego_where, "depart_pos_m"),
                Num(s.ego.depart_pos_m) + " m is beyond the end of lane " + first->first + "_" +
                    std::to_string(lane) + " (" + Num(lanes[lane].length_m) + " m)");
        }
      }
    }
    for (size_t f = 0; f < demand.size(); ++f) {
      if (demand[f]->vehicles.count(s.ego.vehicle_id) ||
          IsFlowVehicle(s.ego.vehicle_id, *demand[f])) {
        p.Add(JsonPath(ego_where, "vehicle_id"),
              "'" + s.ego.vehicle_id + "' is already a vehicle in " + demand_names[f] +
                  "; an inserted ego needs an id of its own");
      }
    }
  } else {
    // Taken from the demand: only vehicle_id (and optionally its depart_s).
    const std::pair<const char*, bool> inserted_only[] = {
        {"depart_lane", e.depart_lane.has_value()},
        {"depart_pos_m", e.depart_pos_m.has_value()},
        {"depart_speed_mps", e.depart_speed_mps.has_value()}};
    for (const auto& [field, given] : inserted_only) {
      if (given) {
        p.Add(JsonPath(ego_where, field),
              "only for an inserted ego (with ego.route); a demand vehicle departs as its "
              "route file says");
      }
    }
    if (d.repeat && d.repeat->count > 1) {
      p.Add(JsonPath(where, "repeat"),
            "not for an ego taken from the demand (give each its own entry)");
    }
    const DemandVehicle* found = nullptr;
    std::string found_in;
    for (size_t f = 0; f < demand.size() && !found; ++f) {
      auto it = demand[f]->vehicles.find(s.ego.vehicle_id);
      if (it != demand[f]->vehicles.end()) {
        found = &it->second;
        found_in = demand_names[f];
      }
    }
    const bool files_ok = demand.size() == s.route_files.size() + s.additional_files.size();
    if (!found && files_ok) {
      p.Add(JsonPath(ego_where, "vehicle_id"),
            "no <vehicle> or <trip> '" + s.ego.vehicle_id +
                "' in the route or additional files (vehicles of a <flow> are not looked up); "
                "give ego.route to insert an ego");
    } else if (found) {
      char* end = nullptr;
      const double depart = std::strtod(found->depart.c_str(), &end);
      if (found->depart.empty() || *end != '\0' || !(depart >= 0.0)) {
        p.Add(JsonPath(ego_where, "vehicle_id"), "'" + s.ego.vehicle_id + "' in " + found_in +
                                                     " has depart '" + found->depart +
                                                     "', not a time in seconds");
      } else {
        s.ego.depart_s = RoundMs(depart);
        if (e.depart_s && std::abs(*e.depart_s - s.ego.depart_s) > 1e-6) {
          p.Add(JsonPath(ego_where, "depart_s"), Num(*e.depart_s) + " but '" + s.ego.vehicle_id +
                                                     "' departs at " + Num(s.ego.depart_s) +
                                                     " in " + found_in);
        }
      }
      const std::set<std::string> classes = TypeClasses(found->type, demand);
      if (classes.empty()) {
        p.Add(JsonPath(ego_where, "vehicle_id"),
              "'" + s.ego.vehicle_id + "' has type '" + found->type +
                  "', defined in none of the route or additional files");
      } else if (classes != std::set<std::string>{"passenger"}) {
        std::string list;
        for (const std::string& c : classes) list += (list.empty() ? "" : ", ") + c;
        p.Add(JsonPath(ego_where, "vehicle_id"), "'" + s.ego.vehicle_id + "' (type '" +
                                                     found->type + "', vClass " + list +
                                                     ") is not a passenger car");
      }
    }
  }

  // Times.
  auto t0 = Pick(d.t0_s, defaults.t0_s);
  if (!t0) {
    if (!Invalid(d, defaults, "t0_s")) p.Add(JsonPath(where, "t0_s"), "missing field");
  } else {
    s.t0_s = *t0;
    if (s.t0_s < s.ego.depart_s + kMinHistoryS - 1e-9) {
      p.Add(JsonPath(where, "t0_s"), Num(s.t0_s) + " is before ego depart_s " +
                                         Num(s.ego.depart_s) + " + " + Num(kMinHistoryS) +
                                         " s of history");
    }
  }
  return entry;
}

}  // namespace

Suite LoadSuite(const std::string& path) {
  const auto bytes = ReadBytes(path);
  if (!bytes) throw core::InputError(path, "cannot read the suite file");
  json root;
  try {
    root = core::ParseJson(*bytes, path);
  } catch (const core::InputError& e) {
    throw core::InputError(path, "1 problem:\n  not valid JSON: " + e.problem());
  }
  Problems p;
  Suite suite;
  suite.file = path;
  if (!root.is_object()) {
    p.Add("", "expected a JSON object at the top, got " + JsonTypeName(root));
    throw core::InputError(path, p.Report());
  }
  CheckKeys(root, "",
            {"format", "name", "version", "description", "defaults", "views", "scenarios"}, p);
  if (!root.contains("format")) {
    p.Add("format", std::string("missing field (expected \"") + kSuiteFormat + "\")");
  } else if (!root["format"].is_string() || root["format"].get<std::string>() != kSuiteFormat) {
    p.Add("format",
          "unknown format " + root["format"].dump() + ", expected \"" + kSuiteFormat + "\"");
  }
  if (!root.contains("name")) {
    p.Add("name", "missing field");
  } else if (auto name = ReadName(root["name"], "name", p)) {
    suite.name = *name;
  }
  if (root.contains("version")) {
    if (auto v = ReadBoundedInteger(root["version"], "version", 1, 1000000, p)) {
      suite.version = static_cast<int>(*v);
    }
  }
  if (root.contains("description") && !root["description"].is_string()) {
    p.Add("description", "expected a string, got " + JsonTypeName(root["description"]));
  }
  // "views": {"degrade_stage1": SPEC, "degrade_stage2": SPEC}; the specs
  // themselves are checked by the renderer's parser when a run uses them.
  if (root.contains("views")) {
    const json& v = root["views"];
    if (!v.is_object()) {
      p.Add("views", "expected an object, got " + JsonTypeName(v));
    } else {
      CheckKeys(v, "views", {"degrade_stage1", "degrade_stage2"}, p);
      for (const auto& [key, field] : {std::pair{"degrade_stage1", &suite.degrade_stage1},
                                       std::pair{"degrade_stage2", &suite.degrade_stage2}}) {
        if (!v.contains(key)) continue;
        if (v[key].is_string())
          *field = v[key].get<std::string>();
        else
          p.Add(JsonPath("views", key),
                "expected a degradation spec string, got " + JsonTypeName(v[key]));
      }
    }
  }
  Draft defaults;
  if (root.contains("defaults")) defaults = ParseDraft(root["defaults"], "defaults", true, p);

  const fs::path base_dir = fs::absolute(fs::path(path)).lexically_normal().parent_path();
  FileCache cache;
  std::vector<Entry> entries;
  if (!root.contains("scenarios")) {
    p.Add("scenarios", "missing field");
  } else if (!root["scenarios"].is_array()) {
    p.Add("scenarios", "expected an array, got " + JsonTypeName(root["scenarios"]));
  } else if (root["scenarios"].empty()) {
    p.Add("scenarios", "no scenarios");
  } else {
    const json& list = root["scenarios"];
    for (size_t i = 0; i < list.size(); ++i) {
      std::string where = JsonIndex("scenarios", i);
      if (list[i].is_object() && list[i].contains("name") && list[i]["name"].is_string()) {
        where += "(" + list[i]["name"].get<std::string>() + ")";
      }
      const Draft draft = ParseDraft(list[i], where, false, p);
      entries.push_back(BuildEntry(draft, defaults, where, base_dir, cache, p));
    }
  }

  // Expand `repeat`; names must be unique afterwards.
  std::map<std::string, std::string> first_use;  // name -> where
  for (const Entry& entry : entries) {
    const RepeatSpec& r = entry.repeat;
    const int width = std::max<int>(2, static_cast<int>(std::to_string(r.count - 1).size()));
    for (int k = 0; k < r.count; ++k) {
      Scenario s = entry.scenario;
      if (r.count > 1) {
        s.name.push_back('-');
        s.name.append(ZeroPadded(k, width));
        s.ego.depart_s = RoundMs(s.ego.depart_s + k * r.t0_step_s);
        s.t0_s = RoundMs(s.t0_s + k * r.t0_step_s);
        s.seed += static_cast<uint64_t>(k) * static_cast<uint64_t>(r.seed_step);
        if (s.seed > static_cast<uint64_t>(kMaxSeed)) {
          p.Add(JsonPath(entry.where, "repeat.seed_step"),
                "copy " + std::to_string(k) + " gets seed " + std::to_string(s.seed) + " > " +
                    std::to_string(kMaxSeed));
        }
      }
      if (!s.name.empty()) {
        auto [it, fresh] = first_use.emplace(s.name, entry.where);
        if (!fresh) {
          p.Add(JsonPath(entry.where, "name"),
                "scenario name '" + s.name + "' is already used by " + it->second);
        }
      }
      suite.scenarios.push_back(std::move(s));
    }
  }
  if (!p.empty()) throw core::InputError(path, p.Report());

  // Digest: the suite file, then each file it names once, in the order of
  // first mention; each file as "<byte count>\n<bytes>".
  Sha256 sha;
  auto add = [&](const std::string& file_bytes) {
    sha.Update(std::to_string(file_bytes.size()) + "\n");
    sha.Update(file_bytes);
  };
  add(*bytes);
  std::set<std::string> hashed;
  for (const Scenario& s : suite.scenarios) {
    std::vector<std::string> files = {s.net_file};
    files.insert(files.end(), s.route_files.begin(), s.route_files.end());
    files.insert(files.end(), s.additional_files.begin(), s.additional_files.end());
    for (const std::string& f : files) {
      if (!hashed.insert(f).second) continue;
      const auto content = ReadBytes(f);
      if (!content) throw core::InputError(path, "1 problem:\n  cannot read " + f);
      add(*content);
    }
  }
  suite.hash = sha.HexDigest();
  return suite;
}

std::string SuiteToJson(const Suite& suite) {
  json out;
  out["format"] = kSuiteFormat;
  out["name"] = suite.name;
  out["version"] = suite.version;
  json list = json::array();
  for (const Scenario& s : suite.scenarios) {
    json ego;
    ego["vehicle_id"] = s.ego.vehicle_id;
    ego["route"] = s.ego.route;
    ego["depart_s"] = s.ego.depart_s;
    if (!s.ego.route.empty()) {
      ego["depart_lane"] = s.ego.depart_lane;
      ego["depart_pos_m"] = s.ego.depart_pos_m;
      ego["depart_speed_mps"] = s.ego.depart_speed_mps;
    }
    json j;
    j["name"] = s.name;
    j["tags"] = s.tags;
    j["net"] = s.net_file;
    j["routes"] = s.route_files;
    j["additional"] = s.additional_files;
    j["seed"] = s.seed;
    j["ego"] = ego;
    j["t0_s"] = s.t0_s;
    j["followups"] = s.followups;
    j["duration_s"] = s.duration_s;
    list.push_back(j);
  }
  out["scenarios"] = list;
  return out.dump(2) + "\n";
}

}  // namespace gtrs::scenarios

#include "sim/sumo/state_cache.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/files.h"
#include "core/sha256.h"
#include "sim/sumo/state_file.h"

#ifndef GTRS_SUMO_BACKEND_REVISION
#define GTRS_SUMO_BACKEND_REVISION "unknown"
#endif

namespace gtrs::sim::internal {

namespace {

constexpr const char* kTrailerStart = "<!-- gtrs-handover-state/1\n";

}  // namespace

std::string InputsDigest(const scenarios::Scenario& s) {
  core::Sha256 sha;
  // Every field with its length, so that no two scenarios run together.
  const auto field = [&sha](const std::string& text) {
    sha.Update(std::to_string(text.size()) + ":");
    sha.Update(text);
  };
  const auto file = [&](const std::string& path) {
    field(std::filesystem::path(path).filename().string());
    field(core::Sha256Hex(core::ReadFileBytes(path)));
  };
  field(s.name);
  field(std::to_string(s.seed));
  field(Exact(s.t0_s));
  file(s.net_file);
  field("routes " + std::to_string(s.route_files.size()));
  for (const std::string& f : s.route_files) file(f);
  field("additional " + std::to_string(s.additional_files.size()));
  for (const std::string& f : s.additional_files) file(f);
  const scenarios::EgoSpec& e = s.ego;
  field(e.vehicle_id);
  field("route " + std::to_string(e.route.size()));
  for (const std::string& edge : e.route) field(edge);
  field(Exact(e.depart_s));
  field(std::to_string(e.depart_lane));
  field(Exact(e.depart_pos_m));
  field(Exact(e.depart_speed_mps));
  return sha.HexDigest();
}

const char* BackendRevision() { return GTRS_SUMO_BACKEND_REVISION; }

std::string CacheEntryPath(const std::string& dir, const std::string& scenario_name) {
  // Names are the suites' (letters, digits, '-', '_', '.'); anything else
  // becomes '_' (a clash only makes the entries stale for each other: the
  // key holds the name).
  std::string file;
  for (const char c : scenario_name) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       c == '-' || c == '_' || c == '.';
    file += plain ? c : '_';
  }
  if (file.empty() || file.front() == '.') file = "_" + file;
  return (std::filesystem::path(dir) / (file + ".state.xml")).string();
}

std::string FormatCacheEntry(const std::string& state_xml, const HandoverKey& key) {
  std::string out = state_xml;
  if (!out.empty() && out.back() != '\n') out += '\n';
  const std::string body_digest = core::Sha256Hex(out);
  out += kTrailerStart;
  out += "inputs " + key.inputs + "\n";
  out += "sumo " + key.sumo + "\n";
  out += "backend " + key.backend + "\n";
  out += "sha256 " + body_digest + "\n";
  out += "-->\n";
  return out;
}

CachedStateCheck CheckCacheEntry(const std::string& path, const HandoverKey& key,
                                 std::string* state_xml) {
  using State = CachedStateCheck::State;
  CachedStateCheck check;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return check;  // kMissing
  const auto damaged = [&check](const std::string& why) {
    check.state = State::kDamaged;
    check.reason = why;
    return check;
  };
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) return damaged("cannot be read");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) return damaged("cannot be read");
    text = ss.str();
  }
  const size_t start = text.rfind(kTrailerStart);
  if (start == std::string::npos) return damaged("has no gtrs-handover-state trailer");
  std::istringstream trailer(text.substr(start + std::char_traits<char>::length(kTrailerStart)));
  std::string line;
  std::string inputs, sumo, backend, digest;
  bool closed = false;
  while (std::getline(trailer, line)) {
    if (line == "-->") {
      closed = true;
      break;
    }
    const size_t space = line.find(' ');
    const std::string name = line.substr(0, space);
    const std::string value = space == std::string::npos ? "" : line.substr(space + 1);
    if (name == "inputs") inputs = value;
    if (name == "sumo") sumo = value;
    if (name == "backend") backend = value;
    if (name == "sha256") digest = value;
  }
  if (!closed || digest.empty()) return damaged("its trailer is cut short");
  std::string rest;
  if (std::getline(trailer, rest) && !rest.empty()) return damaged("has text after its trailer");
  text.resize(start);
  if (core::Sha256Hex(text) != digest)
    return damaged("its state does not match its SHA-256 (truncated or altered)");
  const auto stale = [&check](const std::string& why) {
    check.state = State::kStale;
    check.reason = why;
    return check;
  };
  if (sumo != key.sumo) return stale("made by " + sumo + ", this is " + key.sumo);
  if (backend != key.backend)
    return stale("made by another revision of the SUMO backend (" + backend.substr(0, 12) + ")");
  if (inputs != key.inputs)
    return stale("the scenario or its network, demand or additional files changed");
  check.state = State::kValid;
  *state_xml = std::move(text);
  return check;
}

}  // namespace gtrs::sim::internal

#include "sim/sumo/state_file.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <tuple>
#include <vector>

namespace gtrs::sim::internal {

namespace {

struct Count {
  std::string name;
  size_t begin = 0, end = 0;  // the attribute value in the text
};

// The counts of the <rngState> element and its <rngLane> children.
std::vector<Count> FindCounts(const std::string& text) {
  std::vector<Count> out;
  size_t pos = text.find("<rngState");
  while (pos != std::string::npos) {
    const size_t lt = text.find('<', pos);
    if (lt == std::string::npos) break;
    const size_t gt = text.find('>', lt);
    if (gt == std::string::npos) break;
    const std::string_view tag(text.data() + lt + 1, gt - lt - 1);
    const size_t name_end = std::min(tag.find_first_of(" \t\r\n/"), tag.size());
    const std::string_view element = tag.substr(0, name_end);
    if (element != "rngState" && element != "rngLane") break;  // past the block
    // name="value" pairs of this tag.
    std::vector<std::tuple<std::string, size_t, size_t>> attrs;
    size_t a = lt + 1 + name_end;
    while (true) {
      const size_t eq = text.find('=', a);
      if (eq == std::string::npos || eq > gt) break;
      size_t n0 = eq;
      while (n0 > a && std::isspace(static_cast<unsigned char>(text[n0 - 1]))) --n0;
      size_t n1 = n0;
      while (n1 > a && !std::isspace(static_cast<unsigned char>(text[n1 - 1]))) --n1;
      const size_t q0 = text.find('"', eq);
      const size_t q1 = q0 == std::string::npos ? q0 : text.find('"', q0 + 1);
      if (q1 == std::string::npos || q1 > gt) break;
      attrs.emplace_back(text.substr(n1, n0 - n1), q0 + 1, q1);
      a = q1 + 1;
    }
    if (element == "rngState") {
      for (const auto& [name, b, e] : attrs) out.push_back({name, b, e});
      if (tag.ends_with("/")) break;  // no children
    } else {
      std::string index;
      std::optional<Count> state;
      for (const auto& [name, b, e] : attrs) {
        if (name == "index") index = text.substr(b, e - b);
        if (name == "state") state = Count{"", b, e};
      }
      if (state && !index.empty())
        out.push_back({"rngLane[" + index + "]", state->begin, state->end});
    }
    pos = gt + 1;
  }
  return out;
}

bool AllDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

std::map<std::string, long long> ReadRngCounts(const std::string& state_xml) {
  std::map<std::string, long long> out;
  for (const Count& c : FindCounts(state_xml))
    out[c.name] = std::strtoll(state_xml.c_str() + c.begin, nullptr, 10);
  return out;
}

std::string SubtractRngCounts(const std::string& state_xml,
                              const std::map<std::string, long long>& base) {
  std::string out = state_xml;
  std::vector<Count> counts = FindCounts(state_xml);
  // From the back, so that earlier offsets stay valid.
  for (auto it = counts.rbegin(); it != counts.rend(); ++it) {
    const auto b = base.find(it->name);
    if (b == base.end() || b->second == 0) continue;
    const std::string_view value(state_xml.data() + it->begin, it->end - it->begin);
    if (!AllDigits(value)) continue;  // a full generator state: exact as it is
    const long long count = std::strtoll(std::string(value).c_str(), nullptr, 10);
    out.replace(it->begin, it->end - it->begin, std::to_string(std::max(0LL, count - b->second)));
  }
  return out;
}

std::string Exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

namespace {
constexpr const char* kReplayTag = "<!-- gtrs-replay/1";
}  // namespace

std::string FormatReplayLog(const ReplayLog& log) {
  // Only tokens without "--" (which would end the comment): the key is hex,
  // numbers are %.17g.
  std::string out = std::string(kReplayTag) + "\nscenario " + log.scenario_key + "\n";
  for (const ReplayEntry& e : log.entries) {
    switch (e.kind) {
      case 'S':
        out += "S " + std::to_string(e.steps) + "\n";
        break;
      case 'X':
        out += "X " + Exact(e.x) + " " + Exact(e.y) + " " + Exact(e.heading) + " " +
               Exact(e.speed_mps) + "\n";
        break;
      default:
        out += "E\n";
        break;
    }
  }
  return out + "-->\n";
}

std::optional<ReplayLog> ParseReplayLog(const std::string& state_xml) {
  const size_t start = state_xml.rfind(kReplayTag);
  if (start == std::string::npos) return std::nullopt;
  const size_t end = state_xml.find("-->", start);
  if (end == std::string::npos) throw std::runtime_error("unterminated gtrs-replay comment");
  std::istringstream in(state_xml.substr(start + std::string(kReplayTag).size(),
                                         end - start - std::string(kReplayTag).size()));
  ReplayLog log;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string kind;
    fields >> kind;
    ReplayEntry e;
    bool ok = true;
    if (kind == "scenario") {
      ok = static_cast<bool>(fields >> log.scenario_key);
      continue;
    } else if (kind == "S") {
      e.kind = 'S';
      ok = static_cast<bool>(fields >> e.steps) && e.steps >= 0;
    } else if (kind == "X") {
      e.kind = 'X';
      ok = static_cast<bool>(fields >> e.x >> e.y >> e.heading >> e.speed_mps);
    } else if (kind == "E") {
      e.kind = 'E';
    } else {
      ok = false;
    }
    if (!ok)
      throw std::runtime_error("gtrs-replay comment, line " + std::to_string(number) +
                               ": cannot read '" + line + "'");
    log.entries.push_back(e);
  }
  return log;
}

namespace {

// The value of attribute `name` in the start tag text [begin, end).
std::optional<std::string> Attribute(const std::string& text, size_t begin, size_t end,
                                     const std::string& name) {
  size_t pos = begin;
  while (true) {
    pos = text.find(name, pos);
    if (pos == std::string::npos || pos >= end) return std::nullopt;
    const bool starts = std::isspace(static_cast<unsigned char>(text[pos - 1]));
    size_t eq = pos + name.size();
    while (eq < end && std::isspace(static_cast<unsigned char>(text[eq]))) ++eq;
    if (starts && eq < end && text[eq] == '=') {
      size_t q = eq + 1;
      while (q < end && std::isspace(static_cast<unsigned char>(text[q]))) ++q;
      if (q >= end || (text[q] != '"' && text[q] != '\'')) return std::nullopt;
      const size_t close = text.find(text[q], q + 1);
      if (close == std::string::npos || close >= end) return std::nullopt;
      return text.substr(q + 1, close - q - 1);
    }
    pos += name.size();
  }
}

}  // namespace

std::optional<std::string> WithoutFlowsInState(const std::string& routes_xml,
                                               const std::string& state_xml) {
  std::string out;
  bool removed = false;
  size_t copied = 0, pos = 0;
  while ((pos = routes_xml.find('<', pos)) != std::string::npos) {
    if (routes_xml.compare(pos, 4, "<!--") == 0) {
      const size_t end = routes_xml.find("-->", pos + 4);
      if (end == std::string::npos) break;
      pos = end + 3;
      continue;
    }
    std::string element;
    for (const char* e : {"personFlow", "containerFlow"}) {
      const size_t n = std::char_traits<char>::length(e);
      if (routes_xml.compare(pos + 1, n, e) == 0 &&
          (std::isspace(static_cast<unsigned char>(routes_xml[pos + 1 + n])) ||
           routes_xml[pos + 1 + n] == '>' || routes_xml[pos + 1 + n] == '/'))
        element = e;
    }
    if (element.empty()) {
      ++pos;
      continue;
    }
    const size_t tag_end = routes_xml.find('>', pos);
    if (tag_end == std::string::npos) break;
    size_t end = tag_end + 1;
    if (routes_xml[tag_end - 1] != '/') {
      const size_t close = routes_xml.find("</" + element, tag_end);
      if (close == std::string::npos) break;
      end = routes_xml.find('>', close);
      if (end == std::string::npos) break;
      ++end;
    }
    const std::optional<std::string> id = Attribute(routes_xml, pos, tag_end, "id");
    if (id && (state_xml.find("id=\"" + *id + ".0\"") != std::string::npos)) {
      out.append(routes_xml, copied, pos - copied);
      copied = end;
      removed = true;
    }
    pos = end;
  }
  if (!removed) return std::nullopt;
  out.append(routes_xml, copied, std::string::npos);
  return out;
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
}

}  // namespace gtrs::sim::internal

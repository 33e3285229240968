#include "core/json_reader.h"

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/files.h"

namespace gtrs::core {

using nlohmann::json;

std::string JsonTypeName(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an integer";
    case json::value_t::number_float:
      return "a number";
    case json::value_t::string:
      return "a string";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return "an unsupported value";
  }
}

std::string JsonPath(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

std::string JsonIndex(const std::string& where, size_t i) {
  return where + "[" + std::to_string(i) + "]";
}

namespace {

std::string LineColumn(const std::string& text, size_t byte) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

}  // namespace

json ParseJson(const std::string& text, const std::string& name) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    const std::string what = e.what();
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line L, column C: ..."
    const size_t colon = what.find(": ", what.find("parse error"));
    const std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
    std::string hint;
    if (detail.find("N'") != std::string::npos || detail.find("I'") != std::string::npos)
      hint = " (NaN and Infinity are not JSON numbers)";
    throw InputError(name, "invalid JSON at " + LineColumn(text, e.byte == 0 ? 0 : e.byte - 1) +
                               ": " + detail + hint);
  } catch (const json::out_of_range& e) {  // 1e999: "number overflow parsing '1e999'"
    throw InputError(name, std::string("invalid JSON: ") + e.what() + " (numbers must be finite)");
  }
}

json ReadJsonFile(const std::string& path, const std::string& what) {
  try {
    return ParseJson(ReadFileBytes(path), path);
  } catch (const InputError& e) {
    throw InputError(path, "not a valid " + what + ": " + e.problem());
  }
}

// ---- JsonField

JsonField::JsonField(const json& value, std::string file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {}

void JsonField::Fail(const std::string& what) const {
  throw InputError(path_.empty() ? file_ : file_ + ": " + path_, what);
}

JsonField JsonField::Child(const std::string& key, const json& v) const {
  return JsonField(v, file_, JsonPath(path_, key));
}

void JsonField::RequireObject() const {
  if (!value_->is_object()) Fail("expected an object, got " + JsonTypeName(*value_));
}

JsonField JsonField::operator[](const std::string& key) const {
  static const json kNull = nullptr;
  RequireObject();
  auto it = value_->find(key);
  if (it == value_->end()) Child(key, kNull).Fail("missing field");
  return Child(key, *it);
}

std::optional<JsonField> JsonField::Optional(const std::string& key) const {
  RequireObject();
  auto it = value_->find(key);
  if (it == value_->end() || it->is_null()) return std::nullopt;
  return Child(key, *it);
}

bool JsonField::Has(const std::string& key) const {
  RequireObject();
  return value_->contains(key);
}

std::vector<JsonField> JsonField::Array() const {
  if (!value_->is_array()) Fail("expected an array, got " + JsonTypeName(*value_));
  std::vector<JsonField> out;
  out.reserve(value_->size());
  for (size_t i = 0; i < value_->size(); ++i)
    out.emplace_back((*value_)[i], file_, JsonIndex(path_, i));
  return out;
}

void JsonField::OnlyKeys(const std::vector<std::string>& allowed) const {
  RequireObject();
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end())
      Child(it.key(), *it).Fail("unknown field");
  }
}

void JsonField::ExpectShapeOf(const json& reference) const {
  switch (reference.type()) {
    case json::value_t::object: {
      std::vector<std::string> keys;
      for (auto it = reference.begin(); it != reference.end(); ++it) keys.push_back(it.key());
      OnlyKeys(keys);
      for (auto it = value_->begin(); it != value_->end(); ++it)
        Child(it.key(), *it).ExpectShapeOf(reference.at(it.key()));
      break;
    }
    case json::value_t::array: {
      const std::vector<JsonField> items = Array();
      if (!reference.empty())
        for (const JsonField& item : items) item.ExpectShapeOf(reference.front());
      break;
    }
    case json::value_t::number_unsigned:
      if (Int64() < 0) Fail("must not be negative");
      break;
    case json::value_t::number_integer:
      Int64();
      break;
    case json::value_t::number_float:
      Number();
      break;
    case json::value_t::boolean:
      Bool();
      break;
    case json::value_t::string:
      String();
      break;
    default:
      break;
  }
}

double JsonField::Number() const {
  if (!value_->is_number()) Fail("expected a number, got " + JsonTypeName(*value_));
  const double v = value_->get<double>();
  if (!std::isfinite(v)) Fail("number is not finite");
  return v;
}

int JsonField::Int() const {
  const int64_t v = Int64();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    Fail("integer out of range");
  return static_cast<int>(v);
}

int64_t JsonField::Int64() const {
  if (!value_->is_number_integer()) Fail("expected an integer, got " + JsonTypeName(*value_));
  if (value_->is_number_unsigned() &&
      value_->get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
    Fail("integer out of range");
  return value_->get<int64_t>();
}

std::string JsonField::String() const {
  if (!value_->is_string()) Fail("expected a string, got " + JsonTypeName(*value_));
  return value_->get<std::string>();
}

bool JsonField::Bool() const {
  if (!value_->is_boolean()) Fail("expected true or false, got " + JsonTypeName(*value_));
  return value_->get<bool>();
}

// ---- Problems

void Problems::Add(const std::string& where, const std::string& what) {
  lines_.push_back(where.empty() ? what : where + ": " + what);
}

void Problems::AddForFile(const std::string& file, const std::string& where,
                          const std::string& what) {
  auto [it, fresh] = by_file_.emplace(file, std::pair<size_t, int>{lines_.size(), 0});
  if (fresh) {
    Add(where, what);
  } else {
    ++it->second.second;
  }
}

std::string Problems::Report() const {
  std::vector<std::string> lines = lines_;
  for (const auto& [file, first_and_more] : by_file_) {
    const auto [first, more] = first_and_more;
    if (more > 0) {
      lines[first] +=
          " (also named by " + std::to_string(more) + " more scenario" + (more == 1 ? ")" : "s)");
    }
  }
  std::string out = std::to_string(lines.size()) + (lines.size() == 1 ? " problem:" : " problems:");
  for (const std::string& line : lines) out += "\n  " + line;
  return out;
}

// ---- Collecting readers

std::optional<std::string> ReadString(const json& v, const std::string& where, Problems& p) {
  if (!v.is_string()) {
    p.Add(where, "expected a string, got " + JsonTypeName(v));
    return std::nullopt;
  }
  std::string s = v.get<std::string>();
  if (s.empty()) {
    p.Add(where, "must not be empty");
    return std::nullopt;
  }
  return s;
}

std::optional<double> ReadNumber(const json& v, const std::string& where, Problems& p) {
  if (!v.is_number()) {
    p.Add(where, "expected a number, got " + JsonTypeName(v));
    return std::nullopt;
  }
  return v.get<double>();
}

std::optional<int64_t> ReadInteger(const json& v, const std::string& where, Problems& p) {
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    if (u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
      p.Add(where, "integer too large");
      return std::nullopt;
    }
    return static_cast<int64_t>(u);
  }
  if (v.is_number_integer()) return v.get<int64_t>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::floor(d) == d && std::abs(d) < 9e15) return static_cast<int64_t>(d);
  }
  p.Add(where,
        "expected an integer, got " + JsonTypeName(v) + (v.is_number() ? " " + v.dump() : ""));
  return std::nullopt;
}

std::optional<int64_t> ReadBoundedInteger(const json& v, const std::string& where, int64_t lo,
                                          int64_t hi, Problems& p) {
  auto n = ReadInteger(v, where, p);
  if (!n) return std::nullopt;
  if (*n < lo || *n > hi) {
    p.Add(where, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                     std::to_string(*n));
    return std::nullopt;
  }
  return n;
}

std::optional<std::vector<std::string>> ReadStringList(const json& v, const std::string& where,
                                                       Problems& p) {
  if (!v.is_array()) {
    p.Add(where, "expected an array of strings, got " + JsonTypeName(v));
    return std::nullopt;
  }
  std::vector<std::string> out;
  bool ok = true;
  for (size_t i = 0; i < v.size(); ++i) {
    if (auto s = ReadString(v[i], JsonIndex(where, i), p)) {
      out.push_back(*s);
    } else {
      ok = false;
    }
  }
  if (!ok) return std::nullopt;
  return out;
}

void CheckKeys(const json& obj, const std::string& where, const std::set<std::string>& allowed,
               Problems& p) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (!allowed.count(it.key())) p.Add(JsonPath(where, it.key()), "unknown field");
  }
}

}  // namespace gtrs::core

#pragma once

// Reading JSON input so that every error says where it is: the file and the
// field path of the value ("scene.json: map.lanes[3].width: expected a
// number, got a string"). Two ways to meet a problem:
// - JsonField throws core::InputError at the first one (scene files, model
//   and training configs, manifests);
// - the Read* functions record it in Problems and return nothing, so that a
//   file a user writes by hand (a suite) reports all its problems at once.

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace gtrs::core {

// "null", "a boolean", "an integer", "a number", "a string", "an array", "an object".
std::string JsonTypeName(const nlohmann::json& v);
// Field paths: JsonPath("a", "b") = "a.b" (and "b" at the top), JsonIndex("a", 3) = "a[3]".
std::string JsonPath(const std::string& where, const std::string& key);
std::string JsonIndex(const std::string& where, size_t i);

// Parses JSON text; a syntax error names the line and column. `name` is the
// file (or what the text is) for the error.
nlohmann::json ParseJson(const std::string& text, const std::string& name);
// Reads and parses a file; `what` says what it should have been ("training config").
nlohmann::json ReadJsonFile(const std::string& path, const std::string& what);

// A JSON value with its file and path; reads throw core::InputError.
class JsonField {
 public:
  JsonField(const nlohmann::json& value, std::string file, std::string path = "");

  [[noreturn]] void Fail(const std::string& what) const;
  const std::string& path() const { return path_; }
  const nlohmann::json& value() const { return *value_; }
  bool IsNull() const { return value_->is_null(); }

  JsonField operator[](const std::string& key) const;               // missing: an error
  std::optional<JsonField> Optional(const std::string& key) const;  // absent or null: nothing
  bool Has(const std::string& key) const;
  std::vector<JsonField> Array() const;
  // Refuses keys outside `allowed` ("unknown field"; they are usually typos).
  void OnlyKeys(const std::vector<std::string>& allowed) const;
  // Checks this value against `reference` (a struct's defaults, written by its
  // to_json): objects may have only the reference's keys, each value the
  // reference's kind (integer, number, boolean, string, array, object);
  // absent keys are fine. Then reference.merge_patch(value) fills defaults in.
  void ExpectShapeOf(const nlohmann::json& reference) const;

  double Number() const;  // finite
  int Int() const;
  int64_t Int64() const;
  std::string String() const;
  bool Bool() const;

 private:
  JsonField Child(const std::string& key, const nlohmann::json& v) const;
  void RequireObject() const;

  const nlohmann::json* value_;
  std::string file_;
  std::string path_;
};

// Every problem found, each "where: what", reported together.
class Problems {
 public:
  void Add(const std::string& where, const std::string& what);
  // A problem of a file that many entries name is reported once, at the
  // first of them, with the count of the others.
  void AddForFile(const std::string& file, const std::string& where, const std::string& what);
  bool empty() const { return lines_.empty(); }
  // "N problem(s):" and one indented line each.
  std::string Report() const;

 private:
  std::vector<std::string> lines_;
  std::map<std::string, std::pair<size_t, int>> by_file_;  // file -> first line, repeats
};

// Readers that record a wrong value in `p` and return nothing.
std::optional<std::string> ReadString(const nlohmann::json& v, const std::string& where,
                                      Problems& p);  // not empty
std::optional<double> ReadNumber(const nlohmann::json& v, const std::string& where, Problems& p);
// Integers, also written as integral floats (1.0).
std::optional<int64_t> ReadInteger(const nlohmann::json& v, const std::string& where, Problems& p);
std::optional<int64_t> ReadBoundedInteger(const nlohmann::json& v, const std::string& where,
                                          int64_t lo, int64_t hi, Problems& p);
std::optional<std::vector<std::string>> ReadStringList(const nlohmann::json& v,
                                                       const std::string& where, Problems& p);
// Records each key of `obj` outside `allowed` as an unknown field.
void CheckKeys(const nlohmann::json& obj, const std::string& where,
               const std::set<std::string>& allowed, Problems& p);

// Where two JSON documents differ, as field paths ("options.mode",
// "[0].planner.name"): objects key by key in key order (a key on one side
// only differs, the other side null), arrays of equal length element by
// element when `arrays` is set, anything else by value. A path for which
// `skip` says true is left out with all below it. Works for nlohmann::json
// and nlohmann::ordered_json.
template <typename Json>
struct JsonDifference {
  std::string path;
  Json a, b;
};

template <typename Json>
void JsonDifferences(const Json& a, const Json& b, const std::string& path, bool arrays,
                     const std::function<bool(const std::string&)>& skip,
                     std::vector<JsonDifference<Json>>* out) {
  if (skip && skip(path)) return;
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (const auto& [k, v] : a.items()) keys.insert(k);
    for (const auto& [k, v] : b.items()) keys.insert(k);
    for (const std::string& k : keys)
      JsonDifferences(a.contains(k) ? a[k] : Json(), b.contains(k) ? b[k] : Json(),
                      path.empty() ? k : path + "." + k, arrays, skip, out);
    return;
  }
  if (arrays && a.is_array() && b.is_array() && a.size() == b.size()) {
    for (size_t i = 0; i < a.size(); ++i)
      JsonDifferences(a[i], b[i], path + "[" + std::to_string(i) + "]", arrays, skip, out);
    return;
  }
  if (a != b) out->push_back({path, a, b});
}

}  // namespace gtrs::core

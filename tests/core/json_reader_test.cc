#include "core/json_reader.h"

#include <gtest/gtest.h>

#include "tests/support/test_support.h"

namespace gtrs::core {
namespace {

using nlohmann::json;

TEST(JsonField, ErrorsNameTheFileAndTheFieldPath) {
  const json doc = json::parse(R"({"a": {"b": [1, "two", 3]}, "n": 1.5})");
  const JsonField root(doc, "f.json");
  EXPECT_EQ(root["a"]["b"].Array()[2].Int(), 3);
  testing::ExpectInputError([&] { root["a"]["b"].Array()[1].Int(); }, "f.json: a.b[1]",
                            {"expected an integer, got a string"});
  testing::ExpectInputError([&] { root["a"]["c"]; }, "f.json: a.c", {"missing field"});
  testing::ExpectInputError([&] { root["n"].Int(); }, "f.json: n",
                            {"expected an integer, got a number"});
  EXPECT_FALSE(root.Optional("missing").has_value());
  testing::ExpectInputError([&] { root.OnlyKeys({"a"}); }, "f.json: n", {"unknown field"});
}

TEST(JsonField, ShapeOfTheDefaults) {
  const json defaults = {{"rate", 0.5}, {"steps", 3},      {"seed", 7u},           {"on", false},
                         {"name", "x"}, {"sizes", {1, 2}}, {"inner", {{"k", 1.0}}}};
  const json fine = json::parse(R"({"rate": 1, "sizes": [4], "inner": {}})");
  EXPECT_NO_THROW(JsonField(fine, "c.json").ExpectShapeOf(defaults));
  const std::vector<std::pair<std::string, std::string>> bad = {
      {R"({"steps": 1.5})", "steps"},
      {R"({"seed": -1})", "seed"},
      {R"({"on": 1})", "on"},
      {R"({"name": 2})", "name"},
      {R"({"sizes": [1, "a"]})", "sizes[1]"},
      {R"({"inner": {"j": 1}})", "inner.j"},
      {R"({"rate": null})", "rate"}};
  for (const auto& [text, where] : bad) {
    const json doc = json::parse(text);
    testing::ExpectInputError([&] { JsonField(doc, "c.json").ExpectShapeOf(defaults); },
                              "c.json: " + where, {});
  }
}

TEST(JsonField, SyntaxErrorsGiveLineAndColumn) {
  testing::ExpectInputError([] { ParseJson("{\n  \"a\": 1,\n  oops\n}", "t.json"); }, "t.json",
                            {"line 3, column 3"});
  testing::ExpectInputError([] { ParseJson("[NaN]", "t.json"); }, "t.json",
                            {"NaN and Infinity are not JSON numbers"});
}

TEST(Problems, CollectsEveryProblemAndCountsRepeatsOfOneFile) {
  Problems p;
  const json doc = json::parse(R"({"name": "", "count": "3", "tags": ["a", 2], "extra": 1})");
  EXPECT_FALSE(ReadString(doc["name"], "name", p));
  EXPECT_FALSE(ReadInteger(doc["count"], "count", p));
  EXPECT_FALSE(ReadStringList(doc["tags"], "tags", p));
  EXPECT_EQ(*ReadBoundedInteger(json(4.0), "n", 0, 5, p), 4);
  EXPECT_FALSE(ReadBoundedInteger(json(9), "m", 0, 5, p));
  CheckKeys(doc, "", {"name", "count", "tags"}, p);
  p.AddForFile("net.xml", "s[0].net", "unreadable");
  p.AddForFile("net.xml", "s[1].net", "unreadable");
  const std::string report = p.Report();
  EXPECT_EQ(report.rfind("6 problems:", 0), 0u) << report;
  for (const char* line :
       {"name: must not be empty", "count: expected an integer, got a string",
        "tags[1]: expected a string, got an integer", "m: must be in [0, 5], got 9",
        "extra: unknown field", "s[0].net: unreadable (also named by 1 more scenario)"})
    EXPECT_NE(report.find(line), std::string::npos) << line << "\n" << report;
}

TEST(JsonDifferences, PathsOfEveryDifferenceInKeyOrder) {
  const nlohmann::json a =
      nlohmann::json::parse(R"({"b": 1, "a": {"x": [1, 2], "y": "s"}, "c": 3})");
  const nlohmann::json b =
      nlohmann::json::parse(R"({"a": {"x": [1, 5], "y": "s"}, "b": 2, "d": 4})");
  std::vector<JsonDifference<nlohmann::json>> d;
  JsonDifferences(a, b, "", true, {}, &d);
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(d[0].path, "a.x[1]");
  EXPECT_EQ(d[1].path, "b");
  EXPECT_EQ(d[2].path, "c");
  EXPECT_TRUE(d[2].b.is_null());  // only in a
  EXPECT_EQ(d[3].path, "d");
  // Arrays as values, and a skipped path.
  d.clear();
  JsonDifferences(
      a, b, "", false, [](const std::string& p) { return p == "b"; }, &d);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].path, "a.x");
  EXPECT_EQ(d[0].a, nlohmann::json({1, 2}));
}

}  // namespace
}  // namespace gtrs::core

// Parity with NAVSIM's own scoring code: tests/fixtures/parity/cases.json
// lists scenes (hand-built ones for every sub-metric, the shipped example,
// scenes exported by the harness from the default and Bologna suites) whose
// expected sub-scores tools/navsim_oracle.py computed by importing NAVSIM's
// and nuPlan's modules (PDMSimulator, PDMScorer, pdm_score) from their
// sources. Every discrete sub-score must be identical and EP within 1e-6.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/scene_io.h"
#include "metrics/epdms.h"

namespace gtrs::metrics {
namespace {

const std::string kDir = std::string(GTRS_TEST_FIXTURES) + "/parity/";

std::string Resolve(const std::string& p) {
  return p.rfind("data/", 0) == 0 ? std::string(GTRS_SOURCE_DIR) + "/" + p : kDir + p;
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  return nlohmann::json::parse(in);
}

std::vector<nlohmann::json> Cases() {
  std::vector<nlohmann::json> out;
  for (const auto& c : ReadJson(kDir + "cases.json")) out.push_back(c);
  return out;
}

class NavsimParity : public ::testing::TestWithParam<nlohmann::json> {};

TEST_P(NavsimParity, SubScoresMatchNavsim) {
  const nlohmann::json& c = GetParam();
  const core::Scene scene = core::ReadScene(Resolve(c["scene"]));
  std::optional<core::Scene> prev;
  if (!c["prev"].is_null()) prev = core::ReadScene(Resolve(c["prev"]));
  const nlohmann::json expected = ReadJson(kDir + c["expected"].get<std::string>());
  ScoreOptions options;
  options.threads = 2;
  // The oracle's --scorer-vehicle scene: PDMScorer given the scene's vehicle.
  options.config.box_from_scene_vehicle = c.value("scorer_vehicle", "pacifica") == "scene";
  if (c.contains("human_filter")) options.human_filter = c["human_filter"].get<bool>();
  // Each metric version against NAVSIM at its own commit (metric_version.h).
  options.version = ParseMetricVersion(c.value("metric", "navsim-v2-epdms"), c["name"]);
  ASSERT_EQ(expected.value("metric", "navsim-v2-epdms"), VersionInfo(options.version).name);
  const MetricVersionInfo& version = VersionInfo(options.version);
  const SceneScores got = ScoreScene(scene, options, prev ? &*prev : nullptr);
  EXPECT_EQ(got.human_filter, expected["human_filter"].get<bool>());
  const auto& indices = expected["indices"];
  ASSERT_GE(indices.size(), 1u);
  double worst_ep = 0.0, worst_score = 0.0;
  int flips = 0;
  for (size_t k = 0; k < indices.size(); ++k) {
    const int i = indices[k];
    const auto& e = expected["candidates"][k];
    const MetricScores& m = got.candidates.at(i);
    // The version's columns: discrete ones identical, EP and the score close.
    for (int col = 0; col < version.num_columns; ++col) {
      const VersionColumn& column = version.columns[static_cast<size_t>(col)];
      if (column.slot == Metric::kEc && !prev) continue;
      const double value = *Get(m, column.slot);
      const double want = e[column.key].get<double>();
      if (column.slot == Metric::kEp || column.slot == Metric::kEpdms) {
        EXPECT_NEAR(value, want, 1e-6) << c["name"] << " candidate " << i << " " << column.key;
        double& worst = column.slot == Metric::kEp ? worst_ep : worst_score;
        worst = std::max(worst, std::abs(value - want));
      } else if (value != want) {
        ++flips;
        ADD_FAILURE() << c["name"] << " candidate " << i << ": " << column.key << " " << value
                      << ", NAVSIM " << want;
      }
    }
  }
  std::printf(
      "%s: %zu candidates, %d discrete differences, worst |dEP| %.2g, worst |dscore| %.2g\n",
      c["name"].get<std::string>().c_str(), indices.size(), flips, worst_ep, worst_score);
}

TEST(NavsimParityFixtures, CoverEnoughCandidates) {
  size_t total = 0;
  for (const auto& c : Cases())
    total += ReadJson(kDir + c["expected"].get<std::string>())["indices"].size();
  EXPECT_GE(total, 20000u);
}

std::string CaseName(const ::testing::TestParamInfo<nlohmann::json>& info) {
  std::string s = info.param["name"];
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

INSTANTIATE_TEST_SUITE_P(Scenes, NavsimParity, ::testing::ValuesIn(Cases()), CaseName);

}  // namespace
}  // namespace gtrs::metrics

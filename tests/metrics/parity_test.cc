// Parity with an independent transcription of NAVSIM's scoring path in
// Python/NumPy/SciPy/Shapely (tools/navsim_reference.py), on 1024
// vocabulary candidates each of two city scenes.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/scene_io.h"
#include "metrics/epdms.h"

namespace gtrs::metrics {
namespace {

struct Case {
  const char* scene;
  const char* prev;
  const char* expected;
};

class NavsimParity : public ::testing::TestWithParam<Case> {};

TEST_P(NavsimParity, SubScoresMatchTheReference) {
  const std::string dir = std::string(GTRS_TEST_FIXTURES) + "/parity/";
  const std::string root = std::string(GTRS_SOURCE_DIR) + "/";
  const Case c = GetParam();
  const auto resolve = [&](const std::string& p) { return p.rfind("data/", 0) == 0 ? root + p : dir + p; };
  const core::Scene scene = core::ReadScene(resolve(c.scene));
  const core::Scene prev = core::ReadScene(resolve(c.prev));
  std::ifstream in(dir + c.expected);
  ASSERT_TRUE(in);
  const nlohmann::json expected = nlohmann::json::parse(in);
  ScoreOptions options;
  options.threads = 2;
  const SceneScores got = ScoreScene(scene, options, &prev);
  const auto& indices = expected["indices"];
  ASSERT_GE(indices.size(), 1000u);
  double worst_ep = 0.0, worst_score = 0.0;
  for (size_t k = 0; k < indices.size(); ++k) {
    const int i = indices[k];
    const auto& e = expected["candidates"][k];
    const MetricScores& m = got.candidates[i];
    // Discrete sub-scores agree exactly.
    EXPECT_EQ(m.nc, e["nc"].get<double>()) << "candidate " << i;
    EXPECT_EQ(m.dac, e["dac"].get<double>()) << "candidate " << i;
    EXPECT_EQ(m.ddc, e["ddc"].get<double>()) << "candidate " << i;
    EXPECT_EQ(m.tlc, e["tlc"].get<double>()) << "candidate " << i;
    EXPECT_EQ(m.ttc, e["ttc"].get<double>()) << "candidate " << i;
    EXPECT_EQ(m.lk, e["lk"].get<double>()) << "candidate " << i;
    EXPECT_EQ(m.hc, e["hc"].get<double>()) << "candidate " << i;
    EXPECT_EQ(*m.ec, e["ec"].get<double>()) << "candidate " << i;
    // EP is continuous; near-standstill plans make the curvature fit
    // ill-conditioned, where NAVSIM's pinv and our exact solve differ by
    // micrometres (docs/epdms.md, section 8).
    worst_ep = std::max(worst_ep, std::abs(m.ep - e["ep"].get<double>()));
    worst_score = std::max(worst_score, std::abs(m.epdms - e["epdms"].get<double>()));
  }
  EXPECT_LT(worst_ep, 1e-5);
  EXPECT_LT(worst_score, 1e-5);
  std::printf("%s: %zu candidates, worst |dEP| %.2g, worst |dEPDMS| %.2g\n", c.scene, indices.size(),
              worst_ep, worst_score);
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, NavsimParity,
    ::testing::Values(Case{"data/examples/grid_city/scene.json", "data/examples/grid_city/prev.json",
                           "grid_city_expected.json"},
                      Case{"mouth.json", "mouth_prev.json", "mouth_expected.json"}));

}  // namespace
}  // namespace gtrs::metrics

#include "metrics/metric_table.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "metrics/epdms.h"

namespace gtrs::metrics {
namespace {

TEST(MetricTable, KeysAndHeadersAreUniqueAndInOutputOrder) {
  std::set<std::string> keys, headers;
  std::string order;
  for (const MetricInfo& m : kMetrics) {
    keys.insert(m.key);
    headers.insert(m.header);
    order += std::string(m.key) + ",";
  }
  EXPECT_EQ(keys.size(), static_cast<size_t>(kNumMetrics));
  EXPECT_EQ(headers.size(), static_cast<size_t>(kNumMetrics));
  // The column order of scenes.csv and of every table.
  EXPECT_EQ(order, "nc,dac,ddc,tlc,ep,ttc,lk,hc,ec,epdms,");
}

TEST(MetricTable, GetAndSetReachEveryField) {
  MetricScores s;
  double v = 0.1;
  for (const MetricInfo& m : kMetrics) Set(s, m.metric, v += 0.05);
  EXPECT_DOUBLE_EQ(s.nc, 0.15);
  EXPECT_DOUBLE_EQ(s.hc, 0.5);
  ASSERT_TRUE(s.ec);
  EXPECT_DOUBLE_EQ(*s.ec, 0.55);
  EXPECT_DOUBLE_EQ(s.epdms, 0.6);
  v = 0.1;
  for (const MetricInfo& m : kMetrics) EXPECT_DOUBLE_EQ(*Get(s, m.metric), v += 0.05) << m.key;
  Set(s, Metric::kEc, std::nullopt);
  EXPECT_FALSE(Get(s, Metric::kEc));
  // Only EC may be absent.
  EXPECT_THROW(Set(s, Metric::kNc, std::nullopt), core::ProgrammerError);
  EXPECT_DOUBLE_EQ(s.nc, 0.15);
}

TEST(MetricTable, RolesAndWeightsMakeTheScore) {
  // The weighted roles carry NAVSIM's weights; the score is the
  // multiplicative product times their weighted mean.
  MetricScores s;
  s.nc = 0.5;
  s.ep = 0.8;
  s.ttc = 0.0;
  s.lk = 1.0;
  s.hc = 1.0;
  s.ec = 0.0;
  const EpdmsWeights w;
  EXPECT_DOUBLE_EQ(CombineEpdms(s, w), 0.5 * (5 * 0.8 + 5 * 0.0 + 2 + 2 + 2 * 0.0) / 16.0);
  s.ec.reset();
  EXPECT_DOUBLE_EQ(CombineEpdms(s, w), 0.5 * (5 * 0.8 + 2 + 2) / 14.0);
  int multiplicative = 0, weighted = 0;
  for (const MetricInfo& m : kMetrics) {
    multiplicative += m.role == MetricRole::kMultiplicative;
    weighted += m.role == MetricRole::kWeighted;
    EXPECT_EQ(m.weight != nullptr, m.role == MetricRole::kWeighted) << m.key;
  }
  EXPECT_EQ(multiplicative, 4);
  EXPECT_EQ(weighted, 5);
}

}  // namespace
}  // namespace gtrs::metrics

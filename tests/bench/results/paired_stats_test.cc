// The paired scenario bootstrap and sign-flip test of `compare` against
// hand-computed cases and a known distribution.

#include "bench/results/paired_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"

namespace gtrs::bench::results {
namespace {

PairedSums MeansOf(const std::vector<double>& base, const std::vector<double>& next) {
  PairedSums s;
  s.base_sum = base;
  s.new_sum = next;
  s.base_count.assign(base.size(), 1.0);
  s.new_count.assign(next.size(), 1.0);
  return s;
}

TEST(Quantile, InterpolatesBetweenOrderStatisticsAsNumPyDoes) {
  const std::vector<double> x = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(Quantile(x, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(x, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile({7.0}, 0.975), 7.0);
}

TEST(PairedResampler, ExactSignFlipPValueOfThreeScenarios) {
  // Deltas 1, 2, 3: of the 8 sign patterns only +++ and --- reach |mean| >= 2.
  ResampleOptions o;
  o.resamples = 8;
  const PairedDelta d = PairedResampler(3, o).Evaluate(MeansOf({0, 0, 0}, {1, 2, 3}));
  EXPECT_TRUE(d.exact_p);
  EXPECT_DOUBLE_EQ(d.delta, 2.0);
  EXPECT_DOUBLE_EQ(d.p_value, 2.0 / 8.0);
  // Deltas 1, 1, 1 and -3 cancel: a delta of 0 is reached by every pattern.
  o.resamples = 16;
  const PairedDelta e = PairedResampler(4, o).Evaluate(MeansOf({0, 0, 0, 3}, {1, 1, 1, 0}));
  EXPECT_DOUBLE_EQ(e.delta, 0.0);
  EXPECT_DOUBLE_EQ(e.p_value, 1.0);
}

TEST(PairedResampler, TwoScenariosGiveTheBootstrapDistributionByHand) {
  // Deltas 0 and 1: a resample is {0,0}, {0,1} or {1,1} with probability
  // 1/4, 1/2, 1/4, so its mean delta is 0, 0.5 or 1 and the 95 % interval
  // runs from 0 to 1 exactly.
  ResampleOptions o;
  const PairedDelta d = PairedResampler(2, o).Evaluate(MeansOf({0.5, 0.5}, {0.5, 1.5}));
  EXPECT_DOUBLE_EQ(d.delta, 0.5);
  EXPECT_EQ(d.ci_low, 0.0);
  EXPECT_EQ(d.ci_high, 1.0);
}

TEST(PairedResampler, RatiosOfSumsWeighScenariosByTheirCounts) {
  // A scenario with two groups counts twice in the mean (the two-stage
  // score is a mean over groups, not over scenarios).
  PairedSums s;
  s.base_sum = {1.0, 3.0};
  s.base_count = {2.0, 1.0};
  s.new_sum = {2.0, 3.0};
  s.new_count = {2.0, 1.0};
  const PairedDelta d = PairedResampler(2, ResampleOptions{}).Evaluate(s);
  EXPECT_DOUBLE_EQ(d.base, 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(d.next, 5.0 / 3.0);
  EXPECT_NEAR(d.delta, 1.0 / 3.0, 1e-15);
}

TEST(PairedResampler, ARunAgainstItselfIsExactlyZero) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> x(40);
  for (double& v : x) v = u(rng);
  const PairedDelta d = PairedResampler(40, ResampleOptions{}).Evaluate(MeansOf(x, x));
  EXPECT_EQ(d.delta, 0.0);
  EXPECT_EQ(d.ci_low, 0.0);
  EXPECT_EQ(d.ci_high, 0.0);
  EXPECT_EQ(d.p_value, 1.0);
}

TEST(PairedResampler, AConstantShiftHasANarrowIntervalAndASmallPValue) {
  std::vector<double> base(30), next(30);
  for (int i = 0; i < 30; ++i) base[i] = 0.01 * i, next[i] = base[i] + 0.1;
  const PairedDelta d = PairedResampler(30, ResampleOptions{}).Evaluate(MeansOf(base, next));
  EXPECT_NEAR(d.ci_low, 0.1, 1e-12);
  EXPECT_NEAR(d.ci_high, 0.1, 1e-12);
  EXPECT_FALSE(d.exact_p);
  EXPECT_LT(d.p_value, 1e-3);  // only the observed sign pattern and its mirror are as far
}

TEST(PairedResampler, SeededDrawsAreReproducibleAndTheSeedMatters) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 1);
  std::vector<double> b(25), n(25);
  for (int i = 0; i < 25; ++i) b[i] = g(rng), n[i] = g(rng);
  ResampleOptions o;
  o.seed = 11;
  const PairedDelta x = PairedResampler(25, o).Evaluate(MeansOf(b, n));
  const PairedDelta y = PairedResampler(25, o).Evaluate(MeansOf(b, n));
  EXPECT_EQ(x.ci_low, y.ci_low);
  EXPECT_EQ(x.ci_high, y.ci_high);
  EXPECT_EQ(x.p_value, y.p_value);
  o.seed = 12;
  const PairedDelta z = PairedResampler(25, o).Evaluate(MeansOf(b, n));
  EXPECT_NE(x.ci_low, z.ci_low);
}

TEST(PairedResampler, IntervalCoversTheTrueDeltaAtAboutTheStatedRate) {
  // Normal per-scenario deltas with mean 0.3: over 200 data sets the 95 %
  // percentile interval of n = 40 should cover 0.3 about 94 % of the time.
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> g(0.3, 1.0);
  int covered = 0, rejected_null = 0;
  const int trials = 200;
  ResampleOptions o;
  o.resamples = 2000;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> b(40, 0.0), n(40), null(40);
    for (double& v : n) v = g(rng);
    for (double& v : null) v = g(rng) - 0.3;
    o.seed = static_cast<uint64_t>(t);
    const PairedResampler r(40, o);
    const PairedDelta d = r.Evaluate(MeansOf(b, n));
    covered += d.ci_low <= 0.3 && 0.3 <= d.ci_high;
    rejected_null += r.Evaluate(MeansOf(b, null)).p_value < 0.05;
  }
  const double coverage = static_cast<double>(covered) / trials;
  EXPECT_GT(coverage, 0.88);
  EXPECT_LT(coverage, 0.99);
  // Under no difference the test rejects at about its level.
  EXPECT_LT(static_cast<double>(rejected_null) / trials, 0.11);
}

TEST(PairedResampler, RefusesBadSettings) {
  EXPECT_THROW(PairedResampler(0, ResampleOptions{}), core::InputError);
  ResampleOptions o;
  o.resamples = 0;
  EXPECT_THROW(PairedResampler(3, o), core::InputError);
  EXPECT_THROW(PairedResampler(3, ResampleOptions{}).Evaluate(MeansOf({1}, {2})), core::InputError);
}

}  // namespace
}  // namespace gtrs::bench::results

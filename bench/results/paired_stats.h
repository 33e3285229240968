#pragma once

// Paired statistics of two runs over the same scenarios: a cluster
// bootstrap confidence interval of the score delta (each draw resamples
// whole scenarios, so a scenario's stage-1 scenes and follow-ups stay
// together) and a paired sign-flip permutation p-value (each draw swaps
// the two runs' results of a random set of scenarios). Both are seeded and
// reproducible bit for bit.
//
// The score of a set of scenarios is a ratio of sums (run_scores.h): each
// scenario i gives a sum s_i and a count c_i, and a multiset M scores
// sum_M s_i / sum_M c_i.

#include <cstdint>
#include <vector>

namespace gtrs::bench::results {

struct ResampleOptions {
  int resamples = 10000;
  uint64_t seed = 0;
  double level = 0.95;  // of the confidence interval
};

// One paired quantity: per scenario, the two runs' sums and counts.
struct PairedSums {
  std::vector<double> base_sum, base_count, new_sum, new_count;
};

struct PairedDelta {
  double base = 0.0, next = 0.0;  // each run's score over all scenarios
  double delta = 0.0;             // next - base
  double ci_low = 0.0, ci_high = 0.0;
  double p_value = 1.0;  // two-sided, sign-flip permutation
  bool exact_p = false;  // every one of the 2^n flips was enumerated
};

// The draws for n scenarios, made once and shared by every quantity of a
// comparison (each sub-metric and section sees the same resamples).
class PairedResampler {
 public:
  PairedResampler(int scenarios, const ResampleOptions& options);
  PairedDelta Evaluate(const PairedSums& sums) const;
  int scenarios() const { return n_; }

 private:
  int n_;
  ResampleOptions options_;
  std::vector<uint32_t> multiplicity_;  // resamples x n: how often each scenario was drawn
  std::vector<uint8_t> flip_;           // flips x n: 1 where the runs swap
  int flips_ = 0;
  bool exact_ = false;
};

// One run's score over the resampler's scenarios and its bootstrap
// interval (delta against an all-zero baseline; p_value is meaningless).
PairedDelta ScoreInterval(const PairedResampler& r, const std::vector<double>& sum,
                          const std::vector<double>& count);

// The q-quantile (0..1) of `sorted` by linear interpolation between order
// statistics (R's type 7, NumPy's default).
double Quantile(const std::vector<double>& sorted, double q);

}  // namespace gtrs::bench::results

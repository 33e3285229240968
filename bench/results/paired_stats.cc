#include "bench/results/paired_stats.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"

namespace gtrs::bench::results {

namespace {

// Uniform in [0, n) without modulo bias; std::mt19937_64's output is fixed
// by the standard, so the draws are the same on every platform.
uint64_t UniformIndex(std::mt19937_64& rng, uint64_t n) {
  const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  uint64_t x;
  do x = rng();
  while (x >= limit);
  return x % n;
}

double Ratio(double sum, double count) { return count > 0 ? sum / count : 0.0; }

}  // namespace

double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return NAN;
  const double h = (static_cast<double>(sorted.size()) - 1.0) * q;
  const auto lo = static_cast<size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

PairedResampler::PairedResampler(int scenarios, const ResampleOptions& options)
    : n_(scenarios), options_(options) {
  core::Require(n_ > 0, "compare", "no scenarios to resample");
  core::Require(options.resamples >= 1, "--resamples", "must be at least 1");
  core::Require(options.level > 0.0 && options.level < 1.0, "confidence level",
                "must lie between 0 and 1");
  const auto n = static_cast<size_t>(n_);
  const auto r = static_cast<size_t>(options.resamples);
  std::mt19937_64 boot(options.seed);
  multiplicity_.assign(r * n, 0);
  for (size_t k = 0; k < r; ++k)
    for (size_t i = 0; i < n; ++i) ++multiplicity_[k * n + UniformIndex(boot, n)];
  // Every sign pattern when there are no more of them than resamples (an
  // exact test); otherwise random ones from a second stream.
  exact_ = n_ < 31 && (uint64_t{1} << n_) <= static_cast<uint64_t>(options.resamples);
  flips_ = exact_ ? 1 << n_ : options.resamples;
  flip_.assign(static_cast<size_t>(flips_) * n, 0);
  std::mt19937_64 perm(options.seed ^ 0x9e3779b97f4a7c15ULL);
  for (size_t k = 0; k < static_cast<size_t>(flips_); ++k)
    for (size_t i = 0; i < n; ++i)
      flip_[k * n + i] =
          exact_ ? static_cast<uint8_t>((k >> i) & 1U) : static_cast<uint8_t>(perm() >> 63);
}

PairedDelta PairedResampler::Evaluate(const PairedSums& s) const {
  const auto n = static_cast<size_t>(n_);
  core::Require(s.base_sum.size() == n && s.base_count.size() == n && s.new_sum.size() == n &&
                    s.new_count.size() == n,
                "compare", "paired sums of the wrong length");
  PairedDelta out;
  double bs = 0, bc = 0, ns = 0, nc = 0;
  for (size_t i = 0; i < n; ++i) {
    bs += s.base_sum[i], bc += s.base_count[i], ns += s.new_sum[i], nc += s.new_count[i];
  }
  out.base = Ratio(bs, bc);
  out.next = Ratio(ns, nc);
  out.delta = out.next - out.base;

  std::vector<double> deltas(static_cast<size_t>(options_.resamples));
  for (size_t k = 0; k < deltas.size(); ++k) {
    const uint32_t* m = &multiplicity_[k * n];
    double b_s = 0, b_c = 0, n_s = 0, n_c = 0;
    for (size_t i = 0; i < n; ++i) {
      if (m[i] == 0) continue;
      const double w = m[i];
      b_s += w * s.base_sum[i], b_c += w * s.base_count[i];
      n_s += w * s.new_sum[i], n_c += w * s.new_count[i];
    }
    deltas[k] = Ratio(n_s, n_c) - Ratio(b_s, b_c);
  }
  std::sort(deltas.begin(), deltas.end());
  const double tail = (1.0 - options_.level) / 2.0;
  out.ci_low = Quantile(deltas, tail);
  out.ci_high = Quantile(deltas, 1.0 - tail);

  // Two-sided: how often a random relabelling is at least as far from 0.
  const double observed = std::abs(out.delta);
  const double tol = 1e-12 * std::max(1.0, observed);
  int extreme = 0;
  for (size_t k = 0; k < static_cast<size_t>(flips_); ++k) {
    const uint8_t* f = &flip_[k * n];
    double b_s = 0, b_c = 0, n_s = 0, n_c = 0;
    for (size_t i = 0; i < n; ++i) {
      if (f[i]) {
        b_s += s.new_sum[i], b_c += s.new_count[i], n_s += s.base_sum[i], n_c += s.base_count[i];
      } else {
        b_s += s.base_sum[i], b_c += s.base_count[i], n_s += s.new_sum[i], n_c += s.new_count[i];
      }
    }
    extreme += std::abs(Ratio(n_s, n_c) - Ratio(b_s, b_c)) >= observed - tol;
  }
  out.exact_p = exact_;
  out.p_value = exact_ ? static_cast<double>(extreme) / flips_
                       : (1.0 + extreme) / (1.0 + static_cast<double>(flips_));
  return out;
}

PairedDelta ScoreInterval(const PairedResampler& r, const std::vector<double>& sum,
                          const std::vector<double>& count) {
  PairedSums s;
  s.base_sum.assign(sum.size(), 0.0);
  s.base_count = count;
  s.new_sum = sum;
  s.new_count = count;
  return r.Evaluate(s);
}

}  // namespace gtrs::bench::results

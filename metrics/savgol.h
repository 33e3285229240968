#pragma once

// Savitzky-Golay filter matching scipy.signal.savgol_filter(x, window_length,
// polyorder, deriv, delta, mode="interp") (scipy 1.10), even windows included.
//
// scipy's "interp" mode is linear in the data: interior outputs are one FIR
// convolution, and each of the window_length / 2 outputs at either edge is a
// polynomial fit of the first / last window_length samples evaluated at a fixed
// position. All of these weight vectors are precomputed, so Apply is only dot
// products (the metrics call it millions of times on 36..55 samples).

#include <vector>

namespace gtrs::metrics {

class SavgolFilter {
 public:
  // Throws std::invalid_argument unless window_length >= 1,
  // 0 <= polyorder < window_length and deriv >= 0 (scipy's preconditions).
  // delta is the sample spacing; derivatives are divided by delta^deriv.
  SavgolFilter(int window_length, int polyorder, int deriv = 0, double delta = 1.0);

  // Writes the filtered signal to out[0, n). out must not alias x.
  // Throws std::invalid_argument when n < window_length. Does not allocate.
  void Apply(const double* x, int n, double* out) const;
  std::vector<double> Apply(const std::vector<double>& x) const;

  int window_length() const { return window_length_; }
  int polyorder() const { return polyorder_; }
  int deriv() const { return deriv_; }
  double delta() const { return delta_; }

 private:
  int window_length_;
  int polyorder_;
  int deriv_;
  double delta_;
  int halflen_;  // window_length / 2: number of edge outputs on each side.
  // Interior weights, in "dot" order: out[i] = sum_j interior_[j] * x[i - (w-1)/2 + j].
  std::vector<double> interior_;
  // Edge weights, sample-major: out[k] = sum_j left_[j * halflen_ + k] * x[j]
  // for k < halflen_ ...
  std::vector<double> left_;
  // ... and out[n-halflen+k] = sum_j right_[j * halflen_ + k] * x[n-w+j].
  std::vector<double> right_;
};

}  // namespace gtrs::metrics

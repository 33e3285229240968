#include "metrics/savgol.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/error.h"

namespace gtrs::metrics {
namespace {

// Least-squares weights for a degree-`polyorder` fit over window positions
// 0..w-1: column e of the result dots with the window's samples to give the
// deriv-th derivative of the fitted polynomial at eval_pos[e], divided by
// delta^deriv. The fit is linear in the data, so this is exactly what
// np.polyfit + np.polyder + np.polyval (scipy's edge fit) and savgol_coeffs
// (the interior) compute, up to rounding.
Eigen::MatrixXd FitWeights(int w, int polyorder, int deriv, double delta,
                           const std::vector<double>& eval_pos) {
  const int q = polyorder + 1;
  const int e = static_cast<int>(eval_pos.size());
  Eigen::MatrixXd weights = Eigen::MatrixXd::Zero(w, e);
  // The polynomial's derivative of order > polyorder is identically zero; scipy
  // returns zeros both for the interior coefficients and for the edges.
  if (deriv > polyorder || e == 0) return weights;

  // Centred, scaled positions u = (t - c) / s keep the Vandermonde matrix well
  // conditioned. The polynomial space is shift/scale invariant, so evaluating
  // in u and multiplying by s^-deriv gives the same derivative in t.
  const double c = 0.5 * (w - 1);
  const double s = std::max(c, 1.0);
  Eigen::MatrixXd v(w, q);
  for (int j = 0; j < w; ++j) {
    const double u = (j - c) / s;
    double p = 1.0;
    for (int m = 0; m < q; ++m) {
      v(j, m) = p;
      p *= u;
    }
  }

  // g(m, col) = d^deriv/dt^deriv of u^m at the evaluation point.
  const double scale = 1.0 / (std::pow(s, deriv) * std::pow(delta, deriv));
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(q, e);
  for (int col = 0; col < e; ++col) {
    const double u = (eval_pos[col] - c) / s;
    for (int m = deriv; m < q; ++m) {
      double falling = 1.0;  // m! / (m - deriv)!
      for (int r = 0; r < deriv; ++r) falling *= m - r;
      g(m, col) = falling * std::pow(u, m - deriv) * scale;
    }
  }

  // With V = QR (thin), pinv(V)^T g = Q R^-T g: no normal equations needed.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(v);
  const Eigen::MatrixXd z =
      qr.matrixQR().topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solve(g);
  const Eigen::MatrixXd q_thin = qr.householderQ() * Eigen::MatrixXd::Identity(w, q);
  weights = q_thin * z;
  return weights;
}

// Flattens a (w x e) weight matrix sample-major: element (j, col) goes to
// j * e + col, so Apply can sweep each input sample across all outputs.
std::vector<double> SampleMajor(const Eigen::MatrixXd& m) {
  std::vector<double> flat(static_cast<size_t>(m.size()));
  for (int j = 0; j < m.rows(); ++j) {
    for (int col = 0; col < m.cols(); ++col) {
      flat[static_cast<size_t>(j) * m.cols() + col] = m(j, col);
    }
  }
  return flat;
}

// out[k] = sum_j weights[j * e + k] * x[j] for k < e, summed in order of j.
inline void EdgeOutputs(const double* weights, const double* x, int w, int e, double* out) {
  for (int k = 0; k < e; ++k) out[k] = 0.0;
  for (int j = 0; j < w; ++j) {
    const double xj = x[j];
    const double* row = weights + static_cast<size_t>(j) * e;
    for (int k = 0; k < e; ++k) out[k] += row[k] * xj;
  }
}

}  // namespace

SavgolFilter::SavgolFilter(int window_length, int polyorder, int deriv, double delta)
    : window_length_(window_length),
      polyorder_(polyorder),
      deriv_(deriv),
      delta_(delta),
      halflen_(window_length / 2) {
  if (window_length < 1) {
    throw core::ProgrammerError("SavgolFilter: window_length must be >= 1, got " +
                                std::to_string(window_length));
  }
  if (polyorder < 0 || polyorder >= window_length) {
    throw core::ProgrammerError("SavgolFilter: polyorder must be in [0, window_length), got " +
                                std::to_string(polyorder) + " with window_length " +
                                std::to_string(window_length));
  }
  if (deriv < 0) {
    throw core::ProgrammerError("SavgolFilter: deriv must be >= 0, got " + std::to_string(deriv));
  }

  const int w = window_length;
  // scipy's savgol_coeffs evaluates at pos = halflen (odd) or halflen - 0.5
  // (even); both are the window centre (w - 1) / 2.
  interior_ = SampleMajor(FitWeights(w, polyorder, deriv, delta, {0.5 * (w - 1)}));

  // _fit_edges_polyfit: the left outputs [0, halflen) evaluate the fit of
  // x[0, w) at 0..halflen-1; the right outputs [n-halflen, n) evaluate the fit
  // of x[n-w, n) at w-halflen..w-1.
  std::vector<double> left_pos(halflen_);
  std::vector<double> right_pos(halflen_);
  for (int k = 0; k < halflen_; ++k) {
    left_pos[k] = k;
    right_pos[k] = w - halflen_ + k;
  }
  left_ = SampleMajor(FitWeights(w, polyorder, deriv, delta, left_pos));
  right_ = SampleMajor(FitWeights(w, polyorder, deriv, delta, right_pos));
}

void SavgolFilter::Apply(const double* x, int n, double* out) const {
  const int w = window_length_;
  if (n < w) {
    throw core::ProgrammerError("SavgolFilter::Apply: signal length n=" + std::to_string(n) +
                                " is shorter than window_length=" + std::to_string(w));
  }
  const int h = halflen_;
  EdgeOutputs(left_.data(), x, w, h, out);

  // convolve1d's centring for an even kernel puts the window at
  // x[i - halflen + 1, i + halflen], i.e. the fit is evaluated at i + 0.5;
  // for an odd kernel it is x[i - halflen, i + halflen]. Both: start = i - (w-1)/2.
  // Accumulated weight by weight across all interior outputs (axpy form): each
  // output keeps the same summation order as a dot product, but the loop over i
  // has independent chains the compiler can vectorise without -ffast-math.
  const int first_start = h - (w - 1) / 2;  // window start of out[h]: 0 or 1
  const int count = n - 2 * h;
  double* mid = out + h;
  for (int i = 0; i < count; ++i) mid[i] = 0.0;
  for (int j = 0; j < w; ++j) {
    const double wj = interior_[j];
    const double* src = x + first_start + j;
    for (int i = 0; i < count; ++i) mid[i] += wj * src[i];
  }

  EdgeOutputs(right_.data(), x + (n - w), w, h, out + (n - h));
}

std::vector<double> SavgolFilter::Apply(const std::vector<double>& x) const {
  std::vector<double> out(x.size());
  Apply(x.data(), static_cast<int>(x.size()), out.data());
  return out;
}

}  // namespace gtrs::metrics

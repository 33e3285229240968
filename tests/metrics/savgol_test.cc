#include "metrics/savgol.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"

#ifndef GTRS_TEST_FIXTURES
#error "GTRS_TEST_FIXTURES must be defined as the absolute path of tests/fixtures"
#endif

namespace gtrs::metrics {
namespace {

// Error normalised so that values of magnitude <= 1 are compared absolutely and
// larger ones relatively.
double ScaledError(double got, double want) {
  return std::abs(got - want) / std::max(1.0, std::abs(want));
}

std::vector<double> Samples(int n, double delta, double (*f)(double)) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = f(i * delta);
  return x;
}

// Fixtures written by tools/make_savgol_fixtures.py with scipy's savgol_filter.
TEST(SavgolFilterTest, MatchesScipyFixtures) {
  const std::string path = std::string(GTRS_TEST_FIXTURES) + "/savgol/cases.json";
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot open " << path;
  const nlohmann::json doc = nlohmann::json::parse(in);
  const auto& signals = doc.at("signals");
  const auto& cases = doc.at("cases");
  ASSERT_GT(cases.size(), 100u);

  double max_abs = 0.0;
  double max_scaled = 0.0;
  size_t values = 0;
  for (size_t c = 0; c < cases.size(); ++c) {
    const auto& tc = cases[c];
    const std::vector<double> x = signals.at(tc.at("signal").get<std::string>());
    const std::vector<double> want = tc.at("expected");
    const int window = tc.at("window_length");
    const int polyorder = tc.at("polyorder");
    const int deriv = tc.at("deriv");
    const double delta = tc.at("delta");
    SCOPED_TRACE("case " + std::to_string(c) + ": " + tc.at("signal").get<std::string>() +
                 " w=" + std::to_string(window) + " p=" + std::to_string(polyorder) +
                 " d=" + std::to_string(deriv) + " delta=" + std::to_string(delta));

    const SavgolFilter filter(window, polyorder, deriv, delta);
    const std::vector<double> got = filter.Apply(x);
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < got.size(); ++i) {
      const double err = ScaledError(got[i], want[i]);
      EXPECT_LE(err, 1e-9) << "index " << i << " got " << got[i] << " want " << want[i];
      max_abs = std::max(max_abs, std::abs(got[i] - want[i]));
      max_scaled = std::max(max_scaled, err);
      ++values;
    }
  }
  std::cout << "savgol fixtures: " << cases.size() << " cases, " << values
            << " values, max abs err " << max_abs << ", max scaled err " << max_scaled << "\n";
}

// deriv 0 reproduces any polynomial of degree <= polyorder exactly at the
// edges; the interior does too, at the sample itself for odd windows and half a
// sample to the right for even ones.
TEST(SavgolFilterTest, ReproducesLowDegreePolynomials) {
  const double coef[4] = {0.5, -1.5, 0.25, -0.125};
  const double dt = 0.3;
  const int n = 23;
  for (int window : {4, 5, 8, 9, 15}) {
    const int h = window / 2;
    const double shift = window % 2 == 0 ? 0.5 : 0.0;
    for (int polyorder = 0; polyorder < std::min(window, 4); ++polyorder) {
      const SavgolFilter filter(window, polyorder);
      for (int degree = 0; degree <= polyorder; ++degree) {
        // coef truncated to `degree`, by Horner's rule.
        const auto poly = [&](double t) {
          double v = 0.0;
          for (int m = degree; m >= 0; --m) v = v * t + coef[m];
          return v;
        };
        std::vector<double> x(n);
        for (int i = 0; i < n; ++i) x[i] = poly(dt * i);
        const std::vector<double> y = filter.Apply(x);
        for (int i = 0; i < n; ++i) {
          const bool edge = i < h || i >= n - h;
          const double want = poly(dt * (edge ? i : i + shift));
          EXPECT_NEAR(y[i], want, 1e-11 * std::max(1.0, std::abs(want)))
              << "w=" << window << " p=" << polyorder << " deg=" << degree << " i=" << i;
        }
      }
    }
  }
}

// Derivatives of t^2 sampled at spacing delta: 2t and 2, at the edges and in the
// (odd-window) interior.
TEST(SavgolFilterTest, DerivativesOfSquare) {
  const double delta = 0.1;
  const std::vector<double> x = Samples(36, delta, [](double t) { return t * t; });
  const std::vector<double> d1 = SavgolFilter(5, 2, 1, delta).Apply(x);
  const std::vector<double> d2 = SavgolFilter(5, 3, 2, delta).Apply(x);
  const std::vector<double> d1_wide = SavgolFilter(15, 2, 1, delta).Apply(x);
  for (int i = 0; i < 36; ++i) {
    EXPECT_NEAR(d1[i], 2.0 * i * delta, 1e-10) << i;
    EXPECT_NEAR(d1_wide[i], 2.0 * i * delta, 1e-10) << i;
    EXPECT_NEAR(d2[i], 2.0, 1e-9) << i;
  }
}

// Even windows: the interior evaluates the fit half a sample to the right
// (scipy's pos = halflen - 0.5 with convolve1d's even-kernel origin), while the
// edges evaluate at the sample itself.
TEST(SavgolFilterTest, EvenWindowHalfSampleShift) {
  const std::vector<double> x = Samples(20, 1.0, [](double t) { return t * t; });
  const std::vector<double> y = SavgolFilter(8, 2).Apply(x);
  const std::vector<double> dy = SavgolFilter(8, 2, 1).Apply(x);
  EXPECT_NEAR(y[4], 20.25, 1e-11);  // scipy: savgol_filter(t**2, 8, 2)[4] == 20.25
  for (int i = 0; i < 20; ++i) {
    const bool edge = i < 4 || i >= 16;
    const double t = edge ? i : i + 0.5;
    EXPECT_NEAR(y[i], t * t, 1e-10) << i;
    EXPECT_NEAR(dy[i], 2.0 * t, 1e-10) << i;
  }
}

TEST(SavgolFilterTest, WindowEqualToLengthUsesOnlyEdgeFits) {
  // n == window (even): no interior; halves come from the same fit.
  const std::vector<double> x = {1.0, -2.0, 0.5, 3.0, 2.5, -1.0, 0.0, 4.0};
  const std::vector<double> y = SavgolFilter(8, 7).Apply(x);  // interpolating fit
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(y[i], x[i], 1e-9) << i;
}

TEST(SavgolFilterTest, DerivAbovePolyorderIsZero) {
  const std::vector<double> x = Samples(12, 0.1, [](double t) { return std::exp(t); });
  const std::vector<double> y = SavgolFilter(5, 1, 2, 0.1).Apply(x);
  for (double v : y) EXPECT_EQ(v, 0.0);
}

TEST(SavgolFilterTest, PointerAndVectorApplyAgree) {
  const std::vector<double> x = Samples(41, 0.1, [](double t) { return std::sin(3.0 * t); });
  const SavgolFilter filter(8, 2, 1, 0.1);
  std::vector<double> out(x.size(), -1.0);
  filter.Apply(x.data(), static_cast<int>(x.size()), out.data());
  EXPECT_EQ(out, filter.Apply(x));
  EXPECT_EQ(filter.window_length(), 8);
}

TEST(SavgolFilterTest, RejectsShortSignals) {
  const SavgolFilter filter(15, 2, 1);
  const std::vector<double> x(14, 1.0);
  try {
    filter.Apply(x);
    FAIL() << "expected gtrs::core::ProgrammerError";
  } catch (const gtrs::core::ProgrammerError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("14"), std::string::npos) << msg;
    EXPECT_NE(msg.find("15"), std::string::npos) << msg;
  }
}

TEST(SavgolFilterTest, RejectsBadParameters) {
  EXPECT_THROW(SavgolFilter(0, 0), gtrs::core::ProgrammerError);
  EXPECT_THROW(SavgolFilter(5, 5), gtrs::core::ProgrammerError);
  EXPECT_THROW(SavgolFilter(5, -1), gtrs::core::ProgrammerError);
  EXPECT_THROW(SavgolFilter(5, 2, -1), gtrs::core::ProgrammerError);
  EXPECT_NO_THROW(SavgolFilter(1, 0));
}

}  // namespace
}  // namespace gtrs::metrics

#pragma once

// The arithmetic of GTRS's diffusion-policy generator, without libtorch
// (so the light and sanitizer builds test it):
//  - the DDPM noise schedule: squared-cosine betas (Nichol & Dhariwal's
//    alpha_bar(t) = cos^2((t / T + 0.008) / 1.008 * pi / 2), each beta capped
//    at 0.999, as diffusers' "squaredcos_cap_v2"), the fixed-small posterior
//    variance and one reverse step with epsilon prediction and the predicted
//    sample clipped to [-1, 1];
//  - the trajectory code: 8 poses at 0.5 s as 4 values each, the first
//    differences dx, dy normalised by a centre and scale fitted on the
//    training futures, then sin and cos of the heading; decoding sums the
//    differences and takes atan2;
//  - the 8 poses interpolated to the scorer's 40 at 0.1 s.

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/geometry.h"
#include "core/scene.h"

namespace gtrs::planner {

inline constexpr int kDpPoses = 8;              // poses a proposal has
inline constexpr double kDpInterval = 0.5;      // seconds between them
inline constexpr int kDpValues = 4 * kDpPoses;  // the code's length
using DpCode = std::array<float, kDpValues>;    // dx, dy, sin, cos per pose

struct DdpmSchedule {
  std::vector<double> betas, alphas, alpha_bars;  // per step t = 0 .. T - 1

  static DdpmSchedule SquaredCosine(int steps);
  int steps() const { return static_cast<int>(betas.size()); }
  // The fixed-small variance of step t: beta_t (1 - abar_{t-1}) / (1 - abar_t), abar_{-1} = 1.
  double PosteriorVariance(int t) const;
  // x_t = sqrt(abar_t) x0 + sqrt(1 - abar_t) eps.
  double Noise(double x0, double eps, int t) const;
  // The coefficients of reverse step t: x0 = (x_t - eps_scale eps) / x0_scale,
  // mean = from_x0 x0 + from_xt x_t (PredictSample and PosteriorMean, and the
  // generator's sampler on tensors, all take them from here).
  struct ReverseStep {
    double eps_scale, x0_scale, from_x0, from_xt;
  };
  ReverseStep Reverse(int t) const;
  // x0 from x_t and the predicted eps (unclipped).
  double PredictSample(double xt, double eps, int t) const;
  // The posterior mean of x_{t-1} given x_t and eps, with x0 clipped to [-1, 1];
  // the caller adds sqrt(PosteriorVariance(t)) z for t > 0.
  double PosteriorMean(double xt, double eps, int t) const;
};

// The dx, dy centres and scales: a code value is (d - centre) / scale, with
// the scale the largest |d - centre| of the training data, so every training
// future codes inside the [-1, 1] that samples are clipped to.
struct DpNormalization {
  double center_dx = 0.0, center_dy = 0.0;
  double scale_dx = 1.0, scale_dy = 1.0;
  bool operator==(const DpNormalization&) const = default;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(DpNormalization, center_dx, center_dy, scale_dx, scale_dy)

// Fits the normalisation on futures of kDpPoses poses each (ego frame, from
// the origin at t = 0); throws core::InputError for none or a wrong length.
DpNormalization FitNormalization(const std::vector<std::vector<core::Pose2>>& futures);
DpCode EncodeFuture(const std::vector<core::Pose2>& future, const DpNormalization& n);
std::vector<core::Pose2> DecodeFuture(const float* code, const DpNormalization& n);

// Poses at 0.5 ... 4.0 s -> 40 poses at 0.1 ... 4.0 s, linear in position
// and heading (the heading along the shorter arc) from the origin at t = 0.
core::Trajectory InterpolateProposal(const std::vector<core::Pose2>& poses);

}  // namespace gtrs::planner

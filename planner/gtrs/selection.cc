#include "planner/gtrs/selection.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace gtrs::planner {

namespace {

double LogSigmoid(double x) {
  return x >= 0 ? -std::log1p(std::exp(-x)) : x - std::log1p(std::exp(x));
}
double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

}  // namespace

SelectionWeights SelectionWeights::HydraMdp() {
  return {0.03, 0.1, 0.1, 0.9, 0.2, 6.0, 7.0, 7.0, 3.0, 0.0};
}
SelectionWeights SelectionWeights::GtrsDense() {
  return {0.01, 0.1, 0.5, 0.5, 0.5, 3.0, 5.0, 5.0, 2.0, 0.0};
}
SelectionWeights SelectionWeights::GtrsAug() {
  return {0.02, 0.1, 0.5, 0.5, 0.3, 6.0, 5.0, 5.0, 2.0, 1.0};
}

SelectionWeights SelectionWeights::Named(const std::string& variant) {
  if (variant == "hydra-mdp") return HydraMdp();
  if (variant == "gtrs-dense") return GtrsDense();
  if (variant == "gtrs-aug") return GtrsAug();
  throw core::InputError("selection",
                         "unknown variant '" + variant + "' (hydra-mdp, gtrs-dense, gtrs-aug)");
}

std::vector<double> SelectionScores(const ScorerOutput& o, const SelectionWeights& w) {
  const int n = o.candidates;
  std::vector<double> scores(n);
  if (n == 0) return scores;
  // log_softmax over the whole set, stably.
  double top = -INFINITY;
  for (int c = 0; c < n; ++c) top = std::max(top, static_cast<double>(o.imitation(c)));
  double sum = 0.0;
  for (int c = 0; c < n; ++c) sum += std::exp(o.imitation(c) - top);
  const double log_z = top + std::log(sum);
  for (int c = 0; c < n; ++c) {
    const double imi = o.imitation(c) - log_z;
    const double hard =
        w.tlc * LogSigmoid(o.metric(c, kTlc)) + w.nc * LogSigmoid(o.metric(c, kNc)) +
        w.dac * LogSigmoid(o.metric(c, kDac)) + w.ddc * LogSigmoid(o.metric(c, kDdc));
    double soft = w.ttc * Sigmoid(o.metric(c, kTtc)) + w.ep * Sigmoid(o.metric(c, kEp)) +
                  w.lk * Sigmoid(o.metric(c, kLk));
    if (w.hc != 0.0) soft += w.hc * Sigmoid(o.metric(c, kHc));
    scores[c] = w.imitation * imi + hard + w.w * std::log(soft);
  }
  return scores;
}

int SelectBest(const ScorerOutput& o, const SelectionWeights& w) {
  const std::vector<double> s = SelectionScores(o, w);
  return static_cast<int>(std::max_element(s.begin(), s.end()) - s.begin());
}

}  // namespace gtrs::planner

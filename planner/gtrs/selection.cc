#include "planner/gtrs/selection.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>

#include "core/error.h"

namespace gtrs::planner {

namespace {

double LogSigmoid(double x) {
  return x >= 0 ? -std::log1p(std::exp(-x)) : x - std::log1p(std::exp(x));
}
double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// log_softmax's normaliser of the imitation logits over the set, stably.
double ImitationLogZ(const ScorerOutput& o) {
  double top = -INFINITY;
  for (int c = 0; c < o.candidates; ++c) top = std::max(top, static_cast<double>(o.imitation(c)));
  double sum = 0.0;
  for (int c = 0; c < o.candidates; ++c) sum += std::exp(o.imitation(c) - top);
  return top + std::log(sum);
}

// The formula on one candidate's log scores (hard terms, in TLC, NC, DAC,
// DDC order) and probabilities (soft terms: TTC, EP, LK, HC).
double Formula(double imitation, const std::array<double, 4>& hard_log,
               const std::array<double, 4>& soft, const SelectionWeights& w) {
  const double hard =
      w.tlc * hard_log[0] + w.nc * hard_log[1] + w.dac * hard_log[2] + w.ddc * hard_log[3];
  double s = w.ttc * soft[0] + w.ep * soft[1] + w.lk * soft[2];
  if (w.hc != 0.0) s += w.hc * soft[3];
  return w.imitation * imitation + hard + w.w * std::log(s);
}

constexpr std::array<int, 4> kHard = {kTlc, kNc, kDac, kDdc};
constexpr std::array<int, 4> kSoft = {kTtc, kEp, kLk, kHc};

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
  const double log_z = ImitationLogZ(o);
  for (int c = 0; c < n; ++c) {
    std::array<double, 4> hard, soft;
    for (size_t i = 0; i < 4; ++i) {
      hard[i] = LogSigmoid(o.metric(c, kHard[i]));
      soft[i] = Sigmoid(o.metric(c, kSoft[i]));
    }
    scores[c] = Formula(o.imitation(c) - log_z, hard, soft, w);
  }
  return scores;
}

std::vector<double> EnsembleSelectionScores(const std::vector<const ScorerOutput*>& outputs,
                                            const std::vector<double>& member_weights,
                                            const SelectionWeights& w) {
  core::Require(!outputs.empty() && outputs.size() == member_weights.size(), "ensemble",
                "one weight per member, and at least one member");
  double total = 0.0;
  for (size_t k = 0; k < outputs.size(); ++k) {
    core::Require(std::isfinite(member_weights[k]) && member_weights[k] >= 0.0, "ensemble",
                  "member weights must be non-negative numbers, got " +
                      std::to_string(member_weights[k]) + " for member " + std::to_string(k + 1));
    core::Require(outputs[k]->candidates == outputs[0]->candidates, "ensemble",
                  "the members scored different candidate sets (" +
                      std::to_string(outputs[0]->candidates) + " and " +
                      std::to_string(outputs[k]->candidates) + " candidates)");
    total += member_weights[k];
  }
  core::Require(total > 0.0, "ensemble", "the member weights are all 0");
  const int n = outputs[0]->candidates;
  std::vector<double> log_z(outputs.size());
  for (size_t k = 0; k < outputs.size(); ++k) log_z[k] = ImitationLogZ(*outputs[k]);
  std::vector<double> scores(n);
  for (int c = 0; c < n; ++c) {
    double imitation = 0.0;
    std::array<double, 4> hard{}, soft_log{}, soft;
    for (size_t k = 0; k < outputs.size(); ++k) {
      const ScorerOutput& o = *outputs[k];
      const double a = member_weights[k] / total;
      imitation += a * (o.imitation(c) - log_z[k]);
      for (size_t i = 0; i < 4; ++i) {
        hard[i] += a * LogSigmoid(o.metric(c, kHard[i]));
        soft_log[i] += a * LogSigmoid(o.metric(c, kSoft[i]));
      }
    }
    for (size_t i = 0; i < 4; ++i) soft[i] = std::exp(soft_log[i]);
    scores[c] = Formula(imitation, hard, soft, w);
  }
  return scores;
}

int SelectBest(const ScorerOutput& o, const SelectionWeights& w) {
  const std::vector<double> s = SelectionScores(o, w);
  return static_cast<int>(std::max_element(s.begin(), s.end()) - s.begin());
}

std::vector<int> TopCandidates(const ScorerOutput& o, const SelectionWeights& w, int k) {
  const std::vector<double> s = SelectionScores(o, w);
  std::vector<int> order(s.size());
  std::iota(order.begin(), order.end(), 0);
  const size_t n = std::min(order.size(), static_cast<size_t>(std::max(0, k)));
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n), order.end(),
                    [&](int a, int b) { return s[a] > s[b] || (s[a] == s[b] && a < b); });
  order.resize(n);
  return order;
}

int SelectBestOfEnsemble(const std::vector<const ScorerOutput*>& outputs,
                         const std::vector<double>& member_weights, const SelectionWeights& w) {
  const std::vector<double> s = EnsembleSelectionScores(outputs, member_weights, w);
  return static_cast<int>(std::max_element(s.begin(), s.end()) - s.begin());
}

}  // namespace gtrs::planner

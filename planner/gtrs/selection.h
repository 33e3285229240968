#pragma once

// GTRS's selection formula over a scored candidate set:
//   score = w_imi * log_softmax(l_imi) + sum over m in TLC, NC, DAC, DDC of w_m * log sigmoid(l_m)
//           + W * log(a * sigmoid(l_TTC) + b * sigmoid(l_EP) + c * sigmoid(l_LK) [+ d *
//           sigmoid(l_HC)])
// with the softmax over the whole candidate set; the plan is the argmax.

#include <string>
#include <vector>

#include "planner/gtrs/scorer.h"

namespace gtrs::planner {

struct SelectionWeights {
  double imitation = 0.01, tlc = 0.1, nc = 0.5, dac = 0.5, ddc = 0.5;
  double w = 3.0, ttc = 5.0, ep = 5.0, lk = 2.0, hc = 0.0;
  // The GTRS paper's variants.
  static SelectionWeights HydraMdp();   // 0.03, 0.1, 0.1, 0.9, 0.2, 6, 7, 7, 3
  static SelectionWeights GtrsDense();  // 0.01, 0.1, 0.5, 0.5, 0.5, 3, 5, 5, 2
  static SelectionWeights GtrsAug();    // 0.02, 0.1, 0.5, 0.5, 0.3, 6, 5, 5, 2, HC 1
  static SelectionWeights Named(
      const std::string& variant);  // "hydra-mdp", "gtrs-dense", "gtrs-aug"
};

std::vector<double> SelectionScores(const ScorerOutput& output, const SelectionWeights& weights);
// Index of the best candidate (the first on ties).
int SelectBest(const ScorerOutput& output, const SelectionWeights& weights);
// The k best candidates (all, when fewer), best first, ties by index:
// GTRS-Aug's refinement stage re-scores these.
std::vector<int> TopCandidates(const ScorerOutput& output, const SelectionWeights& weights, int k);

// GTRS-E: several scorers' outputs on one candidate set. Each candidate's
// log sub-scores (log sigmoid of every metric logit, log_softmax of the
// imitation logits over the set) are averaged over the members with
// `member_weights` (non-negative, not all 0), and the selection formula
// takes those means: its hard terms the mean log scores, its soft terms
// their exponentials (the weighted geometric mean of the members'
// probabilities). One member with weight 1 gives SelectionScores up to
// rounding.
std::vector<double> EnsembleSelectionScores(const std::vector<const ScorerOutput*>& outputs,
                                            const std::vector<double>& member_weights,
                                            const SelectionWeights& weights);
int SelectBestOfEnsemble(const std::vector<const ScorerOutput*>& outputs,
                         const std::vector<double>& member_weights,
                         const SelectionWeights& weights);

}  // namespace gtrs::planner

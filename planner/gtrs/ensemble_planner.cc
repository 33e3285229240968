#include "planner/gtrs/ensemble_planner.h"

#include <cmath>

#include "core/error.h"
#include "planner/gtrs/selection.h"

namespace gtrs::planner {

GtrsEnsemblePlanner::GtrsEnsemblePlanner(const GtrsEnsembleOptions& o)
    : selection_(SelectionWeights::Named(o.common.variant)) {
  core::Require(
      o.members.size() >= 2, "gtrs-e",
      "an ensemble needs at least two member checkpoints, got " + std::to_string(o.members.size()));
  core::Require(o.member_weights.empty() || o.member_weights.size() == o.members.size(), "gtrs-e",
                std::to_string(o.member_weights.size()) + " member weights for " +
                    std::to_string(o.members.size()) + " members");
  weights_ =
      o.member_weights.empty() ? std::vector<double>(o.members.size(), 1.0) : o.member_weights;
  double total = 0.0;
  for (size_t k = 0; k < weights_.size(); ++k) {
    core::Require(std::isfinite(weights_[k]) && weights_[k] >= 0.0, "gtrs-e",
                  "member weight " + std::to_string(k + 1) + " must be a non-negative number");
    total += weights_[k];
  }
  core::Require(total > 0.0, "gtrs-e", "the member weights are all 0");
  for (const std::string& m : o.members) {
    GtrsDenseOptions member = o.common;
    member.checkpoint_dir = m;
    members_.push_back(std::make_unique<GtrsDensePlanner>(member));
    const GtrsDensePlanner& first = *members_.front();
    core::Require(members_.back()->view_width() == first.view_width() &&
                      members_.back()->view_height() == first.view_height(),
                  m,
                  "takes " + std::to_string(members_.back()->view_width()) + "x" +
                      std::to_string(members_.back()->view_height()) + " views, the first member " +
                      std::to_string(first.view_width()) + "x" +
                      std::to_string(first.view_height()));
  }
}

GtrsEnsemblePlanner::~GtrsEnsemblePlanner() = default;

core::Trajectory GtrsEnsemblePlanner::Plan(const PlannerInput& input) {
  std::vector<const ScorerOutput*> outputs;
  for (const auto& m : members_) {
    m->Plan(input);  // scores the candidates; its own pick is not the ensemble's
    outputs.push_back(&m->last_output());
  }
  last_pick_ = SelectBestOfEnsemble(outputs, weights_, selection_);
  return members_.front()->CandidateTrajectory(last_pick_);
}

std::vector<int> GtrsEnsemblePlanner::last_member_picks() const {
  std::vector<int> picks;
  for (const auto& m : members_) picks.push_back(m->last_pick());
  return picks;
}

}  // namespace gtrs::planner

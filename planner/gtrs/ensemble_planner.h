#pragma once

// GTRS-E: several GTRS scorers (training folders or TorchScript files) rate
// one candidate set from the same views; their log sub-scores are averaged
// per candidate (EnsembleSelectionScores in selection.h, weights allowed)
// and the selection formula of the configured variant picks the plan.

#include <memory>
#include <string>
#include <vector>

#include "planner/gtrs/gtrs_dense_planner.h"
#include "planner/planner.h"

namespace gtrs::planner {

struct GtrsEnsembleOptions {
  std::vector<std::string> members;    // checkpoints, at least two
  std::vector<double> member_weights;  // one per member; empty: equal weights
  // Shared by every member: vocabulary, variant, threads, blocks, the size a
  // TorchScript member takes (its checkpoint_dir is not used).
  GtrsDenseOptions common;
};

class GtrsEnsemblePlanner : public Planner {
 public:
  explicit GtrsEnsemblePlanner(const GtrsEnsembleOptions& options);
  ~GtrsEnsemblePlanner() override;

  std::string name() const override { return "gtrs-e"; }
  bool needs_cameras() const override { return true; }
  core::Trajectory Plan(const PlannerInput& input) override;

  int last_pick() const { return last_pick_; }
  // The members' own picks in the last plan.
  std::vector<int> last_member_picks() const;
  const std::vector<double>& member_weights() const { return weights_; }

 private:
  std::vector<std::unique_ptr<GtrsDensePlanner>> members_;
  std::vector<double> weights_;
  SelectionWeights selection_;
  int last_pick_ = -1;
};

}  // namespace gtrs::planner

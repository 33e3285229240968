#pragma once

// The GTRS-Dense planner: the harness renders the stitched front view, the
// scorer rates every candidate (the vocabulary, plus any extra candidates a
// caller adds, such as a generator's proposals), the selection formula of
// the configured variant picks one, and its 40 poses are the plan.

#include <memory>
#include <string>

#include "core/scene.h"
#include "planner/gtrs/scorer.h"
#include "planner/gtrs/selection.h"
#include "planner/planner.h"

namespace gtrs::planner {

// GtrsDenseOptions::vocab_path for no vocabulary: the generator's proposals only.
inline constexpr const char* kNoVocabulary = "none";

struct GtrsDenseOptions {
  std::string
      checkpoint_dir;  // a `gtrs-bench train` output folder, or a TorchScript file (scorer.h)
  int torchscript_width = 512, torchscript_height = 128;  // the views a TorchScript scorer takes
  std::string
      vocab_path;  // the candidates (V_L; kNoVocabulary: none); the scorer is vocabulary-agnostic
  std::string variant = "gtrs-dense";  // selection weights (selection.h)
  int threads = 1;  // libtorch threads (1 keeps it safe in the harness' forked rollouts)
  // Candidates attend to each other in strided blocks of about this many
  // (Scorer::Score): -1 takes the number the checkpoint was trained on
  // (whole set for a TorchScript scorer), 0 scores the whole set at once.
  int candidate_block = -1;
  // V_dp: a generator folder (diffusion_policy.h) whose `proposals` seeded
  // proposals per scene are scored with the vocabulary; empty: none.
  std::string generator_dir;
  int proposals = 100;
  uint64_t generator_seed = 0;
  // The planner's name; "gtrs-aug" takes a GTRS-Aug checkpoint only (one
  // with an EMA teacher, which it plans with).
  std::string name = "gtrs-dense";
  // GTRS-Aug's refined scores: the scorer's refinement stage re-scores the
  // first stage's top-k and the plan is the best of those (default: the
  // first-stage scores, as NVlabs/GTRS infers).
  bool refined = false;
};

class GtrsDensePlanner : public planner::Planner {
 public:
  explicit GtrsDensePlanner(const GtrsDenseOptions& options);
  ~GtrsDensePlanner() override;

  std::string name() const override;
  bool needs_cameras() const override { return true; }
  bool needs_back_view() const override;
  core::Trajectory Plan(const planner::PlannerInput& input) override;

  // Extra candidates (40 poses at 0.1 s each) scored with the vocabulary
  // (with a generator, its proposals replace them in every plan).
  void SetExtraCandidates(const core::CandidateSet& extra);
  // The scores of every candidate of the last plan, and the pick.
  const ScorerOutput& last_output() const { return last_; }
  int last_pick() const { return last_pick_; }
  size_t candidate_count() const;
  // Candidate `index` (the vocabulary, then the extra candidates) as a plan.
  core::Trajectory CandidateTrajectory(int index) const;
  int candidate_block() const;  // the block size in use (0: whole set)
  // The front view's size the scorer takes.
  int view_width() const;
  int view_height() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
  ScorerOutput last_;
  int last_pick_ = -1;
};

}  // namespace gtrs::planner

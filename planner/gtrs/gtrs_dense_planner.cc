#include "planner/gtrs/gtrs_dense_planner.h"

#include <filesystem>

#include "core/error.h"
#include "planner/driving_command.h"
#include "planner/gtrs/dp_planner.h"
#include "planner/gtrs/random_vocab_planner.h"
#include "planner/gtrs/scorer_net.h"
#include "planner/gtrs/train_run.h"
#include "planner/gtrs/vocabulary.h"

namespace gtrs::planner {

struct GtrsDensePlanner::State {
  Checkpoint checkpoint;
  SelectionWeights weights;
  std::vector<float> vocabulary;  // N * 120
  std::vector<float> extra;
  int block = 0;
  std::unique_ptr<DiffusionPolicy> generator;
  int proposals = 0;
  uint64_t generator_seed = 0;
  std::string name;
  bool refined = false;
};

GtrsDensePlanner::GtrsDensePlanner(const GtrsDenseOptions& o) {
  core::Require(!o.checkpoint_dir.empty(), o.name, "a checkpoint folder is required");
  core::Require(!o.vocab_path.empty(), "gtrs-dense", "a vocabulary file is required");
  core::Require(o.candidate_block >= -1, "gtrs-dense",
                "the candidate block must be -1 (as trained), 0 (whole set) or a size");
  // "none": the generator's proposals alone (V_dp), the paper's "scorer on V_dp" row.
  const bool no_vocab = o.vocab_path == kNoVocabulary;
  core::Require(!no_vocab || !o.generator_dir.empty(), "--vocab",
                "'none' needs a generator (--generator) to give the candidates");
  ConfigureRuntime(o.threads);
  const Vocabulary v = no_vocab ? Vocabulary{} : ReadVocabulary(o.vocab_path);
  Checkpoint checkpoint = std::filesystem::is_regular_file(o.checkpoint_dir)
                              ? Checkpoint{Scorer::LoadTorchScript(
                                    o.checkpoint_dir, o.torchscript_width, o.torchscript_height)}
                              : LoadCheckpoint(o.checkpoint_dir);
  const int block = o.candidate_block >= 0 ? o.candidate_block : checkpoint.trained_candidates;
  state_ = std::make_unique<State>(State{std::move(checkpoint),
                                         SelectionWeights::Named(o.variant),
                                         std::vector<float>(v.poses.begin(), v.poses.end()),
                                         {},
                                         block,
                                         nullptr,
                                         0,
                                         0,
                                         o.name,
                                         o.refined});
  const Checkpoint& ck = state_->checkpoint;
  if (o.name == "gtrs-aug")
    core::Require(ck.teacher, o.checkpoint_dir,
                  "gtrs-aug plans with a GTRS-Aug run's EMA teacher (teacher.pt; train with "
                  "train.ema_teacher), and this checkpoint has none");
  if (o.refined)
    core::Require(!ck.scorer.is_torchscript() && ck.scorer.config().refine_layers > 0, "--refined",
                  "the scorer in " + o.checkpoint_dir + " has no refinement stage");
  if (!o.generator_dir.empty()) {
    core::Require(o.proposals >= 1, "--proposals",
                  "at least one proposal, got " + std::to_string(o.proposals));
    state_->generator = std::make_unique<DiffusionPolicy>(LoadGenerator(o.generator_dir));
    state_->proposals = o.proposals;
    state_->generator_seed = o.generator_seed;
  }
  if (!no_vocab) state_->checkpoint.scorer.PrepareCandidates(state_->vocabulary, block);
}

std::string GtrsDensePlanner::name() const { return state_->name; }

int GtrsDensePlanner::candidate_block() const { return state_->block; }
int GtrsDensePlanner::view_width() const { return state_->checkpoint.scorer.config().image_width; }
int GtrsDensePlanner::view_height() const {
  return state_->checkpoint.scorer.config().image_height;
}

GtrsDensePlanner::~GtrsDensePlanner() = default;

bool GtrsDensePlanner::needs_back_view() const {
  return state_->generator && state_->generator->config().back_view;
}

void GtrsDensePlanner::SetExtraCandidates(const core::CandidateSet& extra) {
  core::Require(extra.num_poses == core::kHorizonSteps && std::abs(extra.interval - 0.1) < 1e-9,
                "gtrs-dense", "extra candidates must have 40 poses at 0.1 s");
  state_->extra.clear();
  for (const core::Pose2& p : extra.poses)
    state_->extra.insert(state_->extra.end(), {static_cast<float>(p.x), static_cast<float>(p.y),
                                               static_cast<float>(p.heading)});
}

size_t GtrsDensePlanner::candidate_count() const {
  return (state_->vocabulary.size() + state_->extra.size()) / 120;
}

core::Trajectory GtrsDensePlanner::Plan(const planner::PlannerInput& input) {
  if (!input.cameras || input.cameras->front.empty())
    throw std::runtime_error("gtrs-dense needs the front view");
  const ScorerConfig& sc = state_->checkpoint.scorer.config();
  if (input.cameras->front.width != sc.image_width ||
      input.cameras->front.height != sc.image_height)
    throw std::runtime_error("gtrs-dense was trained on " + std::to_string(sc.image_width) + "x" +
                             std::to_string(sc.image_height) + " views, got " +
                             std::to_string(input.cameras->front.width) + "x" +
                             std::to_string(input.cameras->front.height) +
                             " (run with --view-size)");
  const core::Scene& scene = input.scene;
  if (state_->generator)
    SetExtraCandidates(state_->generator->Propose(GeneratorInput(*state_->generator, input, name()),
                                                  state_->proposals,
                                                  SceneSeed(scene.token, state_->generator_seed)));
  ScorerInput in;
  in.image_chw = core::ToChwFloat(input.cameras->front);
  in.status = StatusVector(static_cast<int>(planner::CommandFromRoute(scene)), scene.ego.vx,
                           scene.ego.vy, scene.ego.ax, scene.ego.ay);
  in.candidates = state_->vocabulary;
  in.candidates.insert(in.candidates.end(), state_->extra.begin(), state_->extra.end());
  const Scorer& scorer = state_->checkpoint.scorer;
  last_ = scorer.Score(in, state_->block);
  if (state_->refined) {
    // The refinement stage re-scores the first stage's best; the plan is the best of those.
    const std::vector<int> top = TopCandidates(last_, state_->weights, scorer.config().refine_topk);
    last_pick_ = top[static_cast<size_t>(SelectBest(scorer.Refine(top), state_->weights))];
  } else {
    last_pick_ = SelectBest(last_, state_->weights);
  }
  return CandidateTrajectory(last_pick_);
}

core::Trajectory GtrsDensePlanner::CandidateTrajectory(int index) const {
  const size_t vocab = state_->vocabulary.size() / 120;
  if (index < 0 || static_cast<size_t>(index) >= candidate_count())
    throw core::ProgrammerError("gtrs-dense: no candidate " + std::to_string(index));
  const float* p = static_cast<size_t>(index) < vocab
                       ? state_->vocabulary.data() + static_cast<size_t>(index) * 120
                       : state_->extra.data() + (static_cast<size_t>(index) - vocab) * 120;
  core::Trajectory t;
  t.interval = 0.1;
  for (int k = 0; k < core::kHorizonSteps; ++k)
    t.poses.push_back({p[3 * k], p[3 * k + 1], p[3 * k + 2]});
  return t;
}

}  // namespace gtrs::planner

#pragma once

// Training the scorer with GTRS's losses: BCE-with-logits per metric
// against its label (NC and DDC's 0.5 mapped to 0, EP a soft target),
// weights NC 3, DAC 3, DDC 1, TLC 3, EP 2, TTC 4, LK 2 (HC 1 with an HC
// head), plus the imitation loss: soft-label cross-entropy of
// log_softmax(l_imi) against softmax(-sum of squared (x, y) errors at the 8
// expert times / 0.5) over the candidates. Vocabulary dropout: each step
// keeps a random subset (half by default) of the candidates, the same for
// the whole batch, with the labels gathered at the same indices. AdamW.
// The kept candidates attend to each other, all at once or in blocks.
//
// GTRS-Aug (`ema_teacher`, after NVlabs/GTRS's gtrs_aug agent): the batch
// also carries one rotated view per frame with its relabelled vocabulary
// and rotated expert future. The student (the trained weights) takes both
// views with photometric jitter and blur; an EMA teacher of the same
// network takes the clean unrotated view. The loss is the sum of
//   the hard loss on the unrotated view, the hard loss on the rotated one,
//   the soft loss on the unrotated view: every label y moved toward the
//     teacher's sigmoid, y + clip(sigma(teacher) - y, -delta, delta), and
//     the expert's future toward the teacher's pick, clipped per value at
//     soft_imitation_clip_m,
//   and, with a refinement stage, its hard loss over the student's own
//     top-k candidates (GTRS-Aug's selection formula) of either view.
// After each optimiser step the teacher moves toward the student:
// teacher = m * teacher + (1 - m) * student, m = EmaMomentum(epoch).

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/image.h"
#include "metrics/metric_table.h"
#include "planner/gtrs/scorer.h"

namespace gtrs::planner {

struct LossWeights {
  double nc = 3.0, dac = 3.0, ddc = 1.0, tlc = 3.0, ep = 2.0, ttc = 4.0, lk = 2.0, hc = 1.0;
  double imitation = 1.0;
  double imitation_temperature = 0.5;  // m^2
  double bev = 1.0;                    // the BEV head's cross-entropy (a scorer with one)
};
// Every loss weight by its key (the sub-metrics' keys from metrics::kMetrics,
// in the scorer's head order, then imitation's): what a training config
// reads and a checkpoint records.
struct LossWeightField {
  const char* key;
  double LossWeights::*field;
};
inline constexpr std::array<LossWeightField, 11> kLossWeightFields = {{
    {metrics::Info(metrics::Metric::kNc).key, &LossWeights::nc},
    {metrics::Info(metrics::Metric::kDac).key, &LossWeights::dac},
    {metrics::Info(metrics::Metric::kDdc).key, &LossWeights::ddc},
    {metrics::Info(metrics::Metric::kTlc).key, &LossWeights::tlc},
    {metrics::Info(metrics::Metric::kEp).key, &LossWeights::ep},
    {metrics::Info(metrics::Metric::kTtc).key, &LossWeights::ttc},
    {metrics::Info(metrics::Metric::kLk).key, &LossWeights::lk},
    {metrics::Info(metrics::Metric::kHc).key, &LossWeights::hc},
    {"imitation", &LossWeights::imitation},
    {"imitation_temperature", &LossWeights::imitation_temperature},
    {"bev", &LossWeights::bev},
}};
static_assert(kLossWeightFields.size() == kNumMetrics + 3,
              "one weight per scorer head, then imitation's two and the BEV head's");
// JSON by the keys above; absent keys keep their defaults.
inline void to_json(nlohmann::json& j, const LossWeights& w) {
  j = nlohmann::json::object();
  for (const LossWeightField& f : kLossWeightFields) j[f.key] = w.*f.field;
}
inline void from_json(const nlohmann::json& j, LossWeights& w) {
  for (const LossWeightField& f : kLossWeightFields) w.*f.field = j.value(f.key, w.*f.field);
}

struct TrainConfig {
  double learning_rate = 1e-3;
  double weight_decay = 1e-4;
  double keep_fraction = 0.5;  // vocabulary dropout
  // The kept candidates attend in strided blocks of about this many
  // (Scorer::Score); 0: all kept candidates attend to each other. Lets a
  // step keep half of V_XL (8192) in the memory and time of 8 x 1024.
  int candidate_block = 0;
  uint64_t seed = 0;
  int threads = 2;
  LossWeights loss_weights;
  // Ego-status dropout, against the ego-status shortcut (Li et al., "Is Ego
  // Status All You Need for Open-Loop End-to-End Autonomous Driving?"): each
  // frame of a step has its velocity and acceleration zeroed with this
  // probability (seeded by seed and step); the driving command stays.
  double status_dropout = 0.0;
  // GTRS-Aug's training (see above); needs rotated views in the batch.
  bool ema_teacher = false;
  double soft_label_delta = 0.15;
  double soft_imitation_clip_m = 1.0;
  bool photometric = true;  // with ema_teacher: jitter and blur the student's views
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TrainConfig, learning_rate, weight_decay,
                                                keep_fraction, candidate_block, seed, threads,
                                                loss_weights, status_dropout, ema_teacher,
                                                soft_label_delta, soft_imitation_clip_m,
                                                photometric)

// B frames over one candidate set: images B x 3 x H x W (float CHW in
// [0, 1]), status B x 8 (StatusVector), candidates N x 120, labels
// B x N x 8 (dataset label order), future B x 8 x 3 (the expert's poses at
// 0.5 ... 4.0 s).
struct TrainBatch {
  int frames = 0, candidates = 0;
  std::vector<float> images, status, candidate_poses, labels, future;
  std::vector<int64_t> bev;  // B x bev_size^2 BEV classes (BevTarget), for a scorer with a BEV head
  // GTRS-Aug: one rotated view per frame, its labels (B x N x 8) and the
  // expert's future in its frame (B x 8 x 3); empty otherwise.
  std::vector<float> rotated_images, rotated_labels, rotated_future;
};

// GTRS-Aug's EMA momentum in epoch `epoch` (from 0): 0.992, 0.994, 0.996,
// then 0.998, as NVlabs/GTRS steps it per epoch.
double EmaMomentum(int64_t epoch);
// The soft labels: y + clip(p - y, -delta, delta) per value (p the
// teacher's probabilities, the same size as y).
std::vector<float> SoftLabels(const std::vector<float>& labels, const std::vector<float>& teacher,
                              double delta);
// The soft imitation target: the expert's future moved toward the
// teacher's pick, future + clip(pick - future, -clip_m, clip_m) per value.
std::vector<float> SoftFuture(const std::vector<float>& future, const std::vector<float>& pick,
                              double clip_m);
// The student's photometric augmentation of one frame in one step.
struct Photometric {
  double brightness = 1.0, contrast = 1.0;  // factors, each in [0.8, 1.2]
  double blur_sigma = 0.0;                  // px; 0 (half the frames): no blur, else [0.5, 1.5]
};
// Seeded by (seed, step), in its own stream; `frames` draws.
std::vector<Photometric> PhotometricDraws(int frames, uint64_t seed, int64_t step);

// The BEV head's target: the raster cut into size x size cells, each the
// highest class id among its pixels (objects and the ego outrank the road
// under them, so a car a few pixels wide keeps its cell), rows top first.
std::vector<int64_t> BevTarget(const core::LabelImage& bev, int size);

// `keep` distinct indices of [0, n), sorted, for training step `step` of a
// run seeded `seed`: the same for a (seed, step) whatever else happens.
std::vector<int> DropoutIndices(int n, int keep, uint64_t seed, int64_t step);
// The batch restricted to the candidates at `indices` (labels gathered too).
TrainBatch GatherCandidates(const TrainBatch& batch, const std::vector<int>& indices);
// Which of `frames` frames of training step `step` lose their ego status
// (each with probability p), the same for a (seed, step) whatever else happens.
std::vector<bool> StatusDropoutFrames(int frames, double p, uint64_t seed, int64_t step);
// Zeroes the velocity and acceleration (status entries 4..7) of the marked frames.
void DropStatus(TrainBatch& batch, const std::vector<bool>& frames);

struct StepLosses {
  double total = 0.0, imitation = 0.0;
  double bev = 0.0;  // 0 without a BEV head
  // GTRS-Aug: the rotated view's, the soft and the refinement stage's losses (all in total).
  double rotated = 0.0, soft = 0.0, refine = 0.0;
  double metric[kNumMetrics] = {0, 0, 0, 0, 0, 0, 0, 0};
};

class Trainer {
 public:
  Trainer(Scorer& scorer, const TrainConfig& config);
  ~Trainer();
  // One optimiser step on the batch, after vocabulary dropout (with an EMA
  // teacher, then the teacher's update).
  StepLosses Step(const TrainBatch& batch);
  // The epoch the next steps belong to (the EMA momentum follows it).
  void SetEpoch(int64_t epoch) { epoch_ = epoch; }
  // The EMA teacher (ema_teacher only; nullptr otherwise).
  Scorer* teacher() const;
  // The losses on the batch without dropout or an update.
  StepLosses Evaluate(const TrainBatch& batch) const;
  int64_t steps() const { return steps_; }
  // The optimiser's state and the step count, for resuming a run (the
  // weights go with Scorer::Save).
  void SaveState(const std::string& path) const;
  void LoadState(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  TrainConfig config_;
  int64_t steps_ = 0;
  int64_t epoch_ = 0;
};

}  // namespace gtrs::planner

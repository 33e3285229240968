#include "planner/gtrs/training.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/error.h"
#include "core/random.h"
#include "planner/gtrs/scorer_net.h"

namespace gtrs::planner {

namespace {

constexpr int kPoseValues = 120;

struct Tensors {
  torch::Tensor images, status, candidates, labels, future;
  torch::Tensor bev;  // B, G, G class ids; undefined without a BEV head
};

Tensors ToTensors(const TrainBatch& b, const ScorerConfig& c) {
  core::Require(b.frames > 0 && b.candidates > 0, "train batch", "empty batch");
  const int64_t B = b.frames, N = b.candidates;
  core::Require(b.images.size() == static_cast<size_t>(B) * 3 * c.image_height * c.image_width,
                "train batch", "images do not match the scorer's image size");
  core::Require(b.status.size() == static_cast<size_t>(B) * 8 &&
                    b.future.size() == static_cast<size_t>(B) * 24 &&
                    b.candidate_poses.size() == static_cast<size_t>(N) * kPoseValues &&
                    b.labels.size() == static_cast<size_t>(B) * N * kNumMetrics,
                "train batch", "status, future, candidates or labels have the wrong size");
  auto blob = [](const std::vector<float>& v, std::vector<int64_t> shape) {
    return torch::from_blob(const_cast<float*>(v.data()), shape).clone();
  };
  Tensors t;
  t.images = blob(b.images, {B, 3, c.image_height, c.image_width});
  t.status = blob(b.status, {B, 8});
  t.candidates = blob(b.candidate_poses, {1, N, kPoseValues}).expand({B, N, kPoseValues});
  t.labels = blob(b.labels, {B, N, kNumMetrics});
  t.future = blob(b.future, {B, 8, 3});
  if (c.bev_head) {
    const int64_t G = c.bev_size;
    core::Require(b.bev.size() == static_cast<size_t>(B * G * G), "train batch",
                  "a scorer with a BEV head needs " + std::to_string(G) + " x " +
                      std::to_string(G) + " BEV targets per frame");
    t.bev = torch::from_blob(const_cast<int64_t*>(b.bev.data()), {B, G, G}, torch::kLong).clone();
  }
  return t;
}

std::pair<torch::Tensor, StepLosses> Losses(ScorerNet& net, const Tensors& t,
                                            const TrainConfig& config, bool hc) {
  const LossWeights& w = config.loss_weights;
  const torch::Tensor memory = net->encode(t.images);
  const torch::Tensor logits =
      ScoreInBlocks(t.candidates.size(1), config.candidate_block, [&](const torch::Tensor& index) {
        return net->decode(memory, t.status, t.candidates.index_select(1, index));
      });  // B, N, 9
  StepLosses out;
  double weights[kNumMetrics];
  for (int m = 0; m < kNumMetrics; ++m)
    weights[m] = w.*kLossWeightFields[static_cast<size_t>(m)].field;
  torch::Tensor total = torch::zeros({});
  for (int m = 0; m < kNumMetrics; ++m) {
    if (m == kHc && !hc) continue;
    torch::Tensor target = t.labels.select(2, m);
    // NC and DDC: 0.5 (an at-fault-free but penalised outcome) counts as failed.
    if (m == kNc || m == kDdc) target = (target > 0.75).to(torch::kFloat);
    const torch::Tensor l = torch::binary_cross_entropy_with_logits(logits.select(2, m), target);
    out.metric[m] = l.item<double>();
    total = total + weights[m] * l;
  }
  // Imitation: the candidates' (x, y) at 0.5, 1.0, ... 4.0 s against the expert's.
  const torch::Tensor idx = torch::arange(4, 40, 5, torch::kLong);
  const torch::Tensor poses = t.candidates.view({t.candidates.size(0), t.candidates.size(1), 40, 3})
                                  .index_select(2, idx)
                                  .slice(3, 0, 2);                // B, N, 8, 2
  const torch::Tensor gt = t.future.slice(2, 0, 2).unsqueeze(1);  // B, 1, 8, 2
  const torch::Tensor err = (poses - gt).pow(2).sum({2, 3});      // B, N
  const torch::Tensor soft = torch::softmax(-err / w.imitation_temperature, 1);
  const torch::Tensor imi = -(soft * torch::log_softmax(logits.select(2, 8), 1)).sum(1).mean();
  out.imitation = imi.item<double>();
  total = total + w.imitation * imi;
  if (t.bev.defined()) {
    // Cross-entropy over every cell: (B, C, G, G) as (B G G, C) rows.
    const torch::Tensor cells = net->bev(memory).permute({0, 2, 3, 1}).reshape({-1, kBevClasses});
    const torch::Tensor bev = torch::nll_loss(torch::log_softmax(cells, 1), t.bev.reshape({-1}));
    out.bev = bev.item<double>();
    total = total + w.bev * bev;
  }
  out.total = total.item<double>();
  return {total, out};
}

}  // namespace

std::vector<int> DropoutIndices(int n, int keep, uint64_t seed, int64_t step) {
  core::Require(n > 0 && keep > 0 && keep <= n, "vocabulary dropout",
                "keep " + std::to_string(keep) + " of " + std::to_string(n) + " candidates");
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  std::mt19937_64 rng(core::SplitMix64(seed ^ core::SplitMix64(static_cast<uint64_t>(step))));
  // Partial Fisher-Yates with our own bounded draws (std distributions differ across libraries).
  for (int i = 0; i < keep; ++i) {
    const uint64_t span = static_cast<uint64_t>(n - i);
    const int j = i + static_cast<int>(rng() % span);
    std::swap(all[i], all[j]);
  }
  all.resize(keep);
  std::sort(all.begin(), all.end());
  return all;
}

TrainBatch GatherCandidates(const TrainBatch& b, const std::vector<int>& indices) {
  TrainBatch out = b;
  out.candidates = static_cast<int>(indices.size());
  out.candidate_poses.clear();
  out.labels.clear();
  for (int i : indices) {
    core::Require(i >= 0 && i < b.candidates, "vocabulary dropout", "index out of range");
    out.candidate_poses.insert(
        out.candidate_poses.end(), b.candidate_poses.begin() + static_cast<size_t>(i) * kPoseValues,
        b.candidate_poses.begin() + static_cast<size_t>(i + 1) * kPoseValues);
  }
  for (int f = 0; f < b.frames; ++f)
    for (int i : indices) {
      const size_t at = (static_cast<size_t>(f) * b.candidates + i) * kNumMetrics;
      out.labels.insert(out.labels.end(), b.labels.begin() + at,
                        b.labels.begin() + at + kNumMetrics);
    }
  return out;
}

std::vector<int64_t> BevTarget(const core::LabelImage& bev, int size) {
  core::Require(size >= 1 && bev.width >= size && bev.height >= size, "BEV target",
                "a " + std::to_string(bev.width) + " x " + std::to_string(bev.height) +
                    " raster cannot give " + std::to_string(size) + " x " + std::to_string(size) +
                    " cells");
  std::vector<int64_t> out(static_cast<size_t>(size) * size, 0);
  for (int y = 0; y < bev.height; ++y) {
    const int row = static_cast<int>(static_cast<int64_t>(y) * size / bev.height);
    for (int x = 0; x < bev.width; ++x) {
      const int col = static_cast<int>(static_cast<int64_t>(x) * size / bev.width);
      const uint8_t label = bev.at(x, y);
      core::Require(label < kBevClasses, "BEV target",
                    "class " + std::to_string(label) + " at (" + std::to_string(x) + ", " +
                        std::to_string(y) + ") is not one of the " + std::to_string(kBevClasses) +
                        " BEV classes");
      int64_t& cell = out[static_cast<size_t>(row) * size + col];
      cell = std::max<int64_t>(cell, label);
    }
  }
  return out;
}

std::vector<bool> StatusDropoutFrames(int frames, double p, uint64_t seed, int64_t step) {
  core::Require(frames >= 0 && p >= 0.0 && p <= 1.0, "status dropout",
                "probability must be in [0, 1], got " + std::to_string(p));
  // Its own stream, apart from the vocabulary dropout's draws of the same step.
  std::mt19937_64 rng((seed ^ 0x5DEECE66Dull) * 0x9E3779B97F4A7C15ull +
                      static_cast<uint64_t>(step) * 2 + 1);
  std::vector<bool> out(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f)
    out[static_cast<size_t>(f)] = static_cast<double>(rng() >> 11) * 0x1.0p-53 < p;
  return out;
}

void DropStatus(TrainBatch& batch, const std::vector<bool>& frames) {
  core::Require(frames.size() == static_cast<size_t>(batch.frames) &&
                    batch.status.size() == static_cast<size_t>(batch.frames) * 8,
                "status dropout", "one mark per frame and 8 status values per frame");
  for (int f = 0; f < batch.frames; ++f)
    if (frames[static_cast<size_t>(f)])
      for (int k = 4; k < 8; ++k) batch.status[static_cast<size_t>(f) * 8 + k] = 0.0f;
}

struct Trainer::Impl {
  Scorer* scorer;
  std::unique_ptr<torch::optim::AdamW> optimizer;
};

Trainer::Trainer(Scorer& scorer, const TrainConfig& config)
    : impl_(std::make_unique<Impl>()), config_(config) {
  core::Require(config.keep_fraction > 0.0 && config.keep_fraction <= 1.0, "train config",
                "keep_fraction must be in (0, 1]");
  core::Require(config.candidate_block >= 0, "train config",
                "candidate_block must be 0 (no blocks) or a size");
  core::Require(config.status_dropout >= 0.0 && config.status_dropout <= 1.0, "train config",
                "status_dropout must be in [0, 1]");
  ConfigureRuntime(config.threads);
  impl_->scorer = &scorer;
  impl_->optimizer = std::make_unique<torch::optim::AdamW>(
      scorer.impl().net->parameters(),
      torch::optim::AdamWOptions(config.learning_rate).weight_decay(config.weight_decay));
}

Trainer::~Trainer() = default;

StepLosses Trainer::Step(const TrainBatch& batch) {
  const int keep =
      std::max(1, static_cast<int>(std::lround(batch.candidates * config_.keep_fraction)));
  TrainBatch kept =
      GatherCandidates(batch, DropoutIndices(batch.candidates, keep, config_.seed, steps_));
  if (config_.status_dropout > 0.0)
    DropStatus(kept,
               StatusDropoutFrames(kept.frames, config_.status_dropout, config_.seed, steps_));
  ScorerNet& net = impl_->scorer->impl().net;
  net->train();
  const Tensors t = ToTensors(kept, impl_->scorer->config());
  impl_->optimizer->zero_grad();
  auto [loss, parts] = Losses(net, t, config_, impl_->scorer->config().hc_head);
  loss.backward();
  impl_->optimizer->step();
  impl_->scorer->impl().ForgetTokens();
  ++steps_;
  return parts;
}

void Trainer::SaveState(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  impl_->optimizer->save(archive);
  archive.write("steps", c10::IValue(steps_));
  archive.save_to(path);
}

void Trainer::LoadState(const std::string& path) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
    impl_->optimizer->load(archive);
    c10::IValue steps;
    archive.read("steps", steps);
    steps_ = steps.toInt();
  } catch (const c10::Error& e) {
    throw core::InputError(
        path, std::string("not a readable optimiser state: ") + e.what_without_backtrace());
  }
}

StepLosses Trainer::Evaluate(const TrainBatch& batch) const {
  torch::NoGradGuard no_grad;
  ScorerNet& net = impl_->scorer->impl().net;
  net->eval();
  return Losses(net, ToTensors(batch, impl_->scorer->config()), config_,
                impl_->scorer->config().hc_head)
      .second;
}

}  // namespace gtrs::planner

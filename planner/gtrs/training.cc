#include "planner/gtrs/training.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/error.h"
#include "core/random.h"
#include "planner/gtrs/scorer_net.h"
#include "planner/gtrs/selection.h"

namespace gtrs::planner {

namespace {

constexpr int kPoseValues = 120;

struct Tensors {
  torch::Tensor images, status, candidates, labels, future;
  torch::Tensor bev;  // B, G, G class ids; undefined without a BEV head
  torch::Tensor rotated_images, rotated_labels, rotated_future;  // GTRS-Aug only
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
  if (!b.rotated_images.empty()) {
    core::Require(b.rotated_images.size() == b.images.size() &&
                      b.rotated_labels.size() == b.labels.size() &&
                      b.rotated_future.size() == b.future.size(),
                  "train batch", "the rotated views, labels or futures have the wrong size");
    t.rotated_images = blob(b.rotated_images, {B, 3, c.image_height, c.image_width});
    t.rotated_labels = blob(b.rotated_labels, {B, N, kNumMetrics});
    t.rotated_future = blob(b.rotated_future, {B, 8, 3});
  }
  return t;
}

// NC and DDC: 0.5 (an at-fault-free but penalised outcome) counts as failed.
torch::Tensor MetricTargets(const torch::Tensor& labels) {
  std::vector<torch::Tensor> cols;
  for (int m = 0; m < kNumMetrics; ++m) {
    torch::Tensor t = labels.select(2, m);
    if (m == kNc || m == kDdc) t = (t > 0.75).to(torch::kFloat);
    cols.push_back(t);
  }
  return torch::stack(cols, 2);
}

// The weighted metric BCEs and the imitation loss of logits (B, N, 9)
// against targets (B, N, 8, already MetricTargets), for candidates
// (B, N, 120) and the expert's future (B, 8, 3). With `parts`, the
// per-term values are written there.
torch::Tensor TargetLoss(const torch::Tensor& logits, const torch::Tensor& targets,
                         const torch::Tensor& candidates, const torch::Tensor& future,
                         const TrainConfig& config, bool hc, StepLosses* parts) {
  const LossWeights& w = config.loss_weights;
  torch::Tensor total = torch::zeros({});
  for (int m = 0; m < kNumMetrics; ++m) {
    if (m == kHc && !hc) continue;
    const torch::Tensor l =
        torch::binary_cross_entropy_with_logits(logits.select(2, m), targets.select(2, m));
    if (parts) parts->metric[m] = l.item<double>();
    total = total + w.*kLossWeightFields[static_cast<size_t>(m)].field * l;
  }
  // Imitation: the candidates' (x, y) at 0.5, 1.0, ... 4.0 s against the expert's.
  const torch::Tensor idx = torch::arange(4, 40, 5, torch::kLong);
  const torch::Tensor poses = candidates.view({candidates.size(0), candidates.size(1), 40, 3})
                                  .index_select(2, idx)
                                  .slice(3, 0, 2);              // B, N, 8, 2
  const torch::Tensor gt = future.slice(2, 0, 2).unsqueeze(1);  // B, 1, 8, 2
  const torch::Tensor err = (poses - gt).pow(2).sum({2, 3});    // B, N
  const torch::Tensor soft = torch::softmax(-err / w.imitation_temperature, 1);
  const torch::Tensor imi = -(soft * torch::log_softmax(logits.select(2, 8), 1)).sum(1).mean();
  if (parts) parts->imitation = imi.item<double>();
  return total + w.imitation * imi;
}

// The first stage on every candidate: logits (B, N, 9), and with
// `features` the candidates' features (B, N, d) too.
torch::Tensor FirstStage(ScorerNet& net, const torch::Tensor& memory, const torch::Tensor& status,
                         const torch::Tensor& candidates, int block, torch::Tensor* features) {
  const torch::Tensor bev = net->scene_bev(memory);
  const torch::Tensor out =
      ScoreInBlocks(candidates.size(1), block, [&](const torch::Tensor& index) {
        const CandidateTokens tokens = net->candidate_tokens(candidates.index_select(1, index));
        return features ? net->decode_with_features(memory, status, tokens, bev)
                        : net->decode_tokens(memory, status, tokens, bev);
      });
  if (!features) return out;
  *features = out.slice(2, 9);
  return out.slice(2, 0, 9);
}

torch::Tensor BevLoss(ScorerNet& net, const torch::Tensor& memory, const torch::Tensor& bev) {
  // Cross-entropy over every cell: (B, C, G, G) as (B G G, C) rows.
  const torch::Tensor cells = net->bev(memory).permute({0, 2, 3, 1}).reshape({-1, kBevClasses});
  return torch::nll_loss(torch::log_softmax(cells, 1), bev.reshape({-1}));
}

std::pair<torch::Tensor, StepLosses> Losses(ScorerNet& net, const Tensors& t,
                                            const TrainConfig& config, bool hc) {
  const torch::Tensor memory = net->encode(t.images);
  const torch::Tensor logits =
      FirstStage(net, memory, t.status, t.candidates, config.candidate_block, nullptr);
  StepLosses out;
  torch::Tensor total =
      TargetLoss(logits, MetricTargets(t.labels), t.candidates, t.future, config, hc, &out);
  if (t.bev.defined()) {
    const torch::Tensor bev = BevLoss(net, memory, t.bev);
    out.bev = bev.item<double>();
    total = total + config.loss_weights.bev * bev;
  }
  out.total = total.item<double>();
  return {total, out};
}

// Per frame of logits (B, N, 9): the GTRS-Aug selection scores' best
// candidate (k = 1) or k best, best first (B, k).
torch::Tensor TopK(const torch::Tensor& logits, int k) {
  const torch::Tensor l = logits.detach().contiguous();
  const int64_t B = l.size(0), N = l.size(1);
  k = static_cast<int>(std::min<int64_t>(k, N));
  std::vector<int64_t> out;
  for (int64_t b = 0; b < B; ++b) {
    ScorerOutput o;
    o.candidates = static_cast<int>(N);
    const float* p = l[b].data_ptr<float>();
    o.logits.assign(p, p + N * 9);
    const std::vector<int> best = TopCandidates(o, SelectionWeights::GtrsAug(), k);
    out.insert(out.end(), best.begin(), best.end());
  }
  return torch::tensor(out, torch::kLong).view({B, k});
}

// x (B, N, ...) gathered per frame at index (B, k) -> (B, k, ...).
torch::Tensor GatherRows(const torch::Tensor& x, const torch::Tensor& index) {
  std::vector<torch::Tensor> rows;
  for (int64_t b = 0; b < x.size(0); ++b) rows.push_back(x[b].index_select(0, index[b]));
  return torch::stack(rows, 0);
}

// The student's views: per frame brightness and contrast about the frame's
// mean, clamped to [0, 1], then a Gaussian blur (5 taps, edges replicated).
torch::Tensor Jitter(const torch::Tensor& images, const std::vector<Photometric>& draws) {
  std::vector<torch::Tensor> out;
  for (int64_t b = 0; b < images.size(0); ++b) {
    const Photometric& d = draws[static_cast<size_t>(b)];
    torch::Tensor x = images[b];
    x = ((x - x.mean()) * d.contrast + x.mean()) * d.brightness;
    x = x.clamp(0.0, 1.0);
    if (d.blur_sigma > 0.0) {
      std::vector<float> taps;
      float sum = 0.0f;
      for (int i = -2; i <= 2; ++i)
        sum += taps.emplace_back(
            static_cast<float>(std::exp(-0.5 * i * i / (d.blur_sigma * d.blur_sigma))));
      for (float& v : taps) v /= sum;
      const torch::Tensor k = torch::tensor(taps);
      namespace F = torch::nn::functional;
      torch::Tensor y =
          F::pad(x.unsqueeze(0), F::PadFuncOptions({2, 2, 2, 2}).mode(torch::kReplicate));
      y = F::conv2d(y, k.view({1, 1, 1, 5}).expand({3, 1, 1, 5}).contiguous(),
                    F::Conv2dFuncOptions().groups(3));
      y = F::conv2d(y, k.view({1, 1, 5, 1}).expand({3, 1, 5, 1}).contiguous(),
                    F::Conv2dFuncOptions().groups(3));
      x = y.squeeze(0);
    }
    out.push_back(x);
  }
  return torch::stack(out, 0);
}

std::vector<float> ToVector(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().contiguous();
  return {c.data_ptr<float>(), c.data_ptr<float>() + c.numel()};
}

torch::Tensor FromVector(const std::vector<float>& v, c10::IntArrayRef shape) {
  return torch::tensor(v).view(shape);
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
  for (int i : indices) {
    core::Require(i >= 0 && i < b.candidates, "vocabulary dropout", "index out of range");
    out.candidate_poses.insert(
        out.candidate_poses.end(), b.candidate_poses.begin() + static_cast<size_t>(i) * kPoseValues,
        b.candidate_poses.begin() + static_cast<size_t>(i + 1) * kPoseValues);
  }
  auto gather = [&](const std::vector<float>& from, std::vector<float>& to) {
    to.clear();
    for (int f = 0; f < b.frames; ++f)
      for (int i : indices) {
        const size_t at = (static_cast<size_t>(f) * b.candidates + i) * kNumMetrics;
        to.insert(to.end(), from.begin() + at, from.begin() + at + kNumMetrics);
      }
  };
  gather(b.labels, out.labels);
  if (!b.rotated_labels.empty()) gather(b.rotated_labels, out.rotated_labels);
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

double EmaMomentum(int64_t epoch) {
  core::Require(epoch >= 0, "EMA momentum", "epoch must not be negative");
  return epoch < 3 ? 0.992 + 0.002 * static_cast<double>(epoch) : 0.998;
}

std::vector<float> SoftLabels(const std::vector<float>& labels, const std::vector<float>& teacher,
                              double delta) {
  core::Require(labels.size() == teacher.size() && delta >= 0.0, "soft labels",
                "one teacher probability per label and delta >= 0");
  std::vector<float> out(labels.size());
  const float d = static_cast<float>(delta);
  for (size_t i = 0; i < labels.size(); ++i)
    out[i] = labels[i] + std::clamp(teacher[i] - labels[i], -d, d);
  return out;
}

std::vector<float> SoftFuture(const std::vector<float>& future, const std::vector<float>& pick,
                              double clip_m) {
  // The same arithmetic per value.
  return SoftLabels(future, pick, clip_m);
}

std::vector<Photometric> PhotometricDraws(int frames, uint64_t seed, int64_t step) {
  core::Require(frames >= 0, "photometric draws", "frames must not be negative");
  std::mt19937_64 rng((seed ^ 0xA5A5F00DCAFEull) * 0xD1B54A32D192ED03ull +
                      static_cast<uint64_t>(step) * 2 + 1);
  auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<Photometric> out(static_cast<size_t>(frames));
  for (Photometric& p : out) {
    p.brightness = 0.8 + 0.4 * uniform();
    p.contrast = 0.8 + 0.4 * uniform();
    const double blur = uniform(), sigma = 0.5 + uniform();
    p.blur_sigma = blur < 0.5 ? 0.0 : sigma;
  }
  return out;
}

struct Trainer::Impl {
  Scorer* scorer;
  std::unique_ptr<torch::optim::AdamW> optimizer;
  std::unique_ptr<Scorer> teacher;  // ema_teacher only
};

Scorer* Trainer::teacher() const { return impl_->teacher.get(); }

namespace {

// GTRS-Aug's step loss (training.h): the student on both views (jittered),
// the teacher on the clean unrotated one.
std::pair<torch::Tensor, StepLosses> AugLosses(ScorerNet& net, ScorerNet& teacher, const Tensors& t,
                                               const TrainConfig& config, const ScorerConfig& sc,
                                               int64_t step) {
  core::Require(t.rotated_images.defined(), "GTRS-Aug training",
                "the batch has no rotated views (a dataset collected with --rotations and "
                "train.rotated_views)");
  const int64_t B = t.images.size(0);
  StepLosses out;
  // The teacher's scores and picks on the clean view.
  torch::Tensor teacher_logits;
  {
    torch::NoGradGuard no_grad;
    teacher->eval();
    teacher_logits = FirstStage(teacher, teacher->encode(t.images), t.status, t.candidates,
                                config.candidate_block, nullptr);
  }
  // The student: both views in one batch of 2B.
  torch::Tensor images = torch::cat({t.images, t.rotated_images}, 0);
  if (config.photometric)
    images = Jitter(images, PhotometricDraws(static_cast<int>(2 * B), config.seed, step));
  const torch::Tensor status = torch::cat({t.status, t.status}, 0);
  const torch::Tensor cands = torch::cat({t.candidates, t.candidates}, 0);
  const torch::Tensor memory = net->encode(images);
  torch::Tensor features;
  const torch::Tensor logits = FirstStage(net, memory, status, cands, config.candidate_block,
                                          sc.refine_layers > 0 ? &features : nullptr);
  const torch::Tensor labels = MetricTargets(torch::cat({t.labels, t.rotated_labels}, 0));
  const torch::Tensor future = torch::cat({t.future, t.rotated_future}, 0);
  const bool hc = sc.hc_head;
  auto half = [&](const torch::Tensor& x, int h) { return x.slice(0, h * B, (h + 1) * B); };
  torch::Tensor total =
      TargetLoss(half(logits, 0), half(labels, 0), t.candidates, half(future, 0), config, hc, &out);
  StepLosses rotated;
  const torch::Tensor rot = TargetLoss(half(logits, 1), half(labels, 1), t.candidates,
                                       half(future, 1), config, hc, &rotated);
  out.rotated = rot.item<double>();
  total = total + rot;
  // Soft targets from the teacher, for the unrotated view.
  const torch::Tensor soft_labels =
      FromVector(SoftLabels(ToVector(half(labels, 0)),
                            ToVector(torch::sigmoid(teacher_logits).slice(2, 0, kNumMetrics)),
                            config.soft_label_delta),
                 half(labels, 0).sizes());
  const torch::Tensor picks = TopK(teacher_logits, 1);  // B, 1
  const torch::Tensor idx = torch::arange(4, 40, 5, torch::kLong);
  const torch::Tensor pick_poses =
      GatherRows(t.candidates, picks).view({B, 40, 3}).index_select(1, idx);  // B, 8, 3
  const torch::Tensor soft_future =
      FromVector(SoftFuture(ToVector(t.future), ToVector(pick_poses), config.soft_imitation_clip_m),
                 t.future.sizes());
  const torch::Tensor soft =
      TargetLoss(half(logits, 0), soft_labels, t.candidates, soft_future, config, hc, nullptr);
  out.soft = soft.item<double>();
  total = total + soft;
  if (sc.refine_layers > 0) {
    // The student's own top-k of each view, re-scored from their features.
    const torch::Tensor top = TopK(logits, sc.refine_topk);                     // 2B, k
    const torch::Tensor chosen = GatherRows(features, top).permute({1, 0, 2});  // k, 2B, d
    const torch::Tensor refined = net->refine(memory, chosen);                  // 2B, k, 9
    const torch::Tensor top_labels = GatherRows(labels, top);
    const torch::Tensor top_cands = GatherRows(cands, top);
    const torch::Tensor ref = TargetLoss(half(refined, 0), half(top_labels, 0), half(top_cands, 0),
                                         half(future, 0), config, hc, nullptr) +
                              TargetLoss(half(refined, 1), half(top_labels, 1), half(top_cands, 1),
                                         half(future, 1), config, hc, nullptr);
    out.refine = ref.item<double>();
    total = total + ref;
  }
  if (t.bev.defined()) {
    const torch::Tensor bev = BevLoss(net, memory.slice(1, 0, B), t.bev);
    out.bev = bev.item<double>();
    total = total + config.loss_weights.bev * bev;
  }
  out.total = total.item<double>();
  return {total, out};
}

// teacher = m * teacher + (1 - m) * student, parameter by parameter.
void EmaUpdate(ScorerNet& teacher, ScorerNet& student, double m) {
  torch::NoGradGuard no_grad;
  const auto t = teacher->parameters(), s = student->parameters();
  for (size_t i = 0; i < t.size(); ++i) t[i].mul_(m).add_(s[i], 1.0 - m);
}

}  // namespace

Trainer::Trainer(Scorer& scorer, const TrainConfig& config)
    : impl_(std::make_unique<Impl>()), config_(config) {
  core::Require(config.keep_fraction > 0.0 && config.keep_fraction <= 1.0, "train config",
                "keep_fraction must be in (0, 1]");
  core::Require(config.candidate_block >= 0, "train config",
                "candidate_block must be 0 (no blocks) or a size");
  core::Require(config.status_dropout >= 0.0 && config.status_dropout <= 1.0, "train config",
                "status_dropout must be in [0, 1]");
  core::Require(config.soft_label_delta >= 0.0 && config.soft_imitation_clip_m >= 0.0,
                "train config", "soft_label_delta and soft_imitation_clip_m must be >= 0");
  ConfigureRuntime(config.threads);
  impl_->scorer = &scorer;
  if (config.ema_teacher) {
    core::Require(!scorer.is_torchscript(), "train config", "a TorchScript scorer does not train");
    // The teacher starts as the student.
    impl_->teacher = std::make_unique<Scorer>(scorer.config());
    torch::NoGradGuard no_grad;
    const auto t = impl_->teacher->impl().net->parameters();
    const auto s = scorer.impl().net->parameters();
    for (size_t i = 0; i < t.size(); ++i) t[i].copy_(s[i]);
  }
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
  auto [loss, parts] = impl_->teacher ? AugLosses(net, impl_->teacher->impl().net, t, config_,
                                                  impl_->scorer->config(), steps_)
                                      : Losses(net, t, config_, impl_->scorer->config().hc_head);
  loss.backward();
  impl_->optimizer->step();
  impl_->scorer->impl().ForgetTokens();
  if (impl_->teacher) {
    EmaUpdate(impl_->teacher->impl().net, net, EmaMomentum(epoch_));
    impl_->teacher->impl().ForgetTokens();
  }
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

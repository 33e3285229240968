#include "planner/gtrs/scorer.h"

#include <dlfcn.h>
#include <malloc.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "planner/gtrs/scorer_net.h"

namespace gtrs::planner {

namespace {

constexpr int kPoseValues = 120;

torch::nn::Sequential Mlp(const std::vector<int64_t>& sizes) {
  torch::nn::Sequential s;
  for (size_t i = 0; i + 1 < sizes.size(); ++i) {
    s->push_back(torch::nn::Linear(sizes[i], sizes[i + 1]));
    if (i + 2 < sizes.size()) s->push_back(torch::nn::ReLU());
  }
  return s;
}

}  // namespace

torch::nn::Sequential StridedCnn(const std::vector<int>& channels, bool norm) {
  torch::nn::Sequential cnn;
  int64_t in = 3;
  for (int ch : channels) {
    cnn->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(in, ch, 3).stride(2).padding(1)));
    if (norm)
      cnn->push_back(torch::nn::GroupNorm(torch::nn::GroupNormOptions(std::min(8, ch), ch)));
    cnn->push_back(torch::nn::ReLU());
    in = ch;
  }
  return cnn;
}

namespace {

void CheckConfig(const ScorerConfig& c) {
  core::Require(c.image_width >= 16 && c.image_height >= 16, "scorer config",
                "image must be at least 16 x 16");
  core::Require(!c.cnn_channels.empty(), "scorer config", "cnn_channels must not be empty");
  core::Require(c.d_model > 0 && c.heads > 0 && c.d_model % c.heads == 0, "scorer config",
                "d_model must be a positive multiple of heads");
  const int stride = 1 << c.cnn_channels.size();
  core::Require(c.image_width % stride == 0 && c.image_height % stride == 0, "scorer config",
                "image size must be a multiple of 2^(CNN stages) = " + std::to_string(stride));
  core::Require(!c.bev_head || (c.bev_size >= 1 && c.bev_size <= 64), "scorer config",
                "bev_size must be in [1, 64], got " + std::to_string(c.bev_size));
  core::Require(!c.bev_path || c.bev_head, "scorer config",
                "bev_path samples the BEV head's raster: it needs bev_head");
  core::Require(c.refine_layers >= 0 && (c.refine_layers == 0 || c.refine_topk >= 1),
                "scorer config", "refine_layers must be >= 0 and refine_topk >= 1");
}

torch::nn::TransformerDecoder Decoder(const ScorerConfig& c, int layers) {
  return torch::nn::TransformerDecoder(torch::nn::TransformerDecoderOptions(
      torch::nn::TransformerDecoderLayer(
          torch::nn::TransformerDecoderLayerOptions(c.d_model, c.heads)
              .dim_feedforward(c.ffn)
              .dropout(0.0)),
      layers));
}

// One head per metric, then the imitation head.
torch::nn::ModuleList Heads(const ScorerConfig& c) {
  torch::nn::ModuleList heads;
  for (int m = 0; m < kNumMetrics; ++m) heads->push_back(Mlp({c.d_model, c.head_hidden, 1}));
  heads->push_back(Mlp({c.d_model, c.head_hidden, c.head_hidden, 1}));
  return heads;
}

}  // namespace

void ConfigureRuntime(int threads) {
  using SetBlasThreads = void (*)(int);
  if (auto f = reinterpret_cast<SetBlasThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    f(1);
  torch::set_num_threads(std::max(1, threads));
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

std::pair<int, int> FeatureSize(const ScorerConfig& c) {
  const int stride = 1 << c.cnn_channels.size();
  return {c.image_height / stride, c.image_width / stride};
}

std::array<float, 8> StatusVector(int command, double vx, double vy, double ax, double ay) {
  std::array<float, 8> s{};
  s[std::clamp(command, 0, 3)] = 1.0f;
  s[4] = static_cast<float>(vx), s[5] = static_cast<float>(vy), s[6] = static_cast<float>(ax),
  s[7] = static_cast<float>(ay);
  return s;
}

ScorerNetImpl::ScorerNetImpl(const ScorerConfig& c) : config(c) {
  CheckConfig(c);
  torch::manual_seed(c.seed);
  cnn = register_module("cnn", StridedCnn(c.cnn_channels, c.cnn_norm));
  to_d = register_module(
      "to_d", torch::nn::Conv2d(torch::nn::Conv2dOptions(c.cnn_channels.back(), c.d_model, 1)));
  const auto [fh, fw] = FeatureSize(c);
  image_pos = register_parameter("image_pos", torch::randn({fh * fw, 1, c.d_model}) * 0.02);
  status_embed = register_module("status_embed", torch::nn::Linear(8, c.d_model));
  tokenizer = register_module("tokenizer", Mlp({kPoseValues, c.tokenizer_hidden, c.d_model}));
  candidate_attention = register_module(
      "candidate_attention", torch::nn::TransformerEncoderLayer(
                                 torch::nn::TransformerEncoderLayerOptions(c.d_model, c.heads)
                                     .dim_feedforward(c.ffn)
                                     .dropout(0.0)));
  decoder = register_module("decoder", Decoder(c, c.decoder_layers));
  heads = register_module("heads", Heads(c));
  // Registered last, so a scorer without it initialises exactly as before.
  if (c.bev_head) {
    bev_queries = register_parameter("bev_queries",
                                     torch::randn({c.bev_size * c.bev_size, 1, c.d_model}) * 0.02);
    bev_attention = register_module(
        "bev_attention", torch::nn::TransformerDecoderLayer(
                             torch::nn::TransformerDecoderLayerOptions(c.d_model, c.heads)
                                 .dim_feedforward(c.ffn)
                                 .dropout(0.0)));
    bev_classes = register_module("bev_classes", torch::nn::Linear(c.d_model, kBevClasses));
  }
  if (c.refine_layers > 0) {
    refine_decoder = register_module("refine_decoder", Decoder(c, c.refine_layers));
    refine_heads = register_module("refine_heads", Heads(c));
  }
  if (c.bev_path)
    path_embed =
        register_module("path_embed", Mlp({kPathPoses * kBevClasses, c.head_hidden, c.d_model}));
}

torch::Tensor BevGrid(const torch::Tensor& candidates) {
  const int64_t B = candidates.size(0), N = candidates.size(1);
  const int64_t step = 40 / kPathPoses;  // poses at 0.1 s: every 5th, from 0.5 s
  const torch::Tensor poses =
      candidates.view({B, N, 40, 3}).slice(2, step - 1, 40, step);  // B, N, P, 3
  const double half = 0.5 * kBevExtentM;
  return torch::stack({-poses.select(3, 1) / half, -poses.select(3, 0) / half}, 3);
}

torch::Tensor SampleAlongPaths(const torch::Tensor& bev, const torch::Tensor& grid) {
  namespace F = torch::nn::functional;
  return F::grid_sample(bev, grid,
                        F::GridSampleFuncOptions()
                            .mode(torch::kBilinear)
                            .padding_mode(torch::kZeros)
                            .align_corners(false));
}

std::vector<float> SampleBevAlongPaths(const std::vector<float>& bev, int classes, int size,
                                       const std::vector<float>& candidates) {
  core::Require(
      classes >= 1 && size >= 1 && bev.size() == static_cast<size_t>(classes) * size * size,
      "BEV path samples", "the raster must hold classes x size x size values");
  core::Require(!candidates.empty() && candidates.size() % kPoseValues == 0, "BEV path samples",
                "candidates must be N x 40 x 3 values");
  const int64_t n = static_cast<int64_t>(candidates.size() / kPoseValues);
  torch::NoGradGuard no_grad;
  const torch::Tensor raster =
      torch::from_blob(const_cast<float*>(bev.data()), {1, classes, size, size});
  const torch::Tensor cands =
      torch::from_blob(const_cast<float*>(candidates.data()), {1, n, kPoseValues});
  const torch::Tensor out =
      SampleAlongPaths(raster, BevGrid(cands)).permute({0, 2, 3, 1}).contiguous();  // 1, N, P, C
  return {out.data_ptr<float>(), out.data_ptr<float>() + out.numel()};
}

torch::Tensor ScorerNetImpl::scene_bev(const torch::Tensor& memory) {
  if (!config.bev_path) return {};
  return torch::softmax(bev(memory), 1);
}

torch::Tensor ScorerNetImpl::bev(const torch::Tensor& memory) {
  core::Require(config.bev_head, "scorer", "this scorer has no BEV head");
  const int64_t B = memory.size(1), G = config.bev_size;
  const torch::Tensor q = bev_queries.expand({G * G, B, config.d_model});
  const torch::Tensor out = bev_classes->forward(bev_attention->forward(q, memory));  // G*G, B, C
  return out.permute({1, 2, 0}).reshape({B, kBevClasses, G, G});
}

torch::Tensor ScorerNetImpl::forward(const torch::Tensor& images, const torch::Tensor& status,
                                     const torch::Tensor& candidates) {
  return decode(encode(images), status, candidates);
}

torch::Tensor ScorerNetImpl::encode(const torch::Tensor& images) {
  // cnn_norm: pixels centred (mid grey 0) as well as each stage normalised.
  torch::Tensor f = to_d->forward(cnn->forward(config.cnn_norm ? (images - 0.5) * 4.0 : images));
  return f.flatten(2).permute({2, 0, 1}) + image_pos;  // S, B, d
}

torch::Tensor ScorerNetImpl::decode(const torch::Tensor& memory, const torch::Tensor& status,
                                    const torch::Tensor& candidates) {
  return decode_tokens(memory, status, candidate_tokens(candidates), scene_bev(memory));
}

CandidateTokens ScorerNetImpl::candidate_tokens(const torch::Tensor& candidates) {
  torch::Tensor q = tokenizer->forward(candidates).permute({1, 0, 2});  // N, B, d
  return {candidate_attention->forward(q), config.bev_path ? BevGrid(candidates) : torch::Tensor()};
}

namespace {

// (N, B, d) features through a head list -> (B, N, 9); HC's logit is 0 without an HC head.
torch::Tensor ApplyHeads(torch::nn::ModuleList& heads, const torch::Tensor& features, bool hc) {
  std::vector<torch::Tensor> logits;
  for (size_t m = 0; m < heads->size(); ++m) {
    torch::Tensor l = heads[m]->as<torch::nn::Sequential>()->forward(features);  // N, B, 1
    if (m == kHc && !hc) l = torch::zeros_like(l);
    logits.push_back(l);
  }
  return torch::cat(logits, 2).permute({1, 0, 2});
}

}  // namespace

torch::Tensor ScorerNetImpl::features(const torch::Tensor& memory, const torch::Tensor& status,
                                      const CandidateTokens& tokens, const torch::Tensor& bev) {
  torch::Tensor out = decoder->forward(tokens.tokens, memory) +
                      status_embed->forward(status).unsqueeze(0);  // N, B, d
  if (!config.bev_path) return out;
  core::Require(bev.defined() && tokens.grid.defined(), "scorer",
                "a bev_path scorer decodes with the scene's BEV and the candidates' grid");
  const torch::Tensor along = SampleAlongPaths(bev, tokens.grid);  // B, C, N, P
  const int64_t B = along.size(0), N = along.size(2);
  return out + path_embed->forward(along.permute({2, 0, 3, 1}).reshape({N, B, -1}));
}

torch::Tensor ScorerNetImpl::decode_tokens(const torch::Tensor& memory, const torch::Tensor& status,
                                           const CandidateTokens& tokens,
                                           const torch::Tensor& bev) {
  return ApplyHeads(heads, features(memory, status, tokens, bev), config.hc_head);  // B, N, 9
}

torch::Tensor ScorerNetImpl::decode_with_features(const torch::Tensor& memory,
                                                  const torch::Tensor& status,
                                                  const CandidateTokens& tokens,
                                                  const torch::Tensor& bev) {
  const torch::Tensor out = features(memory, status, tokens, bev);
  return torch::cat({ApplyHeads(heads, out, config.hc_head), out.permute({1, 0, 2})}, 2);
}

torch::Tensor ScorerNetImpl::refine(const torch::Tensor& memory, const torch::Tensor& features) {
  core::Require(config.refine_layers > 0, "scorer", "this scorer has no refinement stage");
  return ApplyHeads(refine_heads, refine_decoder->forward(features, memory), config.hc_head);
}

Scorer::Scorer(const ScorerConfig& config) : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  impl_->net = ScorerNet(config);
}
Scorer::~Scorer() = default;
Scorer::Scorer(Scorer&&) noexcept = default;
Scorer& Scorer::operator=(Scorer&&) noexcept = default;

const ScorerConfig& Scorer::config() const { return impl_->config; }

int64_t Scorer::parameter_count() const {
  int64_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

std::vector<float> Scorer::FlatWeights() const {
  std::vector<float> out;
  for (const auto& p : impl_->net->parameters()) {
    const torch::Tensor t = p.detach().contiguous();
    out.insert(out.end(), t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
  }
  return out;
}

ScorerOutput Scorer::Score(const ScorerInput& input, int block) const {
  const ScorerConfig& c = impl_->config;
  const size_t pixels = static_cast<size_t>(3) * c.image_width * c.image_height;
  core::Require(input.image_chw.size() == pixels, "scorer input",
                "image has " + std::to_string(input.image_chw.size()) +
                    " values, the scorer takes 3 x " + std::to_string(c.image_height) + " x " +
                    std::to_string(c.image_width));
  core::Require(!input.candidates.empty() && input.candidates.size() % kPoseValues == 0,
                "scorer input", "candidates must be N x 40 x 3 values");
  const int64_t n = static_cast<int64_t>(input.candidates.size() / kPoseValues);
  torch::NoGradGuard no_grad;
  const torch::Tensor images = torch::from_blob(const_cast<float*>(input.image_chw.data()),
                                                {1, 3, c.image_height, c.image_width});
  const torch::Tensor status = torch::from_blob(const_cast<float*>(input.status.data()), {1, 8});
  const torch::Tensor cands =
      torch::from_blob(const_cast<float*>(input.candidates.data()), {1, n, kPoseValues});
  core::Require(block >= 0, "scorer input", "the candidate block must not be negative");
  if (!impl_->script) impl_->net->eval();
  const torch::Tensor memory = impl_->script ? torch::Tensor() : impl_->net->encode(images);
  const torch::Tensor bev = impl_->script ? torch::Tensor() : impl_->net->scene_bev(memory);
  if (!impl_->script) PrepareCandidates(input.candidates, block);
  size_t call = 0;  // the blocks come in order
  const bool refinable = !impl_->script && c.refine_layers > 0;
  torch::Tensor out = ScoreInBlocks(n, block, [&](const torch::Tensor& index) {
    if (refinable)
      return impl_->net->decode_with_features(memory, status, impl_->tokens.at(call++), bev);
    if (!impl_->script)
      return impl_->net->decode_tokens(memory, status, impl_->tokens.at(call++), bev);
    const torch::Tensor part = cands.index_select(1, index);
    torch::Tensor o;
    try {
      o = impl_->script->forward({images, status, part}).toTensor().to(torch::kFloat);
    } catch (const c10::Error& e) {
      throw core::InputError("torchscript scorer",
                             std::string("forward failed: ") + e.what_without_backtrace());
    }
    core::Require(o.dim() == 3 && o.size(0) == 1 && o.size(1) == part.size(1) && o.size(2) == 9,
                  "torchscript scorer",
                  "forward returned shape " + c10::str(o.sizes()) + ", expected [1, " +
                      std::to_string(part.size(1)) + ", 9]");
    return o;
  });
  if (refinable) {
    impl_->last_memory = memory;
    impl_->last_features = out.slice(2, 9).permute({1, 0, 2});  // N, 1, d
    out = out.slice(2, 0, 9);
  }
  out = out.contiguous();
  ScorerOutput o;
  o.candidates = static_cast<int>(n);
  o.logits.assign(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
  return o;
}

ScorerOutput Scorer::Refine(const std::vector<int>& indices) const {
  core::Require(!impl_->script && impl_->config.refine_layers > 0, "scorer",
                "this scorer has no refinement stage (refine_layers 0)");
  core::Require(impl_->last_features.defined(), "scorer", "Refine before any Score");
  const int64_t n = impl_->last_features.size(0);
  std::vector<int64_t> idx;
  for (int i : indices) {
    core::Require(i >= 0 && i < n, "scorer", "no candidate " + std::to_string(i) + " to refine");
    idx.push_back(i);
  }
  core::Require(!idx.empty(), "scorer", "nothing to refine");
  torch::NoGradGuard no_grad;
  const torch::Tensor chosen =
      impl_->last_features.index_select(0, torch::tensor(idx, torch::kLong));  // K, 1, d
  const torch::Tensor out = impl_->net->refine(impl_->last_memory, chosen).contiguous();
  ScorerOutput o;
  o.candidates = static_cast<int>(idx.size());
  o.logits.assign(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
  return o;
}

void Scorer::PrepareCandidates(const std::vector<float>& candidates, int block) const {
  if (impl_->script || (impl_->token_block == block && impl_->token_candidates == candidates))
    return;
  core::Require(!candidates.empty() && candidates.size() % kPoseValues == 0 && block >= 0,
                "scorer input", "candidates must be N x 40 x 3 values and the block >= 0");
  const int64_t n = static_cast<int64_t>(candidates.size() / kPoseValues);
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  impl_->tokens.clear();
  const torch::Tensor cands =
      torch::from_blob(const_cast<float*>(candidates.data()), {1, n, kPoseValues});
  ScoreInBlocks(n, block, [&](const torch::Tensor& index) {
    impl_->tokens.push_back(impl_->net->candidate_tokens(cands.index_select(1, index)));
    return torch::zeros({1, index.size(0), 9});
  });
  impl_->token_candidates = candidates;
  impl_->token_block = block;
}

torch::Tensor ScoreInBlocks(int64_t n, int block,
                            const std::function<torch::Tensor(const torch::Tensor&)>& part) {
  const int blocks = CandidateBlocks(n, block);
  if (blocks == 1) return part(torch::arange(n, torch::kLong));
  // Block k holds candidates k, k + blocks, k + 2 * blocks, ...: each a
  // spread sample of the set, like the random subset seen in training.
  std::vector<torch::Tensor> order, outs;
  for (int k = 0; k < blocks; ++k) {
    order.push_back(torch::arange(k, n, blocks, torch::kLong));
    outs.push_back(part(order.back()));
  }
  const torch::Tensor inverse = torch::argsort(torch::cat(order));
  return torch::cat(outs, 1).index_select(1, inverse);
}

bool Scorer::is_torchscript() const { return impl_->script != nullptr; }

Scorer Scorer::LoadTorchScript(const std::string& path, int image_width, int image_height) {
  ScorerConfig config;
  config.image_width = image_width;
  config.image_height = image_height;
  config.cnn_channels = {1};  // unused: the module brings its own network
  config.d_model = config.heads = 1;
  config.ffn = config.tokenizer_hidden = config.head_hidden = 1;
  config.decoder_layers = 1;
  Scorer s(config);
  try {
    s.impl_->script = std::make_shared<torch::jit::Module>(torch::jit::load(path));
  } catch (const c10::Error& e) {
    throw core::InputError(
        path, std::string("not a loadable TorchScript module: ") + e.what_without_backtrace());
  }
  s.impl_->script->eval();
  return s;
}

void Scorer::Save(const std::string& path) const {
  core::Require(!impl_->script, path, "a TorchScript scorer is saved by PyTorch, not here");
  SaveArchive(*impl_->net, path, {{"gtrs_scorer_config", nlohmann::json(impl_->config).dump()}},
              "checkpoint");
}

void SaveArchive(const torch::nn::Module& module, const std::string& path,
                 const std::vector<std::pair<std::string, std::string>>& texts,
                 const std::string& what) {
  torch::serialize::OutputArchive archive;
  module.save(archive);
  for (const auto& [key, text] : texts) archive.write(key, c10::IValue(text));
  try {
    archive.save_to(path);
  } catch (const c10::Error& e) {
    throw core::InputError(path, "cannot write the " + what + ": " + e.what_without_backtrace());
  }
}

void OpenArchive(torch::serialize::InputArchive& archive, const std::string& path,
                 const std::string& what) {
  try {
    archive.load_from(path);
  } catch (const c10::Error& e) {
    throw core::InputError(path, "not a readable " + what + ": " + e.what_without_backtrace());
  }
}

std::optional<std::string> ArchiveText(torch::serialize::InputArchive& archive,
                                       const std::string& key) {
  c10::IValue v;
  if (!archive.try_read(key, v) || !v.isString()) return std::nullopt;
  return v.toStringRef();
}

void LoadWeights(torch::nn::Module& module, torch::serialize::InputArchive& archive,
                 const std::string& path) {
  try {
    module.load(archive);
  } catch (const c10::Error& e) {
    throw core::InputError(
        path, std::string("weights do not fit the config: ") + e.what_without_backtrace());
  }
}

Scorer Scorer::Load(const std::string& path) {
  torch::serialize::InputArchive archive;
  OpenArchive(archive, path, "scorer checkpoint");
  const std::optional<std::string> text = ArchiveText(archive, "gtrs_scorer_config");
  core::Require(text.has_value(), path, "checkpoint has no scorer config");
  ScorerConfig config;
  try {
    config = nlohmann::json::parse(*text).get<ScorerConfig>();
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(path, std::string("bad scorer config in the checkpoint: ") + e.what());
  }
  Scorer s(config);
  LoadWeights(*s.impl_->net, archive, path);
  return s;
}

}  // namespace gtrs::planner

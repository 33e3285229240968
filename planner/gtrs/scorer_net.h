#pragma once

// The scorer's libtorch module (internal to planner/gtrs/: scorer.cc and
// training.cc share it; nothing else sees torch).

#include <torch/script.h>
#include <torch/torch.h>

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "planner/gtrs/scorer.h"

namespace gtrs::planner {

// Candidates as the decoder takes them: their tokens (N, B, d), which
// depend on the candidates alone, and with config.bev_path where their
// poses fall in the BEV raster (B, N, kPathPoses, 2: grid_sample's
// normalised x = column, y = row).
struct CandidateTokens {
  torch::Tensor tokens, grid;
};

// The poses a bev_path scorer samples the raster at: 0.5, 1.0, ... 4.0 s.
inline constexpr int kPathPoses = 8;

struct ScorerNetImpl : torch::nn::Module {
  explicit ScorerNetImpl(const ScorerConfig& config);
  // images (B, 3, H, W), status (B, 8), candidates (B, N, 120) -> (B, N, 9)
  torch::Tensor forward(const torch::Tensor& images, const torch::Tensor& status,
                        const torch::Tensor& candidates);
  // The two halves of forward: image tokens (S, B, d) once per view, then
  // the candidates against them (so a view's blocks share one encoding).
  torch::Tensor encode(const torch::Tensor& images);
  torch::Tensor decode(const torch::Tensor& memory, const torch::Tensor& status,
                       const torch::Tensor& candidates);
  // decode's two halves: the candidates' tokens (N, B, d), which depend on
  // the candidates alone, then those tokens against the image tokens.
  CandidateTokens candidate_tokens(const torch::Tensor& candidates);
  // `bev` is scene_bev(memory), once per view (undefined unless bev_path).
  torch::Tensor decode_tokens(const torch::Tensor& memory, const torch::Tensor& status,
                              const CandidateTokens& tokens, const torch::Tensor& bev);
  // decode_tokens with the candidates' features after the decoder (the
  // status embedding and path features added) behind the logits: (B, N, 9 + d).
  torch::Tensor decode_with_features(const torch::Tensor& memory, const torch::Tensor& status,
                                     const CandidateTokens& tokens, const torch::Tensor& bev);
  // The BEV head's class probabilities (B, kBevClasses, G, G) for
  // decode_tokens; undefined unless config.bev_path.
  torch::Tensor scene_bev(const torch::Tensor& memory);
  // The refinement stage (config.refine_layers > 0): first-stage features
  // (K, B, d) of the chosen candidates against the image tokens -> (B, K, 9).
  torch::Tensor refine(const torch::Tensor& memory, const torch::Tensor& features);
  // The auxiliary BEV head (config.bev_head): image tokens (S, B, d) ->
  // class logits (B, kBevClasses, bev_size, bev_size).
  torch::Tensor bev(const torch::Tensor& memory);

  ScorerConfig config;
  torch::nn::Sequential cnn{nullptr};
  torch::nn::Conv2d to_d{nullptr};
  torch::Tensor image_pos;
  torch::nn::Linear status_embed{nullptr};
  torch::nn::Sequential tokenizer{nullptr};
  torch::nn::TransformerEncoderLayer candidate_attention{nullptr};
  torch::nn::TransformerDecoder decoder{nullptr};
  torch::nn::ModuleList heads{nullptr};  // kNumMetrics metric heads, then the imitation head
  torch::Tensor bev_queries;             // bev_size^2, 1, d (bev_head only)
  torch::nn::TransformerDecoderLayer bev_attention{nullptr};
  torch::nn::Linear bev_classes{nullptr};
  torch::nn::TransformerDecoder refine_decoder{nullptr};  // refine_layers > 0 only
  torch::nn::ModuleList refine_heads{nullptr};
  torch::nn::Sequential path_embed{nullptr};  // bev_path only

 private:
  // The decoder's candidate features (N, B, d): the decoder over the image
  // tokens, plus the status, plus the path's BEV classes (bev_path).
  torch::Tensor features(const torch::Tensor& memory, const torch::Tensor& status,
                         const CandidateTokens& tokens, const torch::Tensor& bev);
};
TORCH_MODULE(ScorerNet);

// Candidates (B, N, 120: 40 poses of x, y, heading in the ego frame) ->
// where their poses at 0.5, 1.0, ... 4.0 s fall in the BEV raster, as
// grid_sample's normalised coordinates (B, N, kPathPoses, 2): x (the
// column) = -y / (kBevExtentM / 2), y (the row) = -x / (kBevExtentM / 2),
// the raster's forward up and left to the left (sim/render/bev.h).
torch::Tensor BevGrid(const torch::Tensor& candidates);
// BEV class probabilities (B, C, G, G) at those points, bilinear between
// cell centres and zero outside the raster: (B, C, N, kPathPoses).
torch::Tensor SampleAlongPaths(const torch::Tensor& bev, const torch::Tensor& grid);

struct Scorer::Impl {
  ScorerConfig config;
  ScorerNet net{nullptr};
  std::shared_ptr<torch::jit::Module> script;  // set for a TorchScript scorer
  // The last candidate set's tokens per block: a planner scores the same
  // vocabulary in every scene, so its tokens are computed once (eval mode
  // and the same inputs give the same values; any other set replaces them).
  std::vector<float> token_candidates;
  int token_block = -1;
  std::vector<CandidateTokens> tokens;
  // The last Score call's image tokens and candidate features, for Refine
  // (a scorer with a refinement stage only).
  torch::Tensor last_memory, last_features;
  void ForgetTokens() {  // the weights changed
    token_candidates.clear();
    token_block = -1;
    tokens.clear();
    last_memory = last_features = torch::Tensor();
  }
};

// A view encoder's CNN from RGB: per entry of `channels`, a 3 x 3
// convolution of stride 2 to that many channels, then a ReLU.
torch::nn::Sequential StridedCnn(const std::vector<int>& channels, bool norm = false);

// A module's weights with named text entries (configs as JSON) in one
// libtorch archive (the scorer's and the generator's checkpoints). Errors
// are core::InputError naming the file: "cannot write the <what>: ...".
void SaveArchive(const torch::nn::Module& module, const std::string& path,
                 const std::vector<std::pair<std::string, std::string>>& texts,
                 const std::string& what);
// Reads the archive at `path` ("not a readable <what>: ..." otherwise).
void OpenArchive(torch::serialize::InputArchive& archive, const std::string& path,
                 const std::string& what);
// The text entry `key`; nothing when the archive has none.
std::optional<std::string> ArchiveText(torch::serialize::InputArchive& archive,
                                       const std::string& key);
// The archive's weights into `module` ("weights do not fit the config: ..." otherwise).
void LoadWeights(torch::nn::Module& module, torch::serialize::InputArchive& archive,
                 const std::string& path);

// Scores n candidates in CandidateBlocks(n, block) strided blocks (block k:
// candidates k, k + B, ...): `part(index)` scores the candidates at `index`
// as one attending set, (batch, |index|, 9); the blocks' results are put
// back in candidate order, (batch, n, 9), differentiably.
torch::Tensor ScoreInBlocks(int64_t n, int block,
                            const std::function<torch::Tensor(const torch::Tensor&)>& part);

// The feature map size the CNN gives for the config's image.
std::pair<int, int> FeatureSize(const ScorerConfig& config);

}  // namespace gtrs::planner

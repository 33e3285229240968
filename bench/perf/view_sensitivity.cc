// How much a scorer checkpoint's logits depend on its view: for frames
// spread over a dataset, the scorer's logits with the frame's own view
// against the same frame with another frame's view (or a mid-grey one),
// the status and candidates unchanged. A scorer whose image tokens no
// longer vary (a collapsed CNN) moves its logits by a tiny fraction of
// their spread across candidates.
//   view_sensitivity CHECKPOINT_DIR DATASET_DIR VOCAB.npy [FRAMES] [--grey]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.h"
#include "planner/gtrs/dataset.h"
#include "planner/gtrs/scorer.h"
#include "planner/gtrs/vocabulary.h"

int main(int argc, char** argv) {
  using namespace gtrs;
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s CHECKPOINT_DIR DATASET_DIR VOCAB.npy [FRAMES] [--grey]\n",
                 argv[0]);
    return 2;
  }
  try {
    planner::ConfigureRuntime(1);
    const planner::Scorer scorer = planner::Scorer::Load(std::string(argv[1]) + "/checkpoint.pt");
    const planner::DatasetReader data = planner::DatasetReader::Open(argv[2]);
    const std::vector<float> candidates = planner::ReadVocabulary(argv[3]).poses;
    size_t frames = 12;
    bool grey = false;
    for (int a = 4; a < argc; ++a) {
      const std::string arg = argv[a];
      if (arg == "--grey") {
        grey = true;
        continue;
      }
      char* end = nullptr;
      const unsigned long n = std::strtoul(arg.c_str(), &end, 10);
      core::Require(!arg.empty() && *end == '\0' && n >= 1, "view_sensitivity",
                    "argument " + std::to_string(a) +
                        ": FRAMES must be a positive integer or "
                        "--grey, got '" +
                        arg + "'");
      frames = n;
    }
    core::Require(data.size() >= 2, std::string(argv[2]),
                  "the dataset has " + std::to_string(data.size()) + " frames, at least 2 needed");
    double moved = 0.0, reordered = 0.0, spread = 0.0;
    for (size_t n = 0; n < frames; ++n) {
      const size_t i = n * data.size() / frames;
      const planner::DatasetFrame f = data.Get(i);
      planner::ScorerInput in;
      in.image_chw = core::ToChwFloat(f.Front(0));
      in.status = planner::StatusVector(f.command, f.vx, f.vy, f.ax, f.ay);
      in.candidates = candidates;
      const std::vector<float> own = scorer.Score(in).logits;
      if (grey)
        std::fill(in.image_chw.begin(), in.image_chw.end(), 0.5f);
      else
        in.image_chw = core::ToChwFloat(data.Get((i + data.size() / 2) % data.size()).Front(0));
      const std::vector<float> other = scorer.Score(in).logits;
      // Per head: the change beyond its mean over the candidates (what can
      // reorder them), and the spread: each logit against the same head's
      // for another candidate.
      const size_t n_cand = own.size() / 9, shift = 9 * (n_cand / 2);
      double mean_change[9] = {};
      for (size_t k = 0; k < own.size(); ++k) mean_change[k % 9] += (other[k] - own[k]) / n_cand;
      double d = 0.0, r = 0.0, s = 0.0;
      for (size_t k = 0; k < own.size(); ++k) {
        d += std::abs(own[k] - other[k]);
        r += std::abs(other[k] - own[k] - mean_change[k % 9]);
        s += std::abs(own[k] - own[(k + shift) % own.size()]);
      }
      d /= own.size(), r /= own.size(), s /= own.size();
      moved += d, reordered += r, spread += s;
      std::printf("%-44s mean |change| %.5f  beyond its head's mean %.5f  spread %.3f\n",
                  f.token.c_str(), d, r, s);
    }
    std::printf(
        "mean over %zu frames: |change| %.5f (beyond each head's mean %.5f), spread %.3f; "
        "ratios %.5f, %.5f\n",
        frames, moved / frames, reordered / frames, spread / frames, moved / spread,
        reordered / spread);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());  // names the place
    return 1;
  }
}

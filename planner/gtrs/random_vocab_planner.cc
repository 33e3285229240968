#include "planner/gtrs/random_vocab_planner.h"

#include "core/sha256.h"
#include "planner/gtrs/vocabulary.h"

namespace gtrs::planner {

RandomVocabPlanner::RandomVocabPlanner(const std::string& vocab_path, uint64_t seed) : seed_(seed) {
  const Vocabulary v = ReadVocabulary(vocab_path);
  poses_ = v.poses;
  size_ = v.size();
}

uint64_t SceneSeed(const std::string& token, uint64_t seed) {
  const std::string h = core::Sha256Hex(token + "#" + std::to_string(seed));
  return std::stoull(h.substr(0, 16), nullptr, 16);
}

core::Trajectory RandomVocabPlanner::Plan(const planner::PlannerInput& input) {
  const uint64_t pick = SceneSeed(input.scene.token, seed_) % size_;
  core::Trajectory t;
  t.interval = 0.1;
  const float* p = poses_.data() + pick * 120;
  for (int k = 0; k < core::kHorizonSteps; ++k)
    t.poses.push_back({p[3 * k], p[3 * k + 1], p[3 * k + 2]});
  return t;
}

}  // namespace gtrs::planner

#pragma once

// The "random pick" baseline of the GTRS paper's table: a vocabulary
// trajectory drawn at random for each scene (seeded by the scene's token,
// so a rerun picks the same). What a scorer must beat to have learned
// anything.

#include <cstdint>
#include <string>
#include <vector>

#include "planner/planner.h"

namespace gtrs::planner {

// A scene's seed: the first 8 bytes of the SHA-256 of its token and `seed`
// (the random pick's and the generator's noise).
uint64_t SceneSeed(const std::string& token, uint64_t seed);

class RandomVocabPlanner : public planner::Planner {
 public:
  RandomVocabPlanner(const std::string& vocab_path, uint64_t seed = 0);
  std::string name() const override { return "random-vocab"; }
  core::Trajectory Plan(const planner::PlannerInput& input) override;

 private:
  std::vector<float> poses_;
  size_t size_ = 0;
  uint64_t seed_ = 0;
};

}  // namespace gtrs::planner

#pragma once

// Seed mixing for every seeded choice in the project: splitmix64 (Steele,
// Lea, Flood 2014), fully specified, so derived seeds are the same
// everywhere.

#include <cstdint>

namespace gtrs::core {

inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace gtrs::core

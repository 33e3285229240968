#pragma once

// A GTRS trajectory vocabulary: N trajectories of 40 poses (x forward, y
// left, heading in rad) at t = 0.1 ... 4.0 s in the ego rear-axle frame at
// t = 0, stored as GTRS stores it: a NumPy .npy of float32, shape (N, 40, 3)
// (e.g. data/vocab/gtrs_8192.npy).

#include <cstddef>
#include <string>
#include <vector>

#include "core/scene.h"

namespace gtrs::planner {

inline constexpr std::size_t kVocabPoses = 40;
inline constexpr std::size_t kPoseValues = 3;  // x, y, heading
inline constexpr std::size_t kTrajectoryValues =
    kVocabPoses * kPoseValues;                 // 120, the k-means dimension
inline constexpr double kVocabInterval = 0.1;  // s

struct Vocabulary {
  // Trajectory i, pose p, value v at poses[(i * 40 + p) * 3 + v], as in the file.
  std::vector<float> poses;

  std::size_t size() const { return poses.size() / kTrajectoryValues; }
  // interval 0.1, num_poses 40, no names.
  core::CandidateSet ToCandidates() const;
};

// Reads float32 or float64 (rounded to float32) arrays of shape (N, 40, 3)
// with N >= 1 and finite values. Throws core::InputError at the path, saying
// what was expected and what was found.
Vocabulary ReadVocabulary(const std::string& path);

// Writes float32, shape (N, 40, 3), byte for byte as np.save writes it.
// Throws core::InputError at the path for an empty or ragged vocabulary, a
// non-finite value or a file that cannot be written.
void WriteVocabulary(const std::string& path, const Vocabulary& vocabulary);

// Hex SHA-256 of the shape as Python prints it, "(N, 40, 3)", followed by
// the float32 little-endian values; in NumPy:
//   hashlib.sha256(str(a.shape).encode() + a.astype("<f4").tobytes()).hexdigest()
std::string VocabularyHash(const Vocabulary& vocabulary);

// The vocabulary of k k-means centres of flattened trajectories (k * 120
// floats, as KMeans returns them for d = 120). Throws core::InputError at
// "vocabulary" if the sizes disagree, k == 0 or a value is not finite.
Vocabulary FromCentres(const std::vector<float>& centres, std::size_t k);

}  // namespace gtrs::planner

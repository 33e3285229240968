#include "planner/gtrs/vocabulary.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "core/npy.h"
#include "core/sha256.h"

namespace gtrs::planner {
namespace {

// The hash feeds the floats' memory to SHA-256 as their little-endian bytes.
static_assert(std::endian::native == std::endian::little,
              "vocabulary.cc assumes a little-endian host");
static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4);

const char* kValueNames[kPoseValues] = {"x", "y", "heading"};

std::string Expected() { return "expected a GTRS vocabulary of shape (N, 40, 3)"; }

// "trajectory 12, pose 3 (t = 0.4 s), y": where value `flat` sits.
std::string DescribeValue(std::size_t flat) {
  const std::size_t trajectory = flat / kTrajectoryValues;
  const std::size_t pose = flat % kTrajectoryValues / kPoseValues;
  char t[32];
  std::snprintf(t, sizeof t, "%.1f", static_cast<double>(pose + 1) * kVocabInterval);
  return "trajectory " + std::to_string(trajectory) + ", pose " + std::to_string(pose) +
         " (t = " + t + " s), " + kValueNames[flat % kPoseValues];
}

std::string FormatValue(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void CheckLayout(const std::string& where, std::size_t values) {
  if (values == 0) throw core::InputError(where, "a vocabulary needs at least one trajectory");
  if (values % kTrajectoryValues != 0) {
    throw core::InputError(where,
                           std::to_string(values) + " values are not whole trajectories of 40 x 3");
  }
}

void CheckFinite(const std::string& where, const std::vector<float>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw core::InputError(where,
                             DescribeValue(i) + " is not finite (" + FormatValue(values[i]) + ")");
    }
  }
}

}  // namespace

core::CandidateSet Vocabulary::ToCandidates() const {
  core::CandidateSet set;
  set.interval = kVocabInterval;
  set.num_poses = static_cast<int>(kVocabPoses);
  set.poses.resize(size() * kVocabPoses);
  for (std::size_t p = 0; p < set.poses.size(); ++p) {
    set.poses[p] = {poses[p * 3], poses[p * 3 + 1], poses[p * 3 + 2]};
  }
  return set;
}

Vocabulary ReadVocabulary(const std::string& path) {
  const core::NpyArray array = core::ReadNpy(path);
  const std::vector<std::size_t>& shape = array.shape;
  if (shape.size() != 3 || shape[1] != kVocabPoses || shape[2] != kPoseValues) {
    throw core::InputError(path, Expected() + ", got " + core::FormatShape(shape));
  }
  if (shape[0] == 0) {
    throw core::InputError(path, Expected() + " with N >= 1, got " + core::FormatShape(shape));
  }
  Vocabulary v;
  v.poses.resize(array.data.size());
  for (std::size_t i = 0; i < array.data.size(); ++i) {
    const double value = array.data[i];
    if (!std::isfinite(value)) {
      throw core::InputError(path,
                             DescribeValue(i) + " is not finite (" + FormatValue(value) + ")");
    }
    v.poses[i] = static_cast<float>(value);
    // A float64 file may hold values beyond float32's range.
    if (!std::isfinite(v.poses[i])) {
      throw core::InputError(
          path, DescribeValue(i) + " = " + FormatValue(value) + " does not fit in float32");
    }
  }
  return v;
}

void WriteVocabulary(const std::string& path, const Vocabulary& vocabulary) {
  CheckLayout(path, vocabulary.poses.size());
  CheckFinite(path, vocabulary.poses);
  core::WriteNpy(path, {vocabulary.size(), kVocabPoses, kPoseValues}, vocabulary.poses);
}

std::string VocabularyHash(const Vocabulary& vocabulary) {
  // core::Sha256 is OpenSSL's EVP SHA-256.
  core::Sha256 sha;
  sha.Update(core::FormatShape({vocabulary.size(), kVocabPoses, kPoseValues}));
  sha.Update(vocabulary.poses.data(), vocabulary.poses.size() * sizeof(float));
  return sha.HexDigest();
}

Vocabulary FromCentres(const std::vector<float>& centres, std::size_t k) {
  const std::string where = "vocabulary";
  if (k == 0) throw core::InputError(where, "a vocabulary needs at least one centre");
  if (centres.size() != k * kTrajectoryValues) {
    throw core::InputError(where, std::to_string(centres.size()) + " values for " +
                                      std::to_string(k) + " centres, expected k * 120 = " +
                                      std::to_string(k * kTrajectoryValues) + " (40 poses x 3)");
  }
  CheckFinite(where, centres);
  return Vocabulary{centres};
}

}  // namespace gtrs::planner

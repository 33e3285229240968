#include "planner/gtrs/vocabulary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "core/npy.h"
#include "planner/gtrs/kmeans.h"
#include "tests/support/test_support.h"

#ifndef GTRS_TEST_FIXTURES
#error "GTRS_TEST_FIXTURES must be defined as the absolute path of tests/fixtures"
#endif
#ifndef GTRS_SOURCE_DIR
#error "GTRS_SOURCE_DIR must be defined as the absolute path of the repository"
#endif

namespace gtrs::planner {
namespace {

using gtrs::testing::ExpectInputError;
using Bytes = std::vector<char>;

// Printed by tools/make_vocab_fixtures.py (hashlib on the NumPy arrays).
constexpr const char* kShippedHash =
    "b89d0cf867e31e9f8320969e041c1121ca9f9b16fe68065b9843e7dc7ffab4c3";
constexpr const char* kCurvesHash =
    "814c980ed9e4ed55e858144a7979fb918e85651c89179eb291a3cc2f67b16c0d";

std::string Fixture(const std::string& name) {
  return std::string(GTRS_TEST_FIXTURES) + "/" + name;
}
std::string Shipped() { return std::string(GTRS_SOURCE_DIR) + "/data/vocab/gtrs_8192.npy"; }

Bytes ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// tools/make_vocab_fixtures.py's curves(), operation for operation.
Vocabulary Curves() {
  Vocabulary v;
  for (int m = 0; m < 3; ++m) {
    const double speed = 8.0 + m;
    const double kappa = 0.02 * (m - 1.0);
    for (int p = 0; p < 40; ++p) {
      const double t = (p + 1) * 0.1;
      const double x = speed * t;
      v.poses.push_back(static_cast<float>(x));
      v.poses.push_back(static_cast<float>(0.5 * kappa * x * x));
      v.poses.push_back(static_cast<float>(kappa * x));
    }
  }
  return v;
}

class VocabularyTest : public gtrs::testing::TempDirTest {};

TEST_F(VocabularyTest, RoundTrips) {
  Vocabulary v;
  for (int i = 0; i < 5 * 120; ++i)
    v.poses.push_back(static_cast<float>(std::sqrt(i + 0.5) * (i % 3 ? 1 : -1)));
  v.poses[7] = -0.0f;
  WriteVocabulary(Temp("v.npy"), v);
  const Vocabulary back = ReadVocabulary(Temp("v.npy"));
  EXPECT_EQ(back.size(), 5u);
  ASSERT_EQ(back.poses.size(), v.poses.size());
  EXPECT_EQ(std::memcmp(back.poses.data(), v.poses.data(), v.poses.size() * sizeof(float)), 0);
  EXPECT_EQ(VocabularyHash(back), VocabularyHash(v));
}

TEST_F(VocabularyTest, ReadsTheShippedVocabulary) {
  const Vocabulary v = ReadVocabulary(Shipped());
  EXPECT_EQ(v.size(), 8192u);
  ASSERT_EQ(v.poses.size(), 8192u * 40 * 3);
  // First pose of the first trajectory, as NumPy prints it.
  EXPECT_NEAR(v.poses[0], 0.65795273, 1e-7);
  EXPECT_NEAR(v.poses[1], 2.0290444e-04, 1e-10);
  EXPECT_NEAR(v.poses[2], -7.0288464e-05, 1e-11);
  EXPECT_EQ(VocabularyHash(v), kShippedHash);
  const core::CandidateSet set = v.ToCandidates();
  EXPECT_EQ(set.size(), 8192);
  // Writing it again reproduces the file byte for byte.
  WriteVocabulary(Temp("copy.npy"), v);
  EXPECT_EQ(ReadBytes(Temp("copy.npy")), ReadBytes(Shipped()));
}

TEST_F(VocabularyTest, ReadsNumPyFloat32AndFloat64) {
  const Vocabulary f32 = ReadVocabulary(Fixture("npy/f32_4x40x3.npy"));
  ASSERT_EQ(f32.size(), 4u);
  for (int i = 0; i < 480; ++i) EXPECT_EQ(f32.poses[i], static_cast<float>((i - 240) * 0.125)) << i;

  // float64 values are rounded to float32.
  const Vocabulary f64 = ReadVocabulary(Fixture("vocab/f64_2x40x3.npy"));
  ASSERT_EQ(f64.size(), 2u);
  for (int i = 0; i < 240; ++i) EXPECT_EQ(f64.poses[i], static_cast<float>(i / 7.0 - 3.0)) << i;
}

TEST_F(VocabularyTest, RefusesOtherShapesAndDtypes) {
  const std::string f64 = Fixture("npy/f64_2x8x3.npy");
  ExpectInputError([&] { ReadVocabulary(f64); }, f64,
                   {"expected a GTRS vocabulary of shape (N, 40, 3), got (2, 8, 3)"});
  const std::string flat = Fixture("npy/f32_3x2_v2.npy");
  ExpectInputError([&] { ReadVocabulary(flat); }, flat, {"shape (N, 40, 3), got (3, 2)"});
  const std::string int32 = Fixture("npy/int32_5.npy");
  ExpectInputError([&] { ReadVocabulary(int32); }, int32, {"dtype '<i4' is not supported"});
  const std::string missing = Temp("missing.npy");
  ExpectInputError([&] { ReadVocabulary(missing); }, missing, {"cannot open file"});
  const std::string empty = Temp("empty.npy");
  core::WriteNpy(empty, {0, 40, 3}, std::vector<float>{});
  ExpectInputError([&] { ReadVocabulary(empty); }, empty, {"with N >= 1, got (0, 40, 3)"});
  const std::string transposed = Temp("transposed.npy");
  core::WriteNpy(transposed, {2, 3, 40}, std::vector<float>(240, 1.0f));
  ExpectInputError([&] { ReadVocabulary(transposed); }, transposed, {"got (2, 3, 40)"});
}

TEST_F(VocabularyTest, RefusesNonFiniteValues) {
  const std::string path = Temp("nan.npy");
  std::vector<double> values(2 * 120, 1.0);
  values[120 + 2 * 3 + 2] =
      std::numeric_limits<double>::quiet_NaN();  // trajectory 1, pose 2, heading
  core::WriteNpy(path, {2, 40, 3}, values, /*as_float32=*/true);
  ExpectInputError([&] { ReadVocabulary(path); }, path,
                   {"trajectory 1, pose 2 (t = 0.3 s), heading is not finite (nan)"});
  values[120 + 2 * 3 + 2] = 1.0;
  values[5] = -std::numeric_limits<double>::infinity();
  core::WriteNpy(path, {2, 40, 3}, values, /*as_float32=*/false);
  ExpectInputError([&] { ReadVocabulary(path); }, path,
                   {"trajectory 0, pose 1 (t = 0.2 s), heading", "-inf"});
  values[5] = 1e300;  // finite in float64, not in float32
  core::WriteNpy(path, {2, 40, 3}, values, /*as_float32=*/false);
  ExpectInputError([&] { ReadVocabulary(path); }, path,
                   {"trajectory 0, pose 1", "does not fit in float32"});

  Vocabulary v = Curves();
  v.poses[4] = std::numeric_limits<float>::quiet_NaN();
  const std::string out = Temp("out.npy");
  ExpectInputError([&] { WriteVocabulary(out, v); }, out,
                   {"trajectory 0, pose 1 (t = 0.2 s), y is not finite"});
}

TEST_F(VocabularyTest, WritesWhatNumPyWrites) {
  const Vocabulary v = Curves();
  WriteVocabulary(Temp("curves.npy"), v);
  EXPECT_EQ(ReadBytes(Temp("curves.npy")), ReadBytes(Fixture("vocab/curves_3x40x3.npy")));
  const Vocabulary numpy = ReadVocabulary(Fixture("vocab/curves_3x40x3.npy"));
  EXPECT_EQ(numpy.poses, v.poses);
}

TEST_F(VocabularyTest, RefusesToWriteBadVocabularies) {
  const std::string path = Temp("bad.npy");
  ExpectInputError([&] { WriteVocabulary(path, Vocabulary{}); }, path, {"at least one trajectory"});
  ExpectInputError([&] { WriteVocabulary(path, Vocabulary{std::vector<float>(121, 0.0f)}); }, path,
                   {"121 values are not whole trajectories"});
}

TEST_F(VocabularyTest, HashIsStableAndSeesEveryBit) {
  Vocabulary v = Curves();
  const std::string hash = VocabularyHash(v);
  EXPECT_EQ(hash, kCurvesHash);  // the same as hashlib's on the NumPy array
  EXPECT_EQ(hash.size(), 64u);
  EXPECT_EQ(VocabularyHash(v), hash);
  v.poses[200] = std::nextafter(v.poses[200], 1e9f);  // one ulp
  EXPECT_NE(VocabularyHash(v), hash);
  v = Curves();
  v.poses[1] = -0.0f;  // was +0: the bytes, not the values, are hashed
  EXPECT_NE(VocabularyHash(v), hash);
  // The shape is part of the hash: one trajectory of a vocabulary is not it.
  const Vocabulary curves = Curves();
  const Vocabulary first{std::vector<float>(curves.poses.begin(), curves.poses.begin() + 120)};
  EXPECT_NE(VocabularyHash(first), hash);
}

TEST_F(VocabularyTest, ToCandidates) {
  const Vocabulary v = Curves();
  const core::CandidateSet set = v.ToCandidates();
  EXPECT_EQ(set.interval, 0.1);
  EXPECT_EQ(set.num_poses, 40);
  EXPECT_EQ(set.size(), 3);
  EXPECT_TRUE(set.names.empty());
  ASSERT_EQ(set.poses.size(), 120u);
  // Trajectory 2 (10 m/s, left turn), pose 9 (t = 1.0 s).
  const core::Pose2& p = set.poses[2 * 40 + 9];
  EXPECT_FLOAT_EQ(p.x, 10.0);
  EXPECT_FLOAT_EQ(p.y, 0.5 * 0.02 * 100.0);
  EXPECT_FLOAT_EQ(p.heading, 0.02 * 10.0);
  // Trajectory 0 turns right: y < 0.
  EXPECT_LT(set.poses[39].y, 0.0);
  for (std::size_t i = 0; i < set.poses.size(); ++i) {
    EXPECT_EQ(set.poses[i].x, v.poses[i * 3]);
    EXPECT_EQ(set.poses[i].y, v.poses[i * 3 + 1]);
    EXPECT_EQ(set.poses[i].heading, v.poses[i * 3 + 2]);
  }
}

TEST_F(VocabularyTest, FromKMeansCentres) {
  // Noisy copies of the three curves cluster back onto them.
  const Vocabulary truth = Curves();
  std::vector<float> data;
  for (int i = 0; i < 30; ++i) {
    for (std::size_t j = 0; j < 120; ++j) {
      data.push_back(truth.poses[(i % 3) * 120 + j] +
                     0.01f * static_cast<float>((i * 7 + j * 13) % 5 - 2));
    }
  }
  KMeansOptions o;
  o.k = 3;
  o.seed = 4;
  const KMeansResult r = KMeans(data, 30, kTrajectoryValues, o);
  const Vocabulary v = FromCentres(r.centres, 3);
  EXPECT_EQ(v.size(), 3u);
  EXPECT_EQ(v.poses, r.centres);
  WriteVocabulary(Temp("k3.npy"), v);
  EXPECT_EQ(ReadVocabulary(Temp("k3.npy")).poses, v.poses);

  ExpectInputError([&] { FromCentres(r.centres, 4); }, "vocabulary",
                   {"360 values for 4 centres, expected k * 120 = 480"});
  ExpectInputError([&] { FromCentres({}, 0); }, "vocabulary", {"at least one centre"});
  std::vector<float> bad = r.centres;
  bad[125] = std::numeric_limits<float>::infinity();
  ExpectInputError([&] { FromCentres(bad, 3); }, "vocabulary",
                   {"trajectory 1, pose 1 (t = 0.2 s), heading is not finite"});
}

}  // namespace
}  // namespace gtrs::planner

namespace gtrs::planner {
namespace {

// The vocabularies this project ships, built from the train suite.
TEST(ShippedVocabularies, HaveTheirSizesAndMoveForward) {
  for (size_t k : {1024u, 2048u, 8192u, 16384u}) {
    const Vocabulary v = ReadVocabulary(std::string(GTRS_SOURCE_DIR) + "/data/vocab/train_" +
                                        std::to_string(k) + ".npy");
    ASSERT_EQ(v.size(), k);
    size_t forward = 0;
    for (size_t i = 0; i < k; ++i) forward += v.poses[(i * 40 + 39) * 3] > 1.0;
    EXPECT_GT(forward, k * 3 / 4) << k;  // most centres drive on
  }
}

}  // namespace
}  // namespace gtrs::planner

#include "planner/gtrs/kmeans.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "tests/support/test_support.h"

namespace gtrs::planner {
namespace {

using gtrs::testing::ExpectInputError;

// Test data from our own generator: std distributions differ between
// standard libraries, these do not.
class Noise {
 public:
  explicit Noise(std::uint64_t seed) : rng_(seed) {}
  double Uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  double Gaussian() {  // Box-Muller
    const double u1 = 1.0 - Uniform();
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 rng_;
};

std::vector<float> UniformData(std::size_t n, std::size_t d, std::uint64_t seed) {
  Noise noise(seed);
  std::vector<float> data(n * d);
  for (float& v : data) v = static_cast<float>(2.0 * noise.Uniform() - 1.0);
  return data;
}

// Four blobs of 50 points, sd 0.3, at the corners of a 10 m square; point i
// belongs to blob i % 4.
constexpr double kBlobCentres[4][2] = {{0.0, 0.0}, {10.0, 0.0}, {0.0, 10.0}, {10.0, 10.0}};
constexpr std::size_t kBlobPoints = 200;

std::vector<float> Blobs() {
  Noise noise(2024);
  std::vector<float> data;
  for (std::size_t i = 0; i < kBlobPoints; ++i) {
    for (int j = 0; j < 2; ++j)
      data.push_back(static_cast<float>(kBlobCentres[i % 4][j] + 0.3 * noise.Gaussian()));
  }
  return data;
}

KMeansOptions Options(int k, std::uint64_t seed, int threads = 1) {
  KMeansOptions o;
  o.k = k;
  o.seed = seed;
  o.threads = threads;
  return o;
}

double SquaredDistance(const float* a, const float* b, std::size_t d) {
  double sum = 0.0;
  for (std::size_t j = 0; j < d; ++j)
    sum += (static_cast<double>(a[j]) - b[j]) * (static_cast<double>(a[j]) - b[j]);
  return sum;
}

// Byte equality, so that -0 / 0 and the last bit of every float count.
template <class T>
bool SameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void ExpectIdentical(const KMeansResult& a, const KMeansResult& b) {
  EXPECT_TRUE(SameBytes(a.centres, b.centres));
  EXPECT_EQ(a.assignment, b.assignment);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_TRUE(SameBytes(std::vector<double>{a.inertia}, std::vector<double>{b.inertia}));
  EXPECT_TRUE(SameBytes(a.inertia_history, b.inertia_history));
}

// The true blob of each centre; every blob gets exactly one centre.
std::vector<int> MatchBlobs(const KMeansResult& r) {
  std::vector<int> blob_of_centre(4, -1);
  std::set<int> used;
  for (int c = 0; c < 4; ++c) {
    double best = std::numeric_limits<double>::infinity();
    for (int b = 0; b < 4; ++b) {
      const double dx = r.centres[c * 2] - kBlobCentres[b][0];
      const double dy = r.centres[c * 2 + 1] - kBlobCentres[b][1];
      const double dist = std::hypot(dx, dy);
      if (dist < best) {
        best = dist;
        blob_of_centre[c] = b;
      }
    }
    // 50 points of sd 0.3: the mean is within about 0.04 of the blob centre.
    EXPECT_LT(best, 0.15) << "centre " << c;
    used.insert(blob_of_centre[c]);
  }
  EXPECT_EQ(used.size(), 4u) << "two centres on one blob";
  return blob_of_centre;
}

TEST(KMeans, FindsFourBlobs) {
  const std::vector<float> data = Blobs();
  for (std::uint64_t seed : {0u, 1u, 7u, 12345u}) {
    SCOPED_TRACE(seed);
    const KMeansResult r = KMeans(data, kBlobPoints, 2, Options(4, seed));
    ASSERT_EQ(r.centres.size(), 8u);
    ASSERT_EQ(r.assignment.size(), kBlobPoints);
    const std::vector<int> blob_of_centre = MatchBlobs(r);
    for (std::size_t i = 0; i < kBlobPoints; ++i) {
      EXPECT_EQ(blob_of_centre[r.assignment[i]], static_cast<int>(i % 4)) << "point " << i;
    }
    // Inertia: the reported value is the sum of the squared distances.
    double inertia = 0.0;
    for (std::size_t i = 0; i < kBlobPoints; ++i) {
      inertia += SquaredDistance(&data[i * 2], &r.centres[r.assignment[i] * 2], 2);
    }
    EXPECT_NEAR(r.inertia, inertia, 1e-9 * inertia);
    // About 2 * 0.3^2 per point.
    EXPECT_NEAR(r.inertia / kBlobPoints, 0.18, 0.05);
    EXPECT_GE(r.iterations, 1);
    EXPECT_EQ(r.inertia_history.size(), static_cast<std::size_t>(r.iterations) + 1);
    EXPECT_EQ(r.inertia_history.back(), r.inertia);
  }
}

TEST(KMeans, SameSeedSameBytes) {
  const std::size_t n = 1000, d = 16;
  const std::vector<float> data = UniformData(n, d, 5);
  KMeansOptions o = Options(20, 99);
  o.tolerance = 0.0;
  o.max_iterations = 8;
  const KMeansResult a = KMeans(data, n, d, o);
  const KMeansResult b = KMeans(data, n, d, o);
  ExpectIdentical(a, b);
  EXPECT_TRUE(SameBytes(KMeansPlusPlus(data, n, d, o), KMeansPlusPlus(data, n, d, o)));
}

TEST(KMeans, OtherSeedOtherSeedingSameBlobs) {
  const std::vector<float> data = Blobs();
  const std::vector<float> s1 = KMeansPlusPlus(data, kBlobPoints, 2, Options(4, 1));
  const std::vector<float> s2 = KMeansPlusPlus(data, kBlobPoints, 2, Options(4, 2));
  EXPECT_FALSE(SameBytes(s1, s2));
  // Different seeds, different labels, the same partition.
  const KMeansResult r1 = KMeans(data, kBlobPoints, 2, Options(4, 1));
  const KMeansResult r2 = KMeans(data, kBlobPoints, 2, Options(4, 2));
  std::map<int, int> label;
  for (std::size_t i = 0; i < kBlobPoints; ++i) {
    const auto [it, inserted] = label.emplace(r1.assignment[i], r2.assignment[i]);
    EXPECT_EQ(it->second, r2.assignment[i]) << "point " << i;
  }
  EXPECT_EQ(label.size(), 4u);
  EXPECT_NEAR(r1.inertia, r2.inertia, 1e-9 * r1.inertia);
}

TEST(KMeans, SeedsAreDistinctDataPoints) {
  const std::size_t n = 500, d = 7;
  const std::vector<float> data = UniformData(n, d, 3);
  const int k = 50;
  const std::vector<float> seeds = KMeansPlusPlus(data, n, d, Options(k, 4));
  ASSERT_EQ(seeds.size(), static_cast<std::size_t>(k) * d);
  std::set<std::size_t> rows;
  for (int c = 0; c < k; ++c) {
    std::size_t row = n;
    for (std::size_t i = 0; i < n && row == n; ++i) {
      if (std::memcmp(&seeds[c * d], &data[i * d], d * sizeof(float)) == 0) row = i;
    }
    ASSERT_LT(row, n) << "seed " << c << " is not a data point";
    rows.insert(row);
  }
  EXPECT_EQ(rows.size(), static_cast<std::size_t>(k));
}

// Chunks of rows and blocks of centres: 1 or 2 or 3 threads, one result.
TEST(KMeans, ThreadCountDoesNotChangeTheResult) {
  const std::size_t n = 3000, d = 120;
  const std::vector<float> data = UniformData(n, d, 11);
  KMeansOptions o = Options(64, 8);
  o.max_iterations = 6;
  o.tolerance = 0.0;
  const KMeansResult one = KMeans(data, n, d, o);
  o.threads = 2;
  const KMeansResult two = KMeans(data, n, d, o);
  o.threads = 3;
  const KMeansResult three = KMeans(data, n, d, o);
  ExpectIdentical(one, two);
  ExpectIdentical(one, three);
  EXPECT_EQ(one.iterations, 6);
  o.threads = 1;
  const std::vector<float> seeds1 = KMeansPlusPlus(data, n, d, o);
  o.threads = 2;
  EXPECT_TRUE(SameBytes(seeds1, KMeansPlusPlus(data, n, d, o)));
}

// More centres than one product block (1024) and rows that are not whole
// chunks: every point still gets its nearest centre.
TEST(KMeans, AssignsTheNearestCentreAcrossBlocks) {
  const std::size_t n = 3001, d = 5;
  const std::vector<float> data = UniformData(n, d, 21);
  const int k = 1500;
  for (int threads : {1, 2}) {
    KMeansOptions o = Options(k, 3, threads);
    o.max_iterations = 2;
    const KMeansResult r = KMeans(data, n, d, o);
    std::size_t off = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double assigned = SquaredDistance(&data[i * d], &r.centres[r.assignment[i] * d], d);
      double nearest = std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c)
        nearest = std::min(nearest, SquaredDistance(&data[i * d], &r.centres[c * d], d));
      // Float distances may pick a centre that is nearer only in the last bits.
      if (assigned > nearest + 1e-5) ++off;
    }
    EXPECT_EQ(off, 0u) << threads << " threads";
  }
}

TEST(KMeans, InertiaNeverIncreases) {
  const std::size_t n = 2000, d = 24;
  const std::vector<float> data = UniformData(n, d, 13);
  for (int k : {3, 40, 300}) {
    KMeansOptions o = Options(k, 17);
    o.max_iterations = 25;
    o.tolerance = 0.0;
    const KMeansResult r = KMeans(data, n, d, o);
    ASSERT_EQ(r.inertia_history.size(), static_cast<std::size_t>(r.iterations) + 1);
    ASSERT_GE(r.iterations, 2) << "k " << k;
    for (std::size_t i = 1; i < r.inertia_history.size(); ++i) {
      EXPECT_LE(r.inertia_history[i], r.inertia_history[i - 1] * (1.0 + 1e-12))
          << "k " << k << ", iteration " << i;
    }
    EXPECT_LT(r.inertia_history.back(), r.inertia_history.front()) << "k " << k;
  }
}

TEST(KMeans, StopsOnTolerance) {
  const std::size_t n = 2000, d = 24;
  const std::vector<float> data = UniformData(n, d, 13);
  KMeansOptions o = Options(40, 17);
  o.max_iterations = 50;
  o.tolerance = 0.5;  // the first iteration already improves by less than half
  EXPECT_EQ(KMeans(data, n, d, o).iterations, 1);
  o.max_iterations = 0;  // seeding and the assignment to the seeds
  const KMeansResult seeded = KMeans(data, n, d, o);
  EXPECT_EQ(seeded.iterations, 0);
  EXPECT_TRUE(SameBytes(seeded.centres, KMeansPlusPlus(data, n, d, o)));
  EXPECT_EQ(seeded.inertia_history.size(), 1u);
  // A run that converges stops before max_iterations.
  o.max_iterations = 200;
  o.tolerance = 0.0;
  const KMeansResult converged = KMeans(data, n, d, o);
  EXPECT_LT(converged.iterations, 200);
}

TEST(KMeans, ReportsProgress) {
  const std::size_t n = 400, d = 3;
  const std::vector<float> data = UniformData(n, d, 1);
  KMeansOptions o = Options(5, 2);
  o.max_iterations = 4;
  o.tolerance = 0.0;
  std::vector<std::pair<int, double>> seen;
  o.on_iteration = [&](int it, double inertia) { seen.emplace_back(it, inertia); };
  const KMeansResult r = KMeans(data, n, d, o);
  ASSERT_EQ(seen.size(), r.inertia_history.size());
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].first, static_cast<int>(i));
    EXPECT_EQ(seen[i].second, r.inertia_history[i]);
  }
}

TEST(KMeans, AsManyCentresAsPoints) {
  const std::size_t n = 37, d = 6;
  const std::vector<float> data = UniformData(n, d, 9);
  const KMeansResult r = KMeans(data, n, d, Options(static_cast<int>(n), 5));
  EXPECT_EQ(r.inertia, 0.0);
  std::set<int> centres(r.assignment.begin(), r.assignment.end());
  EXPECT_EQ(centres.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(std::memcmp(&r.centres[r.assignment[i] * d], &data[i * d], d * sizeof(float)), 0)
        << i;
  }
}

// Duplicate points: D^2 is zero everywhere before k centres are chosen, and
// Lloyd then has clusters with no points; both are handled deterministically.
TEST(KMeans, DuplicatePointsAndEmptyClusters) {
  std::vector<float> data;
  for (int i = 0; i < 12; ++i) {
    data.push_back(i % 3 == 0 ? 1.0f : -2.0f);
    data.push_back(i % 3 == 0 ? 0.5f : 4.0f);
  }
  KMeansOptions o = Options(4, 6);
  o.max_iterations = 5;
  const KMeansResult a = KMeans(data, 12, 2, o);
  EXPECT_EQ(a.inertia, 0.0);
  for (float v : a.centres) EXPECT_TRUE(std::isfinite(v));
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(a.centres[a.assignment[i] * 2], data[i * 2]);
    EXPECT_EQ(a.centres[a.assignment[i] * 2 + 1], data[i * 2 + 1]);
  }
  o.threads = 2;
  ExpectIdentical(a, KMeans(data, 12, 2, o));
}

TEST(KMeans, RejectsBadInput) {
  const std::vector<float> data = UniformData(10, 3, 1);
  ExpectInputError([&] { KMeans(data, 10, 3, Options(0, 1)); }, "k-means",
                   {"k must be at least 1, got 0"});
  ExpectInputError([&] { KMeans(data, 10, 3, Options(-2, 1)); }, "k-means", {"got -2"});
  ExpectInputError([&] { KMeans(data, 10, 3, Options(11, 1)); }, "k-means",
                   {"10 points are fewer than the 11 centres asked for"});
  ExpectInputError([&] { KMeans({}, 0, 3, Options(1, 1)); }, "k-means",
                   {"0 points are fewer than the 1 centres asked for"});
  ExpectInputError([&] { KMeans(data, 10, 0, Options(2, 1)); }, "k-means", {"dimension 0"});
  ExpectInputError([&] { KMeans(data, 10, 4, Options(2, 1)); }, "k-means",
                   {"data holds 30 values, expected n * d = 10 * 4"});
  ExpectInputError([&] { KMeansPlusPlus(data, 9, 3, Options(2, 1)); }, "k-means",
                   {"data holds 30 values"});
  std::vector<float> bad = data;
  bad[3 * 3 + 2] = std::numeric_limits<float>::quiet_NaN();
  ExpectInputError([&] { KMeans(bad, 10, 3, Options(2, 1)); }, "k-means",
                   {"point 3, coordinate 2 is not finite"});
  bad[3 * 3 + 2] = -std::numeric_limits<float>::infinity();
  ExpectInputError([&] { KMeansPlusPlus(bad, 10, 3, Options(2, 1)); }, "k-means",
                   {"point 3, coordinate 2"});
  ExpectInputError([&] { KMeans(data, 10, 3, Options(2, 1, 0)); }, "k-means",
                   {"threads must be at least 1"});
  KMeansOptions o = Options(2, 1);
  o.max_iterations = -1;
  ExpectInputError([&] { KMeans(data, 10, 3, o); }, "k-means", {"max_iterations"});
  o = Options(2, 1);
  o.tolerance = std::nan("");
  ExpectInputError([&] { KMeans(data, 10, 3, o); }, "k-means", {"tolerance"});
}

}  // namespace
}  // namespace gtrs::planner

#pragma once

// k-means (k-means++ seeding, then Lloyd iterations) for building trajectory
// vocabularies: GTRS clusters flattened 40 x 3 expert trajectories (d = 120)
// into k = 8192 or 16384 centres, from about 10^5 trajectories.
//
// The result is a pure function of (data, options without threads): the same
// seed gives the same bytes for any thread count, because work is split into
// fixed chunks of rows whose results do not depend on which thread ran them,
// and every sum across chunks is taken in a fixed order.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace gtrs::planner {

struct KMeansOptions {
  int k = 0;
  std::uint64_t seed = 0;
  int max_iterations = 30;  // Lloyd iterations after the seeding; 0: seeding only
  double tolerance = 1e-4;  // stop once (previous - inertia) / previous < tolerance
  int threads = 1;
  // Called with (0, inertia) after the seeding and (i, inertia) after Lloyd
  // iteration i; for progress reports. It does not change the result.
  std::function<void(int iteration, double inertia)> on_iteration;
};

struct KMeansResult {
  std::vector<float> centres;   // k * d, row-major
  std::vector<int> assignment;  // n: the centre of each point
  int iterations = 0;           // Lloyd iterations run
  double inertia = 0.0;         // sum of squared distances to the assigned centres
  // inertia after the seeding, then after each iteration: iterations + 1 values.
  std::vector<double> inertia_history;
};

// data: n points of d floats, row-major. k-means++ seeding (Arthur &
// Vassilvitskii 2007: the first centre uniform over the points, each next one
// drawn with probability proportional to D^2, the squared distance to the
// nearest centre chosen so far), then Lloyd iterations until the relative
// decrease of the inertia falls below tolerance, no point changes centre, or
// max_iterations. A centre left without points is moved onto the point
// farthest from its own centre. Ties go to the lowest centre index; on exact
// arithmetic the inertia never increases, and the implementation keeps that
// (a point only changes centre when the exact distance in double is lower).
//
// Throws core::InputError at "k-means" for k < 1, n < k, d == 0,
// data.size() != n * d, non-finite values, threads < 1, max_iterations < 0 or
// a negative tolerance.
KMeansResult KMeans(const std::vector<float>& data, std::size_t n, std::size_t d,
                    const KMeansOptions& options);

// The k-means++ seeding alone (k * d, row-major, each centre a copy of one of
// the points), as KMeans starts from it. Same checks as KMeans.
std::vector<float> KMeansPlusPlus(const std::vector<float>& data, std::size_t n, std::size_t d,
                                  const KMeansOptions& options);

}  // namespace gtrs::planner

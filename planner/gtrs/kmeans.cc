// Parallelism is ours (fixed chunks on our own threads), so Eigen must never
// split a product across threads itself, whatever flags the build uses.
#ifndef EIGEN_DONT_PARALLELIZE
#define EIGEN_DONT_PARALLELIZE
#endif

#include "planner/gtrs/kmeans.h"

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <numeric>
#include <random>
#include <string>
#include <thread>

#include "core/error.h"

namespace gtrs::planner {
namespace {

constexpr const char* kWhere = "k-means";

// Rows per chunk. The chunking, not the thread count, fixes every rounding.
constexpr std::size_t kSeedChunkRows = 1024;   // one distance per row and new centre
constexpr std::size_t kAssignChunkRows = 256;  // rows of one distance product
constexpr std::size_t kCentreBlock = 1024;     // centres per product: 256 x 1024 floats = 1 MiB

// --- SIMD helpers -----------------------------------------------------------------
// GCC/Clang vector extensions: each lane is defined arithmetic, so unlike
// Eigen's reductions the summation order does not depend on pointer alignment.

typedef float V4 __attribute__((vector_size(16)));

inline V4 Load(const float* p) {
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline void Store(float* p, V4 v) { std::memcpy(p, &v, sizeof v); }

// Sum of (a - b)^2 in float, in a fixed order.
float SquaredDistance(const float* a, const float* b, std::size_t d) {
  V4 acc0 = {0, 0, 0, 0}, acc1 = acc0, acc2 = acc0, acc3 = acc0;
  std::size_t j = 0;
  for (; j + 16 <= d; j += 16) {
    const V4 e0 = Load(a + j) - Load(b + j);
    const V4 e1 = Load(a + j + 4) - Load(b + j + 4);
    const V4 e2 = Load(a + j + 8) - Load(b + j + 8);
    const V4 e3 = Load(a + j + 12) - Load(b + j + 12);
    acc0 += e0 * e0;
    acc1 += e1 * e1;
    acc2 += e2 * e2;
    acc3 += e3 * e3;
  }
  for (; j + 4 <= d; j += 4) {
    const V4 e = Load(a + j) - Load(b + j);
    acc0 += e * e;
  }
  const V4 acc = (acc0 + acc1) + (acc2 + acc3);
  float sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
  for (; j < d; ++j) {
    const float e = a[j] - b[j];
    sum += e * e;
  }
  return sum;
}

// The exact-ish distance that decides moves and the inertia: double, sequential.
double SquaredDistanceDouble(const float* a, const float* b, std::size_t d) {
  double sum = 0.0;
  for (std::size_t j = 0; j < d; ++j) {
    const double e = static_cast<double>(a[j]) - static_cast<double>(b[j]);
    sum += e * e;
  }
  return sum;
}

// s[j] = norm[j] - 2 g[j] for j < m (the squared distance less |x|^2, which
// is the same for every centre); returns min_j s[j]. 2 g is exact, so each
// s[j] is one rounding however the compiler fuses it.
float Scores(const float* norm, const float* g, std::size_t m, float* s) {
  const float inf = std::numeric_limits<float>::infinity();
  V4 best = {inf, inf, inf, inf};
  std::size_t j = 0;
  for (; j + 4 <= m; j += 4) {
    const V4 v = Load(norm + j) - 2.0f * Load(g + j);
    Store(s + j, v);
    best = v < best ? v : best;
  }
  float min = std::min(std::min(best[0], best[1]), std::min(best[2], best[3]));
  for (; j < m; ++j) {
    s[j] = norm[j] - 2.0f * g[j];
    min = std::min(min, s[j]);
  }
  return min;
}

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// --- Chunk runner -----------------------------------------------------------------
// Runs fn(chunk) for every chunk on threads - 1 persistent workers and the
// caller. The seeding runs it k times in a row (16384 times for V_L), so
// workers spin briefly before sleeping instead of being started per call.
class ChunkRunner {
 public:
  explicit ChunkRunner(int threads) {
    for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { WorkerLoop(); });
  }

  ~ChunkRunner() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

  ChunkRunner(const ChunkRunner&) = delete;
  ChunkRunner& operator=(const ChunkRunner&) = delete;

  template <class Fn>
  void Run(std::size_t chunks, Fn& fn) {
    if (workers_.empty() || chunks <= 1) {
      for (std::size_t c = 0; c < chunks; ++c) fn(c);
      return;
    }
    call_ = [](void* context, std::size_t chunk) { (*static_cast<Fn*>(context))(chunk); };
    context_ = &fn;
    chunks_ = chunks;
    next_.store(0, std::memory_order_relaxed);
    busy_.store(workers_.size(), std::memory_order_relaxed);
    {
      // Under the lock, so a worker about to sleep sees the new generation.
      std::lock_guard<std::mutex> lock(mutex_);
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    Work();
    for (int spins = 0; busy_.load(std::memory_order_acquire) != 0; ++spins) {
      if (spins < kSpins) {
        CpuRelax();
      } else {
        std::this_thread::yield();
      }
    }
  }

 private:
  static constexpr int kSpins = 1 << 14;

  void Work() {
    for (std::size_t c; (c = next_.fetch_add(1, std::memory_order_relaxed)) < chunks_;) {
      call_(context_, c);
    }
  }

  void WorkerLoop() {
    std::uint64_t seen = 0;
    for (;;) {
      std::uint64_t now;
      for (int spins = 0; (now = generation_.load(std::memory_order_acquire)) == seen; ++spins) {
        if (spins < kSpins) {
          CpuRelax();
          continue;
        }
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      }
      seen = now;
      if (stop_) return;
      Work();
      busy_.fetch_sub(1, std::memory_order_acq_rel);
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<std::size_t> next_{0};
  std::atomic<std::size_t> busy_{0};
  // Written by Run before the release on generation_, read after the acquire.
  void (*call_)(void*, std::size_t) = nullptr;
  void* context_ = nullptr;
  std::size_t chunks_ = 0;
  bool stop_ = false;
};

std::size_t ChunkCount(std::size_t n, std::size_t rows) { return (n + rows - 1) / rows; }

void Validate(const std::vector<float>& data, std::size_t n, std::size_t d,
              const KMeansOptions& options) {
  using core::InputError;
  if (options.k < 1)
    throw InputError(kWhere, "k must be at least 1, got " + std::to_string(options.k));
  if (d == 0) throw InputError(kWhere, "points have dimension 0");
  if (n < static_cast<std::size_t>(options.k)) {
    throw InputError(kWhere, std::to_string(n) + " points are fewer than the " +
                                 std::to_string(options.k) + " centres asked for");
  }
  if (n > std::numeric_limits<std::size_t>::max() / d || data.size() != n * d) {
    throw InputError(kWhere, "data holds " + std::to_string(data.size()) +
                                 " values, expected n * d = " + std::to_string(n) + " * " +
                                 std::to_string(d));
  }
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw InputError(kWhere, std::to_string(n) + " points are more than an int index holds");
  }
  if (options.threads < 1) {
    throw InputError(kWhere, "threads must be at least 1, got " + std::to_string(options.threads));
  }
  if (options.max_iterations < 0) {
    throw InputError(
        kWhere, "max_iterations must be at least 0, got " + std::to_string(options.max_iterations));
  }
  if (!(options.tolerance >= 0.0)) {
    throw InputError(kWhere,
                     "tolerance must be a number >= 0, got " + std::to_string(options.tolerance));
  }
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (!std::isfinite(data[i])) {
      throw InputError(kWhere, "point " + std::to_string(i / d) + ", coordinate " +
                                   std::to_string(i % d) + " is not finite (" +
                                   std::to_string(data[i]) + ")");
    }
  }
}

// --- Seeding --------------------------------------------------------------------------

struct Seeding {
  std::vector<float> centres;  // k * d
  std::vector<int> nearest;    // n: nearest centre by the float distance (first on ties)
};

// Uniform in [0, 1) from the top 53 bits, so no std distribution (whose
// algorithms differ between standard libraries) is involved.
double Uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

Seeding SeedPlusPlus(const float* data, std::size_t n, std::size_t d, std::size_t k,
                     std::uint64_t seed, ChunkRunner& runner) {
  std::mt19937_64 rng(seed);
  Seeding out;
  out.centres.resize(k * d);
  out.nearest.assign(n, 0);
  std::vector<float> d2(n, std::numeric_limits<float>::infinity());
  std::vector<char> chosen(n, 0);
  const std::size_t chunks = ChunkCount(n, kSeedChunkRows);
  std::vector<double> partial(chunks, 0.0);
  // |x| in double: | |x| - |c| | <= |x - c| lets most points skip the
  // distance to a new centre once D^2 is small (clustered data); the new
  // centre is a point, so its norm is one of these.
  std::vector<double> norm(n);
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0.0;
    for (std::size_t j = 0; j < d; ++j)
      sum += static_cast<double>(data[i * d + j]) * data[i * d + j];
    norm[i] = std::sqrt(sum);
  }

  std::size_t index =
      std::min(n - 1, static_cast<std::size_t>(Uniform(rng) * static_cast<double>(n)));
  for (std::size_t c = 0;; ++c) {
    chosen[index] = 1;
    float* centre = &out.centres[c * d];
    std::copy_n(data + index * d, d, centre);

    // Only the new centre can lower a D^2. The last centre is applied too,
    // so that `nearest` is complete.
    const double centre_norm = norm[index];
    auto update = [&](std::size_t chunk) {
      const std::size_t end = std::min(n, (chunk + 1) * kSeedChunkRows);
      double sum = 0.0;
      for (std::size_t i = chunk * kSeedChunkRows; i < end; ++i) {
        // The margin covers D^2's float rounding: a skipped point is farther
        // from the new centre than from its nearest one in exact arithmetic.
        const double gap = norm[i] - centre_norm;
        if (gap * gap > static_cast<double>(d2[i]) * (1.0 + 1e-4)) {
          sum += d2[i];
          continue;
        }
        const float dist = SquaredDistance(data + i * d, centre, d);
        if (dist < d2[i]) {
          d2[i] = dist;
          out.nearest[i] = static_cast<int>(c);
        }
        sum += d2[i];
      }
      partial[chunk] = sum;
    };
    runner.Run(chunks, update);
    if (c + 1 == k) break;

    double total = 0.0;
    for (double p : partial) total += p;
    const double target = Uniform(rng) * total;
    if (!(total > 0.0)) {
      // Every point sits on a centre (duplicates): take the first unchosen one.
      index = static_cast<std::size_t>(std::find(chosen.begin(), chosen.end(), 0) - chosen.begin());
      continue;
    }
    // The chunk, then the point, where the running sum of D^2 passes target;
    // the running sums repeat the chunk sums operation for operation.
    std::size_t chunk = 0;
    double prefix = 0.0;
    while (chunk + 1 < chunks && prefix + partial[chunk] <= target) prefix += partial[chunk++];
    const double rest = target - prefix;
    const std::size_t end = std::min(n, (chunk + 1) * kSeedChunkRows);
    std::size_t pick = n;
    std::size_t last_positive = n;
    double run = 0.0;
    for (std::size_t i = chunk * kSeedChunkRows; i < end; ++i) {
      if (d2[i] > 0.0f) {
        last_positive = i;
        run += d2[i];
        if (run > rest) {
          pick = i;
          break;
        }
      }
    }
    if (pick == n) pick = last_positive;  // rounding left target at the chunk's end
    if (pick == n) {
      // ... or in a trailing chunk with nothing left to draw: the last point that has.
      for (std::size_t i = n; i-- > 0;) {
        if (d2[i] > 0.0f) {
          pick = i;
          break;
        }
      }
    }
    index = pick;
  }
  return out;
}

// --- Lloyd ------------------------------------------------------------------------------

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using AlignedFloats = std::vector<float, Eigen::aligned_allocator<float>>;

// Nearest centre of every point. The candidate comes from |c|^2 - 2 x.c in
// float (Eigen products of 256 rows by 1024 centres); a point keeps
// `previous[i]` unless the candidate is nearer in double, so the inertia
// cannot grow through float rounding. distance[i]: the double distance.
void Assign(const float* data, std::size_t n, std::size_t d, const std::vector<float>& centres,
            std::size_t k, const std::vector<int>& previous, std::vector<int>& assignment,
            std::vector<double>& distance, ChunkRunner& runner) {
  // |c|^2 as the distance from the origin, in the same fixed order.
  std::vector<float> norms(k);
  const std::vector<float> zero(d, 0.0f);
  for (std::size_t c = 0; c < k; ++c) norms[c] = SquaredDistance(&centres[c * d], zero.data(), d);

  auto chunk_fn = [&](std::size_t chunk) {
    const std::size_t begin = chunk * kAssignChunkRows;
    const std::size_t rows = std::min(n, begin + kAssignChunkRows) - begin;
    // Per thread, reused across chunks; aligned so that Eigen's handling of
    // the buffer cannot depend on where the allocator put it.
    thread_local AlignedFloats g;
    thread_local std::vector<float> s;
    g.resize(rows * std::min(k, kCentreBlock));
    s.resize(std::min(k, kCentreBlock));
    float best[kAssignChunkRows];
    int best_index[kAssignChunkRows];
    std::fill_n(best, rows, std::numeric_limits<float>::infinity());
    std::fill_n(best_index, rows, 0);

    const Eigen::Map<const RowMatrix> x(data + begin * d, static_cast<Eigen::Index>(rows),
                                        static_cast<Eigen::Index>(d));
    for (std::size_t b = 0; b < k; b += kCentreBlock) {
      const std::size_t m = std::min(kCentreBlock, k - b);
      const Eigen::Map<const RowMatrix> c(&centres[b * d], static_cast<Eigen::Index>(m),
                                          static_cast<Eigen::Index>(d));
      Eigen::Map<RowMatrix> gm(g.data(), static_cast<Eigen::Index>(rows),
                               static_cast<Eigen::Index>(m));
      gm.noalias() = x * c.transpose();
      for (std::size_t r = 0; r < rows; ++r) {
        const float min = Scores(&norms[b], g.data() + r * m, m, s.data());
        // Strict: on equal scores the lower centre index, from an earlier block, stays.
        if (min < best[r]) {
          best[r] = min;
          best_index[r] = static_cast<int>(
              b + static_cast<std::size_t>(std::find(s.begin(), s.begin() + m, min) - s.begin()));
        }
      }
    }
    for (std::size_t r = 0; r < rows; ++r) {
      const std::size_t i = begin + r;
      const float* point = data + i * d;
      int a = best_index[r];
      double da = SquaredDistanceDouble(point, &centres[static_cast<std::size_t>(a) * d], d);
      const int p = previous[i];
      if (p != a) {
        const double dp =
            SquaredDistanceDouble(point, &centres[static_cast<std::size_t>(p) * d], d);
        if (dp < da || (dp == da && p < a)) {
          a = p;
          da = dp;
        }
      }
      assignment[i] = a;
      distance[i] = da;
    }
  };
  runner.Run(ChunkCount(n, kAssignChunkRows), chunk_fn);
}

double Sum(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;  // row order, whatever the threads
  return sum;
}

// Means of the clusters in double, summed in row order. Empty clusters take
// the points farthest from their centres (ties: lowest point index).
void UpdateCentres(const float* data, std::size_t n, std::size_t d, std::size_t k,
                   const std::vector<int>& assignment, const std::vector<double>& distance,
                   std::vector<float>& centres) {
  std::vector<double> sums(k * d, 0.0);
  std::vector<std::size_t> counts(k, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = static_cast<std::size_t>(assignment[i]);
    ++counts[a];
    double* sum = &sums[a * d];
    const float* point = data + i * d;
    for (std::size_t j = 0; j < d; ++j) sum[j] += point[j];
  }
  std::vector<std::size_t> empty;
  for (std::size_t c = 0; c < k; ++c) {
    if (counts[c] == 0) {
      empty.push_back(c);
      continue;
    }
    const double count = static_cast<double>(counts[c]);
    for (std::size_t j = 0; j < d; ++j)
      centres[c * d + j] = static_cast<float>(sums[c * d + j] / count);
  }
  if (empty.empty()) return;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto farther = [&](std::size_t a, std::size_t b) {
    return distance[a] != distance[b] ? distance[a] > distance[b] : a < b;
  };
  // At most k - 1 clusters are empty and n >= k, so there are enough points.
  const auto top = order.begin() + static_cast<std::ptrdiff_t>(empty.size());
  std::partial_sort(order.begin(), top, order.end(), farther);
  for (std::size_t e = 0; e < empty.size(); ++e) {
    std::copy_n(data + order[e] * d, d, &centres[empty[e] * d]);
  }
}

}  // namespace

std::vector<float> KMeansPlusPlus(const std::vector<float>& data, std::size_t n, std::size_t d,
                                  const KMeansOptions& options) {
  Validate(data, n, d, options);
  ChunkRunner runner(options.threads);
  return SeedPlusPlus(data.data(), n, d, static_cast<std::size_t>(options.k), options.seed, runner)
      .centres;
}

KMeansResult KMeans(const std::vector<float>& data, std::size_t n, std::size_t d,
                    const KMeansOptions& options) {
  Validate(data, n, d, options);
  const std::size_t k = static_cast<std::size_t>(options.k);
  ChunkRunner runner(options.threads);
  Seeding seeding = SeedPlusPlus(data.data(), n, d, k, options.seed, runner);

  KMeansResult result;
  result.centres = std::move(seeding.centres);
  result.assignment.resize(n);
  std::vector<double> distance(n);
  // The seeding's own nearest centres are the fallback of the first assignment.
  Assign(data.data(), n, d, result.centres, k, seeding.nearest, result.assignment, distance,
         runner);
  result.inertia = Sum(distance);
  result.inertia_history.push_back(result.inertia);
  if (options.on_iteration) options.on_iteration(0, result.inertia);

  std::vector<int> previous;
  for (int it = 1; it <= options.max_iterations; ++it) {
    UpdateCentres(data.data(), n, d, k, result.assignment, distance, result.centres);
    previous = result.assignment;
    Assign(data.data(), n, d, result.centres, k, previous, result.assignment, distance, runner);
    const double inertia = Sum(distance);
    const bool moved = previous != result.assignment;
    const double before = result.inertia;
    result.inertia = inertia;
    result.inertia_history.push_back(inertia);
    result.iterations = it;
    if (options.on_iteration) options.on_iteration(it, inertia);
    if (!moved || before <= 0.0 || std::abs(before - inertia) / before < options.tolerance) break;
  }
  return result;
}

}  // namespace gtrs::planner

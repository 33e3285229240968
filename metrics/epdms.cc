#include "metrics/epdms.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "metrics/comfort.h"
#include "metrics/route_centerline.h"

namespace gtrs::metrics {

double CombineEpdms(const MetricScores& s, const EpdmsWeights& w) {
  double weighted = 0.0, total = 0.0;
  for (const MetricInfo& m : kMetrics) {
    if (m.role != MetricRole::kWeighted) continue;
    const std::optional<double> v = Get(s, m.metric);
    if (!v) continue;  // EC without a previous frame
    weighted += w.*m.weight * *v;
    total += w.*m.weight;
  }
  return s.Multiplicative() * weighted / total;
}

double NormalizedProgress(double raw_m, double multiplicative, double ref_raw_m,
                          double ref_multiplicative, double threshold_m) {
  const double best = std::max(ref_raw_m * ref_multiplicative, raw_m * multiplicative);
  if (best > threshold_m) return std::clamp(raw_m / best, 0.0, 1.0);
  return 1.0;
}

MetricScores ApplyHumanFilter(const MetricScores& c, const MetricScores& h, const EpdmsWeights& w) {
  MetricScores out = c;
  for (const MetricInfo& m : kMetrics)
    if (m.human_filtered && h.*m.field == 0.0) out.*m.field = 1.0;
  out.epdms = CombineEpdms(out, w);
  return out;
}

const Tracker& DefaultTracker() {
  static const Tracker tracker;
  return tracker;
}

const Tracker& DrivingTracker() {
  static const Tracker tracker([] {
    TrackerParams p;
    p.start_from_ego_steering = true;
    return p;
  }());
  return tracker;
}

TrajectoryScorer::TrajectoryScorer(const core::Scene& scene, const EpdmsConfig& config)
    : context_(scene, config), tracker_(DefaultTracker()) {}

void TrajectoryScorer::Track(const core::Pose2* poses, int num_poses, double interval,
                             TrackedStates* out) const {
  const ReferenceStates ref =
      InterpolateTrajectory(context_.ego().pose, poses, num_poses, interval);
  tracker_.Track(context_.ego(), ref, out);
}

void ParallelFor(int n, int threads, const std::function<void(int)>& f) {
  threads = std::clamp(threads, 1, std::max(1, n));
  if (threads == 1) {
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
  constexpr int kChunk = 32;
  std::atomic<int> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&] {
    try {
      for (;;) {
        const int begin = next.fetch_add(kChunk);
        if (begin >= n) return;
        const int end = std::min(n, begin + kChunk);
        for (int i = begin; i < end; ++i) f(i);
      }
    } catch (...) {
      // Stop everyone; the caller sees the exception.
      next.store(n);
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

void RequireScorable(const core::Scene& scene, const ScoreOptions& options,
                     const std::string& where) {
  if (scene.route.centerline.empty()) {
    try {
      BuildRouteCenterline(scene);
    } catch (const core::InputError& e) {
      throw core::InputError(
          where + ": route.centerline",
          std::string("absent, and none can be built from the route: ") + e.what());
    }
  }
  if (!scene.pdm_closed)
    throw core::InputError(where + ": pdm_closed",
                           "missing: ego progress is normalised against the PDM-Closed reference "
                           "trajectory, which this scene does not have");
  if (options.human_filter && scene.kind == core::SceneKind::kOriginal && !scene.human)
    throw core::InputError(where + ": human",
                           "missing: the human filter needs the logged human future of an original "
                           "scene (or turn the filter off)");
}

namespace {

MetricScores FromRaw(const RawScores& r, double ep) {
  MetricScores m;
  m.nc = r.nc;
  m.dac = r.dac;
  m.ddc = r.ddc;
  m.tlc = r.tlc;
  m.ep = ep;
  m.ttc = r.ttc;
  m.lk = r.lk;
  m.hc = r.hc;
  return m;
}

}  // namespace

SceneScores ScoreScene(const core::Scene& scene, const ScoreOptions& options,
                       const core::Scene* previous) {
  RequireScorable(scene, options, scene.token);
  const EpdmsConfig& cfg = options.config;
  if (previous && previous->candidates.size() != scene.candidates.size())
    throw core::InputError(previous->token + ": candidates",
                           "the previous frame has " + std::to_string(previous->candidates.size()) +
                               " candidates, the scene " + std::to_string(scene.candidates.size()) +
                               ": EC pairs candidate i with candidate i");

  SceneScores out;
  out.token = scene.token;
  TrajectoryScorer scorer(scene, cfg);
  std::optional<TrajectoryScorer> prev_scorer;
  if (previous) prev_scorer.emplace(*previous, cfg);

  TrackedStates states;
  scorer.Track(*scene.pdm_closed, &states);
  out.reference = scorer.Evaluate(states);
  const double ref_raw = out.reference.progress_m, ref_mult = out.reference.Multiplicative();

  std::optional<MetricScores> human;
  out.human_filter = options.human_filter && scene.kind == core::SceneKind::kOriginal;
  if (scene.human) {
    // NAVSIM scores the human alone (its own EP reference) and without history.
    scorer.Track(*scene.human, &states);
    const RawScores h = scorer.Evaluate(states, /*with_history=*/false);
    human = FromRaw(h, NormalizedProgress(h.progress_m, h.Multiplicative(), 0.0, 0.0,
                                          cfg.ep_distance_threshold_m));
    human->epdms = CombineEpdms(*human, cfg.weights);
    out.human = human;
  }

  const core::CandidateSet& cands = scene.candidates;
  const int n = cands.size();
  out.candidates.resize(n);
  ParallelFor(n, options.threads, [&](int i) {
    TrackedStates cur;
    scorer.Track(&cands.poses[static_cast<size_t>(i) * cands.num_poses], cands.num_poses,
                 cands.interval, &cur);
    const RawScores raw = scorer.Evaluate(cur);
    MetricScores m = FromRaw(raw, NormalizedProgress(raw.progress_m, raw.Multiplicative(), ref_raw,
                                                     ref_mult, cfg.ep_distance_threshold_m));
    if (prev_scorer) {
      const core::CandidateSet& pc = previous->candidates;
      TrackedStates prev;
      prev_scorer->Track(&pc.poses[static_cast<size_t>(i) * pc.num_poses], pc.num_poses,
                         pc.interval, &prev);
      m.ec = ExtendedComfort(cur, prev, cfg, options.previous_interval_s);
    }
    m.epdms = CombineEpdms(m, cfg.weights);
    if (out.human_filter) m = ApplyHumanFilter(m, *human, cfg.weights);
    out.candidates[i] = m;
  });
  return out;
}

}  // namespace gtrs::metrics

#include "metrics/epdms.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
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

double NormalizedProgressV1(double raw_m, double multiplicative, double ref_raw_m,
                            double ref_multiplicative, double threshold_m) {
  const double masked = raw_m * multiplicative;
  const double best = std::max(ref_raw_m * ref_multiplicative, masked);
  if (best > threshold_m) return masked / best;
  return multiplicative == 0.0 ? 0.0 : 1.0;
}

MetricScores ApplyHumanFilter(const MetricScores& c, const MetricScores& h, const EpdmsWeights& w,
                              bool recompute) {
  MetricScores out = c;
  for (const MetricInfo& m : kMetrics)
    if (m.human_filtered && h.*m.field == 0.0) out.*m.field = 1.0;
  if (recompute) out.epdms = CombineEpdms(out, w);
  return out;
}

EpdmsConfig PdmsV1Config(const EpdmsConfig& base) {
  EpdmsConfig c = base;
  c.ddc_skips_intersections = false;
  c.ttc_last_state = kNumStates - 1;
  c.tracked_comfort = true;
  return c;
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

TrajectoryScorer::TrajectoryScorer(const core::Scene& scene, const EpdmsConfig& config,
                                   const core::Aabb* index_region)
    : context_(scene, config), tracker_(DefaultTracker()) {
  if (index_region) context_.IndexAreas(*index_region);
}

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

// Below this many candidates indexing the areas costs more than it saves.
constexpr int kIndexAreasMinCandidates = 256;

}  // namespace

CandidateView ViewOf(const core::CandidateSet& set) {
  return {set.poses.data(), set.size(), set.num_poses, set.interval};
}

std::optional<core::Aabb> CandidateRegion(const core::Scene& scene) {
  return CandidateRegion(scene, ViewOf(scene.candidates));
}

std::optional<core::Aabb> CandidateRegion(const core::Scene& scene, const CandidateView& view) {
  if (view.count < kIndexAreasMinCandidates) return std::nullopt;
  core::Aabb local;
  const size_t n = static_cast<size_t>(view.count) * static_cast<size_t>(view.num_poses);
  for (size_t i = 0; i < n; ++i) local.Extend(core::Vec2{view.poses[i].x, view.poses[i].y});
  const core::Pose2& e = scene.ego.pose;
  const double c = std::cos(e.heading), s = std::sin(e.heading);
  core::Aabb world;
  for (const double x : {local.min_x, local.max_x})
    for (const double y : {local.min_y, local.max_y})
      world.Extend(core::Vec2{e.x + c * x - s * y, e.y + s * x + c * y});
  const core::VehicleParams& v = scene.ego.vehicle;
  const double grow = std::hypot(std::max(v.front_length, v.rear_length), 0.5 * v.width) + 10.0;
  world.min_x -= grow;
  world.min_y -= grow;
  world.max_x += grow;
  world.max_y += grow;
  return world;
}

std::vector<SceneScores> ScoreSceneVersions(const core::Scene& scene, const ScoreOptions& options,
                                            const std::vector<MetricVersion>& versions,
                                            const core::Scene* previous) {
  const CandidateView prev_view = previous ? ViewOf(previous->candidates) : CandidateView{};
  return ScoreSceneVersions(scene, ViewOf(scene.candidates), options, versions, previous,
                            previous ? &prev_view : nullptr);
}

namespace {

void RequireView(const CandidateView& v, const std::string& where) {
  if (v.count < 0 || v.num_poses < 1 || (v.count > 0 && !v.poses))
    throw core::InputError(where, "needs at least one pose per candidate, got " +
                                      std::to_string(v.count) + " candidates of " +
                                      std::to_string(v.num_poses) + " poses");
  if (!(std::isfinite(v.interval) && v.interval > 0.0))
    throw core::InputError(where,
                           "interval must be finite and > 0, got " + std::to_string(v.interval));
  const size_t n = static_cast<size_t>(v.count) * static_cast<size_t>(v.num_poses);
  for (size_t i = 0; i < n; ++i) {
    const core::Pose2& p = v.poses[i];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.heading)))
      throw core::InputError(where, "candidate " + std::to_string(i / v.num_poses) + ", pose " +
                                        std::to_string(i % v.num_poses) + " is not finite");
  }
}

}  // namespace

std::vector<SceneScores> ScoreSceneVersions(const core::Scene& scene, const CandidateView& cands,
                                            const ScoreOptions& options,
                                            const std::vector<MetricVersion>& versions,
                                            const core::Scene* previous,
                                            const CandidateView* previous_candidates) {
  core::Check(!versions.empty(), "ScoreSceneVersions: no metric version");
  core::Check(!previous == !previous_candidates,
              "ScoreSceneVersions: a previous scene comes with its candidates");
  RequireView(cands, scene.token + ": candidates");
  if (previous_candidates) RequireView(*previous_candidates, previous->token + ": candidates");
  for (MetricVersion v : versions) {
    const MetricVersionInfo& info = VersionInfo(v);
    if (previous && !info.extended_comfort)
      throw core::InputError(previous->token, std::string(info.name) +
                                                  " has no extended comfort: a previous frame "
                                                  "does not apply");
  }
  // The human trajectory is needed only where a version filters.
  ScoreOptions checked = options;
  checked.human_filter = options.human_filter && AnyHumanFilter(versions);
  RequireScorable(scene, checked, scene.token);
  if (previous && previous_candidates->count != cands.count)
    throw core::InputError(previous->token + ": candidates",
                           "the previous frame has " + std::to_string(previous_candidates->count) +
                               " candidates, the scene " + std::to_string(cands.count) +
                               ": EC pairs candidate i with candidate i");
  // One scorer per scorer configuration (v2's, and v1.1's when asked); the
  // tracked states are the same for all (the tracker has no version).
  const bool any_v1 =
      std::find(versions.begin(), versions.end(), MetricVersion::kPdmsV1) != versions.end();
  const std::optional<core::Aabb> region =
      options.index_areas ? CandidateRegion(scene, cands) : std::nullopt;
  const core::Aabb* index_region = region ? &*region : nullptr;
  const TrajectoryScorer scorer(scene, options.config, index_region);
  std::optional<TrajectoryScorer> scorer_v1;
  if (any_v1) scorer_v1.emplace(scene, PdmsV1Config(options.config), index_region);
  std::optional<TrajectoryScorer> prev_scorer;
  if (previous) prev_scorer.emplace(*previous, options.config);
  const EpdmsConfig& cfg = options.config;

  // Per version: the reference's raw scores and how a trajectory is scored.
  struct Plan {
    MetricVersion version;
    bool v1;
    bool filter;     // human filter applies
    bool recompute;  // the filter recomputes the score
    RawScores reference;
    std::optional<MetricScores> human;
  };
  TrackedStates ref_states, human_states;
  scorer.Track(*scene.pdm_closed, &ref_states);
  if (scene.human) scorer.Track(*scene.human, &human_states);
  const auto scores_of = [&](const Plan& p, const RawScores& r, const RawScores& ref) {
    if (!p.v1)
      return FromRaw(r, NormalizedProgress(r.progress_m, r.Multiplicative(), ref.progress_m,
                                           ref.Multiplicative(), cfg.ep_distance_threshold_m));
    MetricScores m =
        FromRaw(r, NormalizedProgressV1(r.progress_m, r.nc * r.dac, ref.progress_m,
                                        ref.nc * ref.dac, cfg.ep_distance_threshold_m));
    m.tlc = m.lk = 1.0;  // not v1 columns
    return m;
  };
  const auto combine = [&](const Plan& p, const MetricScores& m) {
    return p.v1 ? CombineForVersion(m, p.version) : CombineEpdms(m, cfg.weights);
  };
  std::vector<Plan> plans;
  std::vector<SceneScores> out(versions.size());
  for (size_t k = 0; k < versions.size(); ++k) {
    const MetricVersionInfo& info = VersionInfo(versions[k]);
    Plan p{versions[k], versions[k] == MetricVersion::kPdmsV1,
           false,       info.filter == HumanFilterRule::kRecomputed,
           {},          {}};
    const TrajectoryScorer& by = p.v1 ? *scorer_v1 : scorer;
    p.filter = options.human_filter && scene.kind == core::SceneKind::kOriginal &&
               info.filter != HumanFilterRule::kNone;
    p.reference = by.Evaluate(ref_states);
    if (scene.human) {
      // NAVSIM scores the human alone (its own EP reference) and without history.
      const RawScores h = by.Evaluate(human_states, /*with_history=*/false);
      p.human = scores_of(p, h, RawScores{.nc = 0.0, .progress_m = 0.0});
      p.human->epdms = combine(p, *p.human);
    }
    out[k].token = scene.token;
    out[k].human_filter = p.filter;
    out[k].reference = p.reference;
    out[k].human = p.human;
    out[k].candidates.resize(static_cast<size_t>(cands.count));
    plans.push_back(std::move(p));
  }

  ParallelFor(cands.count, options.threads, [&](int i) {
    TrackedStates cur;
    scorer.Track(&cands.poses[static_cast<size_t>(i) * cands.num_poses], cands.num_poses,
                 cands.interval, &cur);
    std::optional<double> ec;
    if (prev_scorer) {
      const CandidateView& pc = *previous_candidates;
      TrackedStates prev;
      prev_scorer->Track(&pc.poses[static_cast<size_t>(i) * pc.num_poses], pc.num_poses,
                         pc.interval, &prev);
      ec = ExtendedComfort(cur, prev, cfg, options.previous_interval_s);
    }
    std::optional<RawScores> raw, raw_v1;
    for (size_t k = 0; k < plans.size(); ++k) {
      const Plan& p = plans[k];
      std::optional<RawScores>& r = p.v1 ? raw_v1 : raw;
      if (!r) r = (p.v1 ? *scorer_v1 : scorer).Evaluate(cur);
      MetricScores m = scores_of(p, *r, p.reference);
      if (!p.v1) m.ec = ec;
      m.epdms = combine(p, m);
      if (p.filter) m = ApplyHumanFilter(m, *p.human, cfg.weights, p.recompute);
      out[k].candidates[i] = m;
    }
  });
  return out;
}

SceneScores ScoreScene(const core::Scene& scene, const ScoreOptions& options,
                       const core::Scene* previous) {
  return std::move(ScoreSceneVersions(scene, options, {options.version}, previous).front());
}

}  // namespace gtrs::metrics

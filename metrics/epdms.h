#pragma once

// The extended PDM score of NAVSIM v2 (docs/epdms.md): candidates of one
// scene are tracked and scored in parallel; EP is normalised pairwise
// against the scene's PDM-Closed reference; the human filter and EC (from
// the previous frame) are applied; the per-scene score combines them.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/scene.h"
#include "metrics/config.h"
#include "metrics/metric_table.h"
#include "metrics/metric_version.h"
#include "metrics/scene_context.h"
#include "metrics/sub_metrics.h"
#include "metrics/tracker.h"

namespace gtrs::metrics {

// The sub-scores of one trajectory and its EPDMS.
// NC * DAC * DDC * TLC * (5 EP + 5 TTC + 2 LK + 2 HC [+ 2 EC]) / (14 or 16).
double CombineEpdms(const MetricScores& s, const EpdmsWeights& w);

// EP: progress over the best of {reference, candidate}, each masked by its
// multiplicative product; 1 when that best is at most the threshold.
double NormalizedProgress(double raw_m, double multiplicative, double ref_raw_m,
                          double ref_multiplicative, double threshold_m);

// NAVSIM v1.1's EP: progress masked by NC x DAC over the best masked
// progress of {reference, candidate}; at most the threshold: 1, or 0 where
// the candidate's mask is 0.
double NormalizedProgressV1(double raw_m, double multiplicative, double ref_raw_m,
                            double ref_multiplicative, double threshold_m);

// Human filter: every sub-metric (not EC) the human fails with exactly 0 is
// set to 1 for the candidate; the score is recomputed (after navsim #151),
// or left as it was (before: `recompute` false).
MetricScores ApplyHumanFilter(const MetricScores& candidate, const MetricScores& human,
                              const EpdmsWeights& w, bool recompute = true);

// NAVSIM v1.1's scorer settings on top of `base` (metric_version.h).
EpdmsConfig PdmsV1Config(const EpdmsConfig& base);

struct ScoreOptions {
  EpdmsConfig config;
  // The score ScoreScene computes. navsim-v1-pdms scores with
  // PdmsV1Config(config), no human filter and no EC; the one-stage version
  // scores a scene as the default does (it differs in aggregation only).
  MetricVersion version = MetricVersion::kEpdms;
  bool human_filter = true;  // NAVSIM's default; applies to original scenes only
  int threads = 1;
  double previous_interval_s = 0.5;  // time between --prev and the scene
  // Index the map's areas in cells for scenes of many candidates
  // (SceneContext::IndexAreas); off only to test that it changes nothing.
  bool index_areas = true;
};

// N candidates of P poses (ego frame at t = 0) that ScoreSceneVersions reads
// in place: pose (i, k) at poses[i * num_poses + k]. A view of a scene's own
// CandidateSet, or of memory the caller owns (a NumPy array, say) that must
// outlive the call.
struct CandidateView {
  const core::Pose2* poses = nullptr;
  int count = 0;
  int num_poses = 0;
  double interval = 0.1;
};
CandidateView ViewOf(const core::CandidateSet& set);

struct SceneScores {
  std::string token;
  bool human_filter = false;  // whether the filter was applied to this scene
  std::vector<MetricScores> candidates;
  RawScores reference;  // PDM-Closed
  std::optional<MetricScores> human;
};

// Checks that a scene can be scored: a route centerline (given, or one that
// can be built from the route as PDM-Closed builds it), a PDM-Closed
// reference, and a human trajectory when the human filter applies. `where`
// names the scene in messages (its file).
void RequireScorable(const core::Scene& scene, const ScoreOptions& options,
                     const std::string& where);

// Tracks and scores every candidate of `scene`. With `previous` (the same
// candidate list 0.5 s earlier), candidate i is paired with previous
// candidate i for EC. Results do not depend on the thread count.
SceneScores ScoreScene(const core::Scene& scene, const ScoreOptions& options,
                       const core::Scene* previous = nullptr);

// The scene scored in several versions at once, from one tracking of each
// candidate (one SceneScores per version, in the order given).
std::vector<SceneScores> ScoreSceneVersions(const core::Scene& scene, const ScoreOptions& options,
                                            const std::vector<MetricVersion>& versions,
                                            const core::Scene* previous = nullptr);

// The same on candidates given apart from the scenes (their own are
// ignored): `candidates` for `scene` and `previous_candidates` for
// `previous`, which must be the same count. Checks each view's shape.
std::vector<SceneScores> ScoreSceneVersions(const core::Scene& scene,
                                            const CandidateView& candidates,
                                            const ScoreOptions& options,
                                            const std::vector<MetricVersion>& versions,
                                            const core::Scene* previous = nullptr,
                                            const CandidateView* previous_candidates = nullptr);

// Where a scene's candidates' boxes can reach, the region ScoreScene indexes
// (TrajectoryScorer's index_region): the box of their poses in the world
// frame, grown by the ego's half diagonal and 10 m of tracking error (points
// beyond it are answered exactly, only slower). Empty for scenes of fewer
// than 256 candidates, where indexing costs more than it saves.
std::optional<core::Aabb> CandidateRegion(const core::Scene& scene);
std::optional<core::Aabb> CandidateRegion(const core::Scene& scene,
                                          const CandidateView& candidates);

// Lower-level building block for harness code that scores its own
// trajectories: one scene's context plus a tracker.
class TrajectoryScorer {
 public:
  // With `index_region`, the context indexes its areas over that region
  // (SceneContext::IndexAreas): for scoring thousands of trajectories there.
  TrajectoryScorer(const core::Scene& scene, const EpdmsConfig& config,
                   const core::Aabb* index_region = nullptr);
  TrajectoryScorer(const TrajectoryScorer&) = delete;
  TrajectoryScorer& operator=(const TrajectoryScorer&) = delete;

  void Track(const core::Pose2* poses, int num_poses, double interval, TrackedStates* out) const;
  void Track(const core::Trajectory& t, TrackedStates* out) const {
    Track(t.poses.data(), static_cast<int>(t.poses.size()), t.interval, out);
  }
  RawScores Evaluate(const TrackedStates& states, bool with_history = true) const {
    return EvaluateTracked(context_, states, with_history);
  }
  const SceneContext& context() const { return context_; }

 private:
  SceneContext context_;
  const Tracker& tracker_;
};

// The tracker with NAVSIM's parameters, built once.
const Tracker& DefaultTracker();
// The same tracker starting from the ego's steering angle: the controller of
// a driven vehicle (closed loop, and planners forecasting their own drive).
const Tracker& DrivingTracker();

// Runs f(i) for i in [0, n) on `threads` threads (contiguous chunks claimed
// in order; f must only write to slot i). The first exception thrown by f
// stops the loop and is rethrown here.
void ParallelFor(int n, int threads, const std::function<void(int)>& f);

}  // namespace gtrs::metrics

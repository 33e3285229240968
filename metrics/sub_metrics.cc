#include "metrics/sub_metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "metrics/comfort.h"

namespace gtrs::metrics {

using core::Aabb;
using core::Quad;
using core::Vec2;

EgoAreaFlags ComputeEgoArea(const SceneContext& ctx, const Quad& box, Vec2 center) {
  EgoAreaFlags f;
  int covered = 0;
  for (const Vec2& c : box) covered += ctx.InDrivableArea(c);
  f.non_drivable = covered < 4;
  // Lanes touched by any corner; is there one holding all four?
  int touched[16];
  int touch_count[16];
  int n_touched = 0;
  bool overflow = false;
  for (const Vec2& c : box) {
    ctx.ForEachLaneContaining(c, [&](int lane) {
      for (int k = 0; k < n_touched; ++k)
        if (touched[k] == lane) {
          ++touch_count[k];
          return;
        }
      if (n_touched == 16) {
        overflow = true;
        return;
      }
      touched[n_touched] = lane;
      touch_count[n_touched++] = 1;
    });
  }
  bool single = false;
  for (int k = 0; k < n_touched; ++k) single |= touch_count[k] == 4;
  f.multiple_lanes = (n_touched > 1 || overflow) && !single;
  f.oncoming = !ctx.InOnRouteLane(center);
  return f;
}

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Per-candidate lazily computed ego-area flags.
class EgoAreas {
 public:
  EgoAreas(const SceneContext& ctx, const std::array<Quad, kNumStates>& boxes)
      : ctx_(ctx), boxes_(boxes) {}

  bool NonDrivable(int t) {
    if (non_drivable_[t] < 0) {
      int covered = 0;
      for (int k = 0; k < 4; ++k) covered += ctx_.InDrivableArea(boxes_[t][k], &hint_[k]);
      non_drivable_[t] = covered < 4;
    }
    return non_drivable_[t];
  }
  bool MultipleLanes(int t) {
    if (multiple_[t] < 0) multiple_[t] = ComputeEgoArea(ctx_, boxes_[t], {}).multiple_lanes;
    return multiple_[t];
  }
  bool MultipleLanesOrNonDrivable(int t) { return MultipleLanes(t) || NonDrivable(t); }

 private:
  const SceneContext& ctx_;
  const std::array<Quad, kNumStates>& boxes_;
  int hint_[4] = {-1, -1, -1, -1};  // per corner: the drivable polygon that held it last
  std::array<int8_t, kNumStates> non_drivable_ = Filled();
  std::array<int8_t, kNumStates> multiple_ = Filled();
  static std::array<int8_t, kNumStates> Filled() {
    std::array<int8_t, kNumStates> a;
    a.fill(-1);
    return a;
  }
};

Quad Translate(const Quad& q, Vec2 d) { return {q[0] + d, q[1] + d, q[2] + d, q[3] + d}; }

// Objects found not at fault for this candidate; few, so a short list.
class IgnoreList {
 public:
  bool Has(int i) const { return std::find(ids_.begin(), ids_.end(), i) != ids_.end(); }
  void Add(int i) { ids_.push_back(i); }

 private:
  std::vector<int> ids_;
};

}  // namespace

RawScores EvaluateTracked(const SceneContext& ctx, const TrackedStates& s, bool with_history) {
  const EpdmsConfig& cfg = ctx.config();
  const core::VehicleParams vehicle =
      cfg.box_from_scene_vehicle ? ctx.ego().vehicle : core::VehicleParams{};
  RawScores r;

  // Ego geometry per state.
  std::array<Quad, kNumStates> box;
  std::array<Aabb, kNumStates> aabb;
  std::array<Vec2, kNumStates> center;
  std::array<double, kNumStates> speed, cos_h, sin_h;
  const double d = vehicle.rear_axle_to_center();
  Aabb swept;
  for (int t = 0; t < kNumStates; ++t) {
    cos_h[t] = s.trig_valid ? s.cos_heading[t] : std::cos(s.heading[t]);
    sin_h[t] = s.trig_valid ? s.sin_heading[t] : std::sin(s.heading[t]);
    center[t] = {s.x[t] + d * cos_h[t], s.y[t] + d * sin_h[t]};
    box[t] = core::BoxCorners(center[t], cos_h[t], sin_h[t], vehicle.half_length(),
                              vehicle.half_width());
    aabb[t] = core::QuadBox(box[t]);
    speed[t] = std::hypot(s.vx[t], s.vy[t]);
    swept.Extend(aabb[t]);
  }
  // TTC boxes reach up to 0.9 s ahead along the heading.
  const double max_lookahead_s = (cfg.ttc_lookaheads - 1) * cfg.ttc_lookahead_stride * kDt;
  for (int t = 0; t <= cfg.ttc_last_state; ++t) {
    const Vec2 shift{cos_h[t] * speed[t] * max_lookahead_s, sin_h[t] * speed[t] * max_lookahead_s};
    Aabb b = aabb[t];
    b.min_x += shift.x;
    b.max_x += shift.x;
    b.min_y += shift.y;
    b.max_y += shift.y;
    swept.Extend(b);
  }
  // Broad phase: objects whose sweep meets the ego's. Per-thread scratch
  // keeps the hot path free of allocations.
  const auto& objects = ctx.objects();
  thread_local std::vector<int> near_list;
  near_list.clear();
  for (int i = 0; i < static_cast<int>(objects.size()); ++i)
    if (objects[i].swept.Overlaps(swept)) near_list.push_back(i);

  EgoAreas areas(ctx, box);

  // --- NC (pdm_scorer._calculate_no_at_fault_collision). ---
  {
    IgnoreList ignored;
    for (int t = 0; t < kNumStates && r.nc > 0.0; ++t) {
      for (int i : near_list) {
        const ObjectTrack& o = objects[i];
        if (!o.present[t] || !o.aabb[t].Overlaps(aabb[t]) || ignored.Has(i)) continue;
        if (!core::QuadsIntersect(box[t], o.box[t])) continue;
        bool at_fault;
        if (speed[t] <= cfg.nc_stopped_speed_mps) {
          at_fault = false;  // stopped ego
        } else if (o.stopped) {
          at_fault = true;
        } else if (core::RelativeAngle(s.x[t], s.y[t], s.heading[t], o.center[t],
                                       cfg.clamp_relative_angle) >
                   cfg.behind_angle_deg * kDegToRad) {
          at_fault = false;  // rear-ended
        } else if (core::SegmentIntersectsQuad(box[t][0], box[t][3], o.box[t])) {
          at_fault = true;  // front bumper
        } else {
          at_fault = areas.MultipleLanesOrNonDrivable(t);  // lateral
        }
        if (at_fault) {
          r.nc = std::min(r.nc, core::IsAgent(o.type) ? 0.0 : cfg.static_collision_score);
          if (r.first_at_fault_step < 0) {
            r.first_at_fault_step = t;
            r.nc_object = i;
          }
        } else {
          ignored.Add(i);
        }
      }
    }
  }

  // --- DAC. ---
  for (int t = 0; t < kNumStates; ++t) {
    if (areas.NonDrivable(t)) {
      r.dac = 0.0;
      r.dac_step = t;
      break;
    }
  }

  // --- TLC: the box meets a red on-route connector. ---
  for (int t = 0; t < kNumStates && r.tlc > 0.0; ++t) {
    for (int k : ctx.RedLightsAt(t)) {
      if (core::QuadIntersectsPolygon(box[t], ctx.red_light(k))) {
        r.tlc = 0.0;
        r.tlc_step = t;
        r.tlc_light = k;
        break;
      }
    }
  }

  // Centre in an intersection, shared by DDC and LK.
  std::array<bool, kNumStates> in_intersection;
  int intersection_hint = -1, lane_hint = -1;
  for (int t = 0; t < kNumStates; ++t)
    in_intersection[t] = ctx.InIntersection(center[t], &intersection_hint);

  // --- DDC: oncoming displacement over a sliding 1 s window. ---
  {
    std::array<double, kNumStates> progress{};
    bool any = false;
    for (int t = 1; t < kNumStates; ++t) {
      if ((cfg.ddc_skips_intersections && in_intersection[t]) ||
          ctx.InOnRouteLane(center[t], &lane_hint))
        continue;
      progress[t] = core::Norm(center[t] - center[t - 1]);
      any = true;
    }
    double worst = 0.0;
    for (int t = 0; any && t < kNumStates; ++t) {
      double sum = 0.0;
      for (int k = std::max(0, t - cfg.ddc_window_steps); k <= t; ++k) sum += progress[k];
      worst = std::max(worst, sum);
    }
    r.ddc = worst < cfg.ddc_compliance_m ? 1.0 : worst < cfg.ddc_violation_m ? 0.5 : 0.0;
    r.ddc_oncoming_m = worst;
  }

  // --- Raw progress along the centerline. ---
  {
    const core::Polyline& line = ctx.centerline();
    r.progress_m = std::max(0.0, line.Project(center[kNumStates - 1]) - line.Project(center[0]));
  }

  // --- TTC (pdm_scorer._calculate_ttc). ---
  {
    IgnoreList ignored;
    for (int t = 0; t <= cfg.ttc_last_state && r.ttc > 0.0; ++t) {
      if (speed[t] < cfg.ttc_stopped_speed_mps) continue;
      const Vec2 dir{cos_h[t] * speed[t], sin_h[t] * speed[t]};
      for (int l = 0; l < cfg.ttc_lookaheads && r.ttc > 0.0; ++l) {
        const int f = l * cfg.ttc_lookahead_stride;
        const int step = t + f;
        const double dt_s = f * kDt;
        const Vec2 shift = dt_s * dir;
        const Quad moved = Translate(box[t], shift);
        Aabb moved_box = aabb[t];
        moved_box.min_x += shift.x;
        moved_box.max_x += shift.x;
        moved_box.min_y += shift.y;
        moved_box.max_y += shift.y;
        for (int i : near_list) {
          const ObjectTrack& o = objects[i];
          if (!o.present[step] || !o.aabb[step].Overlaps(moved_box) || ignored.Has(i)) continue;
          if (!core::QuadsIntersect(moved, o.box[step])) continue;
          const double angle = core::RelativeAngle(s.x[t], s.y[t], s.heading[t], o.center[step],
                                                   cfg.clamp_relative_angle);
          const bool ahead = angle < cfg.ahead_angle_deg * kDegToRad;
          const bool behind = angle > cfg.behind_angle_deg * kDegToRad;
          if (ahead || (!behind && (areas.MultipleLanesOrNonDrivable(t) ||
                                    ctx.InIntersection({s.x[t], s.y[t]})))) {
            r.ttc = 0.0;
            r.ttc_step = t;
            r.ttc_object = i;
            break;
          }
          ignored.Add(i);
        }
      }
    }
  }

  // --- LK: more than 0.5 m off the centerline for 2 s, intersections aside. ---
  {
    int consecutive = 0, segment_hint = -1;
    for (int t = 0; t < kNumStates; ++t) {
      if (in_intersection[t]) continue;
      if (!ctx.NearCenterline(center[t], &segment_hint))
        ++consecutive;
      else
        consecutive = 0;
      if (consecutive >= cfg.lk_steps) {
        r.lk = 0.0;
        r.lk_step = t;
        break;
      }
    }
  }

  // --- HC (v1.1: C). ---
  if (cfg.tracked_comfort) {
    r.hc = TrackedComfortV1(s, cfg);
  } else if (with_history) {
    r.hc = HistoryComfort(ctx.history(), s, cfg);
  }
  return r;
}

}  // namespace gtrs::metrics

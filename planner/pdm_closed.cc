#include "planner/pdm_closed.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "metrics/epdms.h"
#include "metrics/scene_context.h"
#include "metrics/route_centerline.h"

namespace gtrs::planner {

using core::Pose2;
using core::Quad;
using core::Vec2;
using metrics::kNumStates;

namespace {

constexpr double kDt = metrics::kDt;

double SegmentPointDistance(Vec2 a, Vec2 b, Vec2 p) {
  const Vec2 ab = b - a;
  const double len = core::Dot(ab, ab);
  const double t = len > 0.0 ? std::clamp(core::Dot(p - a, ab) / len, 0.0, 1.0) : 0.0;
  return core::Norm(p - (a + t * ab));
}

// Distance between two closed polygon regions given as rings (0 if they meet).
double RingDistance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  const core::Polygon pa(a), pb(b);
  for (size_t i = 0, j = a.size() - 1; i < a.size(); j = i++)
    for (size_t k = 0, l = b.size() - 1; k < b.size(); l = k++)
      if (core::SegmentsIntersect(a[j], a[i], b[l], b[k])) return 0.0;
  if (core::DistanceToPolygon(pa, b[0]) == 0.0 || core::DistanceToPolygon(pb, a[0]) == 0.0) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0, j = a.size() - 1; i < a.size(); j = i++)
    for (const Vec2& p : b) best = std::min(best, SegmentPointDistance(a[j], a[i], p));
  for (size_t k = 0, l = b.size() - 1; k < b.size(); l = k++)
    for (const Vec2& p : a) best = std::min(best, SegmentPointDistance(b[l], b[k], p));
  return best;
}

// Distance from a ring to a polyline (0 if they meet).
double RingLineDistance(const std::vector<Vec2>& ring, const std::vector<Vec2>& line) {
  const core::Polygon poly(ring);
  for (size_t i = 0; i + 1 < line.size(); ++i)
    for (size_t k = 0, l = ring.size() - 1; k < ring.size(); l = k++)
      if (core::SegmentsIntersect(line[i], line[i + 1], ring[l], ring[k])) return 0.0;
  if (!line.empty() && core::DistanceToPolygon(poly, line[0]) == 0.0) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < line.size(); ++i)
    for (const Vec2& p : ring) best = std::min(best, SegmentPointDistance(line[i], line[i + 1], p));
  for (const Vec2& p : line) best = std::min(best, core::DistanceToPolygon(poly, p));
  return best;
}

Vec2 Centroid(const std::vector<Vec2>& ring) {
  double a2 = 0.0, cx = 0.0, cy = 0.0;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const double c = ring[j].x * ring[i].y - ring[i].x * ring[j].y;
    a2 += c;
    cx += (ring[j].x + ring[i].x) * c;
    cy += (ring[j].y + ring[i].y) * c;
  }
  return {cx / (3.0 * a2), cy / (3.0 * a2)};
}

std::vector<Vec2> QuadRing(const Quad& q) { return {q[0], q[1], q[2], q[3]}; }

}  // namespace

core::Scene ForecastScene(const core::Scene& scene, double radius_m, const metrics::Path& centerline) {
  core::Scene out = scene;
  out.history.clear();
  out.human.reset();
  out.route.centerline = centerline.poses();
  const core::EgoState& e = scene.ego;
  const double d = e.vehicle.rear_axle_to_center();
  const Vec2 ego_center{e.pose.x + d * std::cos(e.pose.heading), e.pose.y + d * std::sin(e.pose.heading)};
  out.objects.clear();
  constexpr double kEps = 1e-9;
  for (const core::SceneObject& o : scene.objects) {
    // The state at t = 0, if the object is there now.
    const auto& st = o.states;
    core::ObjectState now;
    if (st.size() == 1) {
      now = st[0];
    } else {
      if (st.front().t > kEps || st.back().t < -kEps) continue;
      size_t k = 0;
      while (k + 2 < st.size() && st[k + 1].t < -kEps) ++k;
      const double f = std::clamp((0.0 - st[k].t) / (st[k + 1].t - st[k].t), 0.0, 1.0);
      now.pose = {st[k].pose.x + f * (st[k + 1].pose.x - st[k].pose.x),
                  st[k].pose.y + f * (st[k + 1].pose.y - st[k].pose.y),
                  st[k].pose.heading + f * core::NormalizeAngle(st[k + 1].pose.heading - st[k].pose.heading)};
      now.vx = st[k].vx + f * (st[k + 1].vx - st[k].vx);
      now.vy = st[k].vy + f * (st[k + 1].vy - st[k].vy);
    }
    if (std::hypot(now.pose.x - ego_center.x, now.pose.y - ego_center.y) > radius_m) continue;
    core::SceneObject f = o;
    f.states.clear();
    const bool moving = core::IsAgent(o.type);
    for (int i = 0; i < kNumStates; ++i) {
      const double held = moving ? 2 * (i / 2) * kDt : 0.0;  // samples every 0.2 s
      f.states.push_back({i * kDt, {now.pose.x + now.vx * held, now.pose.y + now.vy * held, now.pose.heading},
                          now.vx, now.vy});
    }
    out.objects.push_back(std::move(f));
  }
  for (core::TrafficLight& l : out.traffic_lights) {
    core::LightState state = core::LightState::kUnknown;
    for (const auto& entry : l.states)
      if (entry.t <= kEps) state = entry.state;
    l.states = {{0.0, state}};
  }
  return out;
}

PdmClosedPlanner::PdmClosedPlanner(PdmClosedConfig config) : config_(std::move(config)) {}

core::Trajectory PdmClosedPlanner::Plan(const PlannerInput& input) {
  const core::Scene& scene = input.scene;
  const core::EgoState& ego = scene.ego;
  const core::VehicleParams& vehicle = ego.vehicle;
  const metrics::RouteCenterline route = metrics::BuildRouteCenterline(scene);
  centerline_ = route.path;
  const double speed_limit = route.start_lane && route.start_lane->speed_limit_mps
                                 ? *route.start_lane->speed_limit_mps
                                 : config_.fallback_speed_mps;

  const core::Scene forecast = ForecastScene(scene, config_.map_radius_m, centerline_);
  metrics::EpdmsConfig scoring = config_.scoring;
  metrics::TrajectoryScorer scorer(forecast, scoring);
  const metrics::SceneContext& ctx = scorer.context();
  const core::Quad ego_box_now = ctx.ego_box_now();

  std::vector<metrics::Path> paths = {centerline_};
  for (double off : config_.lateral_offsets_m) paths.push_back(centerline_.Offset(off));
  std::vector<double> targets;
  for (double f : config_.speed_limit_fractions) targets.push_back(f * speed_limit);
  const double max_target = *std::max_element(targets.begin(), targets.end());
  const double sqrt_ab = std::sqrt(config_.accel_max_mps2 * config_.decel_max_mps2);

  // Red lights the ego is already inside are not leads (NAVSIM's collided ids).
  auto red_ignored = [&](int k) {
    const core::Polygon& p = ctx.red_light(k);
    for (const Vec2& c : ego_box_now)
      if (!core::PolygonContainsStrict(p, c)) return false;
    return true;
  };

  proposals_.clear();
  for (size_t lat = 0; lat < paths.size(); ++lat) {
    const metrics::Path& path = paths[lat];
    const size_t n_pol = targets.size();
    std::vector<std::array<double, kNumStates>> progress(n_pol), speed(n_pol);
    std::vector<std::array<Pose2, kNumStates>> poses(n_pol);
    // Lead per policy: progress, velocity, rear length; zero before the first refresh (NAVSIM).
    std::vector<std::array<double, 3>> lead(n_pol, {0.0, 0.0, 0.0});
    const double start = path.Project({ego.pose.x, ego.pose.y});
    for (size_t p = 0; p < n_pol; ++p) {
      progress[p][0] = start;
      speed[p][0] = ego.vx;
      poses[p][0] = path.Interpolate(start);
    }
    const std::vector<Vec2> corridor = path.Substring(start, start + std::abs(max_target) * config_.corridor_horizon_s);
    const double half_width = vehicle.half_width();
    for (int t = 1; t < kNumStates; ++t) {
      if (t % config_.lead_update_steps == 0) {
        // Objects and red lights in the corridor now, with their progress.
        struct Candidate {
          std::vector<Vec2> ring;
          double progress;
          double speed_along;  // filled per policy (depends on ego heading)
          int object = -1;     // -1: red light or static
          double heading = 0.0, speed = 0.0;
        };
        std::vector<Candidate> in_corridor;
        for (size_t i = 0; i < ctx.objects().size(); ++i) {
          const metrics::ObjectTrack& o = ctx.objects()[i];
          if (!o.present[t]) continue;
          const std::vector<Vec2> ring = QuadRing(o.box[t]);
          if (RingLineDistance(ring, corridor) > half_width) continue;
          Candidate c{ring, path.Project(o.center[t]), 0.0, core::IsAgent(o.type) ? static_cast<int>(i) : -1};
          // Velocity and heading of the object now (its first record, as NAVSIM's unique objects).
          const core::SceneObject& so = forecast.objects[i];
          c.heading = so.states.front().pose.heading;
          c.speed = std::hypot(so.states.front().vx, so.states.front().vy);
          in_corridor.push_back(std::move(c));
        }
        for (int k : ctx.RedLightsAt(t)) {
          if (red_ignored(k)) continue;
          const std::vector<Vec2>& ring = ctx.red_light(k).ring;
          if (RingLineDistance(ring, corridor) > half_width) continue;
          in_corridor.push_back({ring, path.Project(Centroid(ring)), 0.0, -1});
        }
        for (size_t p = 0; p < n_pol; ++p) {
          const double ego_progress = progress[p][t - 1];
          double nearest = std::numeric_limits<double>::infinity();
          const Candidate* lead_obj = nullptr;
          const Pose2& prev = poses[p][t - 1];
          const std::vector<Vec2> ego_ring = QuadRing(metrics::EgoBox(vehicle, prev.x, prev.y, prev.heading));
          for (const Candidate& c : in_corridor) {
            if (!(c.progress > ego_progress)) continue;
            const double dist = RingDistance(ego_ring, c.ring);
            if (dist < nearest) {
              nearest = dist;
              lead_obj = &c;
            }
          }
          if (lead_obj) {
            double v = 0.0;
            if (lead_obj->object >= 0) v = lead_obj->speed * std::cos(core::NormalizeAngle(lead_obj->heading - prev.heading));
            lead[p] = {ego_progress + nearest, v, 0.0};
          } else {
            lead[p] = {path.length(), 0.0, 0.5 * (vehicle.front_length + vehicle.rear_length)};
          }
        }
      }
      for (size_t p = 0; p < n_pol; ++p) {
        // IDM (batch_idm_policy.py::propagate), explicit Euler.
        const double x = progress[p][t - 1], v = speed[p][t - 1];
        const double s_star = config_.min_gap_m + v * config_.headway_s + v * (v - lead[p][1]) / (2.0 * sqrt_ab);
        const double s_alpha = std::max(lead[p][0] - x - lead[p][2], config_.min_gap_m);
        double a = config_.accel_max_mps2 *
                   (1.0 - std::pow(v / targets[p], 10.0) - (s_star / s_alpha) * (s_star / s_alpha));
        a = std::clamp(a, -config_.decel_max_mps2, config_.accel_max_mps2);
        progress[p][t] = x + kDt * v;
        speed[p][t] = v + kDt * a;
        poses[p][t] = path.Interpolate(progress[p][t]);
      }
    }
    for (size_t p = 0; p < n_pol; ++p) {
      Proposal prop;
      prop.lateral = static_cast<int>(lat);
      prop.target_speed_mps = targets[p];
      for (int t = 0; t < kNumStates; ++t) prop.poses[t] = poses[p][t];
      proposals_.push_back(prop);
    }
  }

  // Track and score every proposal (HC = 1 inside the planner, no EC), from
  // the ego's steering angle: the planner forecasts the car it drives.
  metrics::TrackedStates tracked;
  double best_masked = 0.0;
  for (Proposal& prop : proposals_) {
    metrics::DrivingTracker().Track(ego, prop.poses, &tracked);
    prop.raw = scorer.Evaluate(tracked, /*with_history=*/false);
    best_masked = std::max(best_masked, prop.raw.progress_m * prop.raw.Multiplicative());
  }
  choice_ = 0;
  for (size_t i = 0; i < proposals_.size(); ++i) {
    Proposal& prop = proposals_[i];
    prop.ep = best_masked > scoring.ep_distance_threshold_m
                  ? std::clamp(prop.raw.progress_m / best_masked, 0.0, 1.0)
                  : 1.0;
    metrics::MetricScores m;
    m.nc = prop.raw.nc;
    m.dac = prop.raw.dac;
    m.ddc = prop.raw.ddc;
    m.tlc = prop.raw.tlc;
    m.ep = prop.ep;
    m.ttc = prop.raw.ttc;
    m.lk = prop.raw.lk;
    m.hc = prop.raw.hc;
    prop.score = metrics::CombineEpdms(m, scoring.weights);
    if (prop.score > proposals_[choice_].score) choice_ = static_cast<int>(i);
  }

  core::Trajectory out;
  out.interval = kDt;
  const Proposal& pick = proposals_[choice_];
  const int hit = pick.raw.first_at_fault_step;
  const double ego_speed = std::hypot(ego.vx, ego.vy);
  if (hit >= 0 && hit * kDt <= config_.emergency_time_s && ego_speed <= config_.emergency_max_speed_mps) {
    // pdm_emergency_brake.py: a constant correcting speed straight ahead.
    double correcting;
    if (ego.vx > 0.2) {
      const double u = std::clamp(10.0 * -ego.vx, config_.scoring.hc_min_lon_accel, config_.scoring.hc_max_lon_accel);
      correcting = 11.0 / 10.0 * (ego.vx + u);
    } else {
      correcting = std::clamp(4.0 * -ego.vx - ego.ax, config_.scoring.hc_min_lon_accel, config_.scoring.hc_max_lon_accel);
    }
    for (int t = 1; t < kNumStates; ++t) out.poses.push_back({correcting * t * kDt, 0.0, 0.0});
    choice_ = -1;
    return out;
  }
  // The pick's poses in the ego frame.
  const double c = std::cos(ego.pose.heading), s = std::sin(ego.pose.heading);
  for (int t = 1; t < kNumStates; ++t) {
    const Pose2& g = pick.poses[t];
    const double dx = g.x - ego.pose.x, dy = g.y - ego.pose.y;
    out.poses.push_back({c * dx + s * dy, -s * dx + c * dy, core::NormalizeAngle(g.heading - ego.pose.heading)});
  }
  return out;
}

}  // namespace gtrs::planner

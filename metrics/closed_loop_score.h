#pragma once

// nuPlan's closed-loop score (CLS, nuplan-devkit v1.2, the
// closed_loop_reactive_agents_weighted_average aggregator) of one driven
// drive, as a pure function of the drive, the other road users and the map.
//
//   score = NC x DAC x DDC x MP x (5 EP + 5 TTC + 4 SLC + 2 C) / (5 + 5 + 4 + 2)
//
// nuPlan's aggregator multiplies the `multiple_metrics` and takes the
// weighted average of every other metric that has a score (the low-level
// ones such as ego_jerk have none, so only these four are averaged).
//
// Per metric: nuPlan's definition, its thresholds in the closed-loop
// config, and what this implementation adapts.
//
// NC  no_ego_at_fault_collisions (multiplier)
//   nuPlan: ego box against every object box at each step (radius pre-check,
//     then shapely intersects, touching counts); an object collides once, at
//     its first step, and is then dropped. Type: ego speed <= 0.05 m/s ->
//     stopped ego; object static or speed <= 0.05 -> stopped track; object
//     centre > 150 deg off the rear-axle heading -> active rear; front bumper
//     (FL-FR) touching the object -> active front; else active lateral.
//     At fault: stopped track, active front, and active lateral while the
//     ego's corners are not in one common or connected lane / connector.
//     Score 1 with no at-fault collision, else the product over VRUs,
//     vehicles and objects of max(0, 1 - n / (max + 1)).
//   thresholds: max VRU 0, vehicle 0, object 1 (one object hit -> 0.5).
//   here: pedestrian, bicycle = VRU; vehicle = vehicle; static = object (not
//     an agent: speed 0, always stopped). Lanes / connectors are Map::lanes
//     (connector flag), successors their outgoing edges, incoming edges
//     derived. nuPlan's corner lane tracking (extract_corners_route with its
//     candidate sets) and common / connected test are reproduced. Where
//     nuPlan asserts one lane per point, the first in map order is taken.
//
// DAC drivable_area_compliance (multiplier)
//   nuPlan: a corner is outside when no lane / connector holds it and the
//     DRIVABLE_AREA layer does not contain it; it is far when no lane /
//     connector of the box centre is within the threshold and the nearest
//     drivable-area polygon is >= threshold away. 0 once a corner was far.
//   thresholds: 0.3 m.
//   here: DRIVABLE_AREA = non-connector roadblocks, intersections, car parks
//     and drivable_areas (docs/scene-format.md). The centre's lanes come from
//     nuPlan's get_route (candidates, outgoing edges, the 5 m connector rule,
//     remove_extra_lane_connectors), reproduced.
//
// DDC driving_direction_compliance (multiplier)
//   nuPlan: per step, the centre's progress along its lane's / connector's
//     baseline (projection difference; 0 on entering another one, 0 off
//     lanes); summed over the last n + 1 steps, n = horizon / dt; m = -(min
//     of the sums). 1 if m < 2 m, 0.5 if m < 6 m, else 0.
//   thresholds: 2 m, 6 m, horizon 1 s (n = 10: 1.1 s of travel).
//   here: baseline = Lane::centerline; n from the nominal 0.1 s step.
//
// MP  ego_is_making_progress (multiplier)
//   nuPlan: 1 if EP's ratio (below) >= the threshold, else 0.
//   thresholds: 0.2.
//
// EP  ego_progress_along_expert_route (weight 5)
//   nuPlan: the expert's route = the roadblocks of its lanes / connectors
//     (get_route of its centres); ego and expert centre progress, summed per
//     frame along those roadblocks' baselines. 0 if ego progress < -2 m, else
//     min(1, max(ego, 2 m) / max(expert, 2 m)).
//   thresholds: 2 m.
//   here: the route is the expert's driven path: a polyline of its box
//     centres; each progress = projection of the last centre minus that of
//     the first (the per-frame sum telescopes). input.route_roadblocks is
//     not read: nuPlan's closed-loop metrics never use the mission route.
//
// TTC time_to_collision_within_bound (weight 5)
//   nuPlan: per step, 0 at a step with an at-fault collision; none (inf)
//     when the ego is stopped (speed <= 0.005 m/s) or no object qualifies.
//     Objects: not collided at or before this step, and centre within 30 deg
//     of the rear-axle heading, or (corners not in a common / connected lane,
//     or rear axle in an intersection) and not beyond 150 deg. The ego's box
//     and the objects move at constant speed along their headings; their
//     boxes elongated over the horizon must overlap; then all step forward by
//     dt for t = dt, 2 dt, ... < horizon, and the first t at which boxes
//     overlap is the TTC. 1 if every step's TTC > bound, else 0.
//   thresholds: dt 0.1 s, horizon 3 s, bound 0.95 s.
//   here: an object moves along its box heading at |(vx, vy)| (nuPlan's
//     tracks do the same); static objects stand still.
//
// SLC speed_limit_compliance (weight 4)
//   nuPlan: per step, overspeed = speed - limit when > 0, the limit being the
//     centre's lane's, or on connectors the largest of their incoming and
//     outgoing lanes'; none off lanes or when a limit is missing or 0.
//     1 without overspeed, else max(0, 1 - sum(overspeed) dt / (2.23 x
//     duration)).
//   thresholds: 2.23 m/s.
//   here: speed = |(vx, vy)| at the rear axle (DynamicCarState.speed). A
//     connector with no neighbour lanes has no limit (nuPlan: max([]) fails).
//
// C   ego_is_comfortable (weight 2)
//   nuPlan: every sample strictly within the bounds, for: longitudinal
//     (centre) and lateral acceleration, savgol(min(8, n), 2); jerk of the
//     acceleration magnitude and longitudinal jerk, savgol(min(15, n), 2,
//     deriv 1) of the filtered acceleration; yaw rate and yaw acceleration,
//     savgol(min(5, n), 2 resp. 3, deriv 1 resp. 2) of the unwrapped heading.
//     Each rounded to 8 decimals; delta = the mean time step.
//   thresholds: lon accel (-4.05, 2.40) m/s^2, lat accel 4.89 m/s^2, jerk
//     8.37 m/s^3, lon jerk 4.13 m/s^3, yaw rate 0.95 rad/s, yaw accel
//     1.93 rad/s^2.
//   here: centre acceleration = (ax + d w^2 + d alpha, ay) from the rear
//     axle's, d = rear axle to centre, w and alpha from ClsEgoState (0 when
//     the caller leaves them); the magnitude is the rear axle's, as nuPlan's
//     DynamicCarState.acceleration. Filters: metrics/savgol.h (scipy's).
//
// Other adaptations: step indices stand for nuPlan's timestamps; the ego's
// box is VehicleParams' (Pacifica by default) around the rear axle; the
// expert has the same box.

#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/scene.h"

namespace gtrs::metrics {

// One driven step, 0.1 s apart.
struct ClsEgoState {
  double t_s = 0.0;
  core::Pose2 rear_axle;                // global
  double vx_mps = 0.0, vy_mps = 0.0;    // rear axle, ego frame
  double ax_mps2 = 0.0, ay_mps2 = 0.0;  // rear axle, ego frame
  // nuPlan shifts the longitudinal acceleration to the box centre with these;
  // leave 0 when unknown (the shift is d w^2 + d alpha, small at driving rates).
  double yaw_rate_radps = 0.0;
  double yaw_accel_radps2 = 0.0;
};

// Another road user or a static object at one step.
struct ClsObject {
  std::string id;  // stable over the drive: a collision counts once per id
  core::ObjectType type = core::ObjectType::kVehicle;
  double length_m = 0.0, width_m = 0.0;
  core::Pose2 center;                 // box centre, global
  double vx_mps = 0.0, vy_mps = 0.0;  // global; ignored for static objects
};

struct ClsInput {
  std::vector<ClsEgoState> ego;                 // the drive, t0 first, >= 4 steps
  std::vector<std::vector<ClsObject>> objects;  // objects[k]: everything else at ego[k]'s time
  core::VehicleParams vehicle;                  // the ego box
  core::Map map;                                // lanes, roadblocks, intersections, car parks
  std::vector<std::string> route_roadblocks;    // the ego's route; not read by CLS (see above)
  std::vector<core::Pose2> expert;              // the expert's drive (rear axle, 0.1 s), >= 1
};

struct ClsScores {
  // Multipliers.
  double no_at_fault_collisions = 1.0;
  double drivable_area_compliance = 1.0;
  double driving_direction_compliance = 1.0;
  double making_progress = 1.0;
  // Weighted.
  double ttc_within_bound = 1.0;
  double speed_limit_compliance = 1.0;
  double progress_along_expert_route = 1.0;
  double comfortable = 1.0;
  double score = 1.0;  // multipliers' product x weighted average

  // What the scores came from.
  int collisions = 0;  // objects the ego touched, at fault or not
  int at_fault_collisions_vru = 0;
  int at_fault_collisions_vehicle = 0;
  int at_fault_collisions_object = 0;
  int first_at_fault_step = -1;  // -1: none
  double min_ttc_s = 0.0;        // infinity when no step had a TTC
  double ego_progress_m = 0.0;
  double expert_progress_m = 0.0;
  double max_wrong_way_m = 0.0;  // DDC's largest backward travel over its window
};

// Every threshold and weight; the defaults are nuPlan v1.2's closed-loop
// configuration (script/config/common/simulation_metric/*, the aggregator).
struct ClsConfig {
  // no_ego_at_fault_collisions
  int max_collisions_vru = 0;
  int max_collisions_vehicle = 0;
  int max_collisions_object = 1;
  double collision_stopped_speed_mps = 5e-2;  // ego and object, collision typing
  double behind_angle_deg = 150.0;            // is_agent_behind
  double ahead_angle_deg = 30.0;              // is_agent_ahead (TTC)
  // drivable_area_compliance
  double dac_max_violation_m = 0.3;
  // get_route: a stray connector step keeps the previous connectors this near
  double route_connector_proximity_m = 5.0;
  // driving_direction_compliance
  double ddc_compliance_threshold_m = 2.0;
  double ddc_violation_threshold_m = 6.0;
  double ddc_time_horizon_s = 1.0;
  // ego_progress_along_expert_route and ego_is_making_progress
  double progress_threshold_m = 2.0;
  double min_progress_ratio = 0.2;
  // time_to_collision_within_bound
  double ttc_time_step_s = 0.1;
  double ttc_time_horizon_s = 3.0;
  double ttc_least_min_s = 0.95;
  double ttc_stopped_speed_mps = 5e-3;
  // speed_limit_compliance
  double max_overspeed_mps = 2.23;
  // ego_is_comfortable
  double min_lon_accel_mps2 = -4.05;
  double max_lon_accel_mps2 = 2.40;
  double max_abs_lat_accel_mps2 = 4.89;
  double max_abs_jerk_mps3 = 8.37;
  double max_abs_lon_jerk_mps3 = 4.13;
  double max_abs_yaw_rate_radps = 0.95;
  double max_abs_yaw_accel_radps2 = 1.93;
  // Aggregator weights (default 1.0 for any other metric; there is none).
  double weight_progress = 5.0;
  double weight_ttc = 5.0;
  double weight_speed_limit = 4.0;
  double weight_comfort = 2.0;
};

// Throws core::InputError ("cls config") listing every bad field.
void ValidateClsConfig(const ClsConfig& config);

// Throws core::InputError (where "cls input", what names the field and index)
// on an empty or too short drive, objects not one list per step, non-finite
// values, negative object sizes, steps not 0.1 s apart or no expert; and on a
// bad config as ValidateClsConfig.
ClsScores ClosedLoopScore(const ClsInput& input, const ClsConfig& config = {});

// The aggregator alone: multipliers' product x weighted average of the four
// weighted metrics (0 when the weights sum to 0, as nuPlan).
double CombineCls(const ClsScores& scores, const ClsConfig& config = {});

}  // namespace gtrs::metrics

#pragma once

// Weights and thresholds of the extended PDM score. Defaults are NAVSIM v2's
// (navsim PDMScorerConfig, pdm_comfort_metrics.py, nuPlan v1.2 idm utils);
// see docs/epdms.md. Any deviation from NAVSIM is a named option here whose
// default is NAVSIM's behaviour.

namespace gtrs::metrics {

struct EpdmsWeights {
  double ep = 5.0;
  double ttc = 5.0;
  double lk = 2.0;
  double hc = 2.0;
  double ec = 2.0;
};

struct EpdmsConfig {
  EpdmsWeights weights;

  double map_radius_m = 100.0;  // map polygons considered around the ego
  // The ego box the sub-metrics check: NAVSIM's PDMScorer is built with the
  // Pacifica's parameters whatever the ego is (its tracker's bicycle uses the
  // ego's own); true scores the scene's ego.vehicle box instead.
  bool box_from_scene_vehicle = false;
  // NC
  double nc_stopped_speed_mps = 0.05;   // ego and object "stopped" (nuPlan v1.2)
  double static_collision_score = 0.5;  // at-fault hit with a static object
  double ahead_angle_deg = 30.0;
  double behind_angle_deg = 150.0;
  // DDC
  int ddc_window_steps = 10;  // 1.0 s: displacements t-10 ... t
  double ddc_compliance_m = 2.0;
  double ddc_violation_m = 6.0;
  // TTC
  double ttc_stopped_speed_mps = 5e-3;
  int ttc_last_state = 31;       // states 0 ... 31
  int ttc_lookahead_stride = 3;  // look-aheads 0, 0.3, 0.6, 0.9 s
  int ttc_lookaheads = 4;
  // EP
  double ep_distance_threshold_m = 5.0;
  // LK
  double lk_deviation_m = 0.5;
  int lk_steps = 20;  // 2.0 s
  // HC bounds (strict)
  double hc_min_lon_accel = -4.05;
  double hc_max_lon_accel = 2.40;
  double hc_max_abs_lat_accel = 4.89;
  double hc_max_abs_jerk = 8.37;
  double hc_max_abs_lon_jerk = 4.13;
  double hc_max_abs_yaw_accel = 1.93;
  double hc_max_abs_yaw_rate = 0.95;
  // EC thresholds on the RMS of differences (inclusive)
  double ec_accel = 0.7;
  double ec_jerk = 0.5;
  double ec_yaw_rate = 0.1;
  double ec_yaw_accel = 0.1;

  // NAVSIM v1.1's scorer where it differs from v2's (PdmsV1Config sets these
  // for navsim-v1-pdms): DDC counts junction steps, TTC looks from all 41
  // states, and the HC slot holds v1.1's comfort of the tracked states.
  bool ddc_skips_intersections = true;
  bool tracked_comfort = false;

  // Documented deviation from NAVSIM: clamp the dot product before arccos in
  // the relative angle of an object (NAVSIM can get NaN for an object exactly
  // on the ego's heading line, and then sees it neither ahead nor behind).
  bool clamp_relative_angle = true;
};

}  // namespace gtrs::metrics

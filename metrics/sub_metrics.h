#pragma once

// The per-trajectory sub-metrics of EPDMS on tracked states (NAVSIM's
// pdm_scorer.py): NC, DAC, DDC, TLC, raw ego progress, TTC, LK and HC. EP
// normalisation, EC and the final score need more than one trajectory and
// live in metrics/epdms.h.

#include "metrics/scene_context.h"
#include "metrics/tracker.h"

namespace gtrs::metrics {

struct RawScores {
  double nc = 1.0;               // {0, 0.5, 1}
  double dac = 1.0;              // {0, 1}
  double ddc = 1.0;              // {0, 0.5, 1}
  double tlc = 1.0;              // {0, 1}
  double progress_m = 0.0;       // raw progress along the route centerline, >= 0
  double ttc = 1.0;              // {0, 1}
  double lk = 1.0;               // {0, 1}
  double hc = 1.0;               // {0, 1}
  int first_at_fault_step = -1;  // state index of the first at-fault collision, -1 if none
  // Where failing sub-metrics failed first, for diagnostics (state index, or
  // -1 where the sub-metric passed) and what they met.
  int nc_object = -1;  // index into SceneContext::objects()
  int dac_step = -1;
  int tlc_step = -1;
  int tlc_light = -1;  // index into SceneContext::red_light()
  int ttc_step = -1;
  int ttc_object = -1;          // index into SceneContext::objects()
  int lk_step = -1;             // the step at which 2 s off the centerline were reached
  double ddc_oncoming_m = 0.0;  // worst 1-s displacement outside on-route lanes

  double Multiplicative() const { return nc * dac * ddc * tlc; }
};

// Scores one tracked trajectory. `with_history` pads HC with the scene's
// logged past (NAVSIM scores the human reference without it).
RawScores EvaluateTracked(const SceneContext& context, const TrackedStates& states,
                          bool with_history = true);

// Per-step ego-area flags (pdm_scorer.py::_calculate_ego_area), exposed for
// tests and debugging.
struct EgoAreaFlags {
  bool multiple_lanes = false;
  bool non_drivable = false;
  bool oncoming = false;
};
EgoAreaFlags ComputeEgoArea(const SceneContext& context, const core::Quad& box, core::Vec2 center);

}  // namespace gtrs::metrics

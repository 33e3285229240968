#include "bench/replay.h"

#include <filesystem>
#include <sstream>

#include "bench/planners.h"
#include "bench/results/run_scores.h"
#include "bench/run_command.h"
#include "core/error.h"
#include "core/geometry.h"
#include "scenarios/suite_io.h"
#include "sim/closed_loop.h"
#include "sim/render/bev.h"
#include "sim/render/camera_rig.h"
#include "sim/render/degrade.h"
#include "sim/render/image_io.h"

namespace gtrs::bench {

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

}  // namespace

const ReplayedScene& Replay::Scene(const std::string& token) const {
  for (const ReplayedScene& s : scenes)
    if (s.scene.token == token) return s;
  throw core::InputError(token, "the replay made no such scene");
}

Replay ReplayScenario(const results::RunFolder& run, const std::string& run_name,
                      const std::string& scenario_name, const sim::WorldFactory& factory) {
  const ordered_json& m = run.manifest;
  const std::string where = run_name + ": manifest";
  const std::string suite_file = m["suite"].value("file", "");
  core::Require(
      !suite_file.empty() && fs::exists(suite_file), where,
      "its suite file '" + suite_file + "' is not here (replays run from the project root)");
  const scenarios::Suite suite = scenarios::LoadSuite(suite_file);
  core::Require(suite.hash == m["suite"].value("hash", ""), suite_file,
                "changed since run " + run_name + " was made (its hash differs): cannot replay it");
  const scenarios::Scenario* scenario = nullptr;
  for (const scenarios::Scenario& s : suite.scenarios)
    if (s.name == scenario_name) scenario = &s;
  core::Require(scenario != nullptr, where, "the suite has no scenario '" + scenario_name + "'");

  // The planner as the run built it.
  const ordered_json config = m["planner"].value("config", ordered_json::object());
  PlannerArgs pa;
  pa.checkpoint = config.value("checkpoint", pa.checkpoint);
  pa.vocab = config.value("vocab", pa.vocab);
  pa.variant = config.value("variant", pa.variant);
  pa.candidate_block = config.value("candidate_block", pa.candidate_block);
  pa.refined = config.value("refined", false);
  const ordered_json views = m.value("views", ordered_json::object());
  ViewArgs va;
  va.rotation_deg = views.value("rotation_deg", 0.0);
  va.pitch_deg = views.value("pitch_deg", 0.0);
  va.roll_deg = views.value("roll_deg", 0.0);
  if (views.contains("shift_m")) {
    const auto& d = views["shift_m"];
    if (d[0].get<double>() != 0.0 || d[1].get<double>() != 0.0 || d[2].get<double>() != 0.0) {
      std::ostringstream os;
      os.precision(17);
      os << d[0].get<double>() << "," << d[1].get<double>() << "," << d[2].get<double>();
      va.shift = os.str();
    }
  }
  if (views.contains("size"))
    va.view_size = std::to_string(views["size"][0].get<int>()) + "x" +
                   std::to_string(views["size"][1].get<int>());
  Replay out;
  out.views = SensorOptionsFor(va, suite);
  if (views.contains("degrade_stage1")) {
    out.views.stage1 = render::ParseDegradeSpec(views["degrade_stage1"].get<std::string>());
    out.views.stage2 = render::ParseDegradeSpec(views["degrade_stage2"].get<std::string>());
    if (views.contains("corruption"))
      out.views.corruption = render::ParseDegradeSpec(views["corruption"].get<std::string>());
  }
  out.views.back = views.value("back_view", false);
  pa.view_width = out.views.views.width;
  pa.view_height = out.views.views.height;
  const std::string planner_name = m["planner"].value("name", "");
  std::unique_ptr<planner::Planner> planner = MakePlanner(planner_name, pa);

  const ordered_json& o = m["options"];
  sim::EvalOptions eval;
  eval.reactive = o.value("traffic", "reactive") == "reactive";
  eval.human_filter = o.value("human_filter", true);
  eval.metrics = results::RowVersions(run);  // the versions the rows hold, in run order
  core::Require(!eval.metrics.empty(), run_name, "holds no scored scenes to replay");
  eval.map_radius_m = o.value("map_radius_m", eval.map_radius_m);
  if (o.contains("perturbation")) {
    const auto& p = o["perturbation"];
    eval.perturb_lateral_m = p.value("lateral_m", eval.perturb_lateral_m);
    eval.perturb_longitudinal_m = p.value("longitudinal_m", eval.perturb_longitudinal_m);
    eval.perturb_heading_rad = p.value("heading_rad", eval.perturb_heading_rad);
    eval.perturb_speed_mps = p.value("speed_mps", eval.perturb_speed_mps);
  }
  eval.planner_budget_s = o.value("planner_budget_s", eval.planner_budget_s);
  eval.planner_memory_mb = o.value("planner_memory_mb", eval.planner_memory_mb);
  std::shared_ptr<render::SensorRig> rig;
  if (planner->needs_cameras()) {
    rig = std::make_shared<render::SensorRig>(out.views);
    eval.cameras = [rig](const core::Scene& s, bool synthetic) {
      return rig->Render(s, synthetic);
    };
  }
  eval.on_scene = [&out](const core::Scene& s, const core::Trajectory& plan) {
    out.scenes.push_back({s, plan});
  };

  // Replay, then hold it to the record: the first version's rows of the
  // scenario, score for score.
  std::vector<sim::SceneRow> rows;
  std::string error;
  if (o.value("mode", "two-stage") == "closed-loop") {
    const sim::ClosedLoopResult r = sim::RunClosedLoop(*scenario, factory, *planner, eval);
    rows = r.rows;
    error = r.harness_failure ? r.error : "";
  } else {
    const sim::ScenarioResult r = sim::RunTwoStage(*scenario, factory, *planner, eval);
    rows = r.rows;
    error = r.harness_failure ? r.error : "";
  }
  core::Require(error.empty(), run_name, "replaying " + scenario_name + " failed: " + error);
  std::vector<const sim::SceneRow*> recorded;
  for (const sim::SceneRow& r : run.scenes)
    if (r.scenario == scenario_name && r.metric == eval.metrics.front()) recorded.push_back(&r);
  std::erase_if(rows, [&](const sim::SceneRow& r) { return r.metric != eval.metrics.front(); });
  bool same = recorded.size() == rows.size();
  for (size_t i = 0; same && i < rows.size(); ++i)
    same = rows[i].token == recorded[i]->token && rows[i].scores.epdms == recorded[i]->scores.epdms;
  core::Require(same, run_name,
                "replaying " + scenario_name + " does not give the recorded scores (run made at " +
                    m.value("harness_revision", "?") + "; another revision or machine?)");
  return out;
}

ScenePictures DrawScene(const core::Scene& scene, const std::vector<DrawnPlan>& plans,
                        const render::SensorOptions& views) {
  render::SensorOptions o = views;
  o.bev.size_px = 320;
  o.bev.resolution_m = 0.3;
  render::SensorRig rig(o);
  const core::CameraViews v = rig.Render(scene, scene.kind == core::SceneKind::kSynthetic);
  ScenePictures out;
  out.bev = render::ColorizeBev(v.bev);
  std::vector<render::BevPath> paths;
  render::BevPath centre;
  for (const core::Pose2& p : scene.route.centerline) centre.points.push_back({p.x, p.y});
  paths.push_back(centre);
  const core::Pose2& e = scene.ego.pose;
  for (const DrawnPlan& d : plans) {
    render::BevPath path{{{e.x, e.y}}, d.r, d.g, d.b};
    for (const core::Pose2& q : d.plan.poses) {
      const core::Pose2 g = core::LocalToGlobal(e, q);
      path.points.push_back({g.x, g.y});
    }
    paths.push_back(std::move(path));
  }
  render::BevOptions bev_options = o.bev;  // turned with the rig, as the raster is
  bev_options.yaw_deg = o.views.perturbation.yaw_deg;
  render::DrawBevPaths(scene, bev_options, paths, &out.bev);
  out.views = render::ViewSheet(v.front, v.back, core::Image{});
  return out;
}

}  // namespace gtrs::bench

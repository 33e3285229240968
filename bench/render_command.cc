#include "bench/render_command.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <ostream>

#include "bench/command_list.h"
#include "bench/run_command.h"
#include "core/error.h"
#include "core/png.h"
#include "core/scene_io.h"
#include "planner/pdm_closed.h"
#include "scenarios/suite_io.h"
#include "sim/render/bev.h"
#include "sim/render/image_io.h"
#include "sim/render/sensors.h"

namespace gtrs::bench {

namespace {

namespace fs = std::filesystem;

// PDM-Closed driving, but asking for cameras: the harness then renders
// every scene it plans on, through the run's own provider.
class CameraProbe : public planner::Planner {
 public:
  std::string name() const override { return "pdm-closed"; }
  bool needs_cameras() const override { return true; }
  core::Trajectory Plan(const planner::PlannerInput& input) override {
    return inner_.Plan({input.scene});
  }

 private:
  planner::PdmClosedPlanner inner_;
};

void WriteSheet(const core::CameraViews& v, const std::string& path) {
  core::WritePng(render::ViewSheet(v.front, v.back, render::ColorizeBev(v.bev)), path);
}

}  // namespace

void RunRender(const RenderArgs& args, const sim::WorldFactory& factory, std::ostream& out) {
  core::Require(!args.out_path.empty(), "--out", "a PNG file to write is required");
  core::Require(args.scene_file.empty() != args.suite_path.empty(), "--suite",
                "give either --suite with --scene, or --scene-file");

  if (!args.scene_file.empty()) {
    const core::Scene scene = core::ReadScene(args.scene_file);
    scenarios::Suite none;
    none.degrade_stage1 = none.degrade_stage2 = "none";
    const render::SensorOptions options = SensorOptionsFor(args.views, none);
    render::SensorRig rig(options);
    const core::CameraViews v = rig.Render(scene, scene.kind == core::SceneKind::kSynthetic);
    // A scene file is often a plan under study (gtrs-bench run --diagnostics):
    // the BEV shows the route centerline (white) and up to 64 candidates
    // (orange) over the objects.
    core::Image bev = render::ColorizeBev(v.bev);
    std::vector<render::BevPath> paths;
    render::BevPath centre;
    for (const core::Pose2& p : scene.route.centerline) centre.points.push_back({p.x, p.y});
    paths.push_back(centre);
    const core::Pose2& e = scene.ego.pose;
    for (int i = 0; i < std::min(scene.candidates.size(), 64); ++i) {
      render::BevPath plan{{{e.x, e.y}}, 255, 150, 0};
      for (int k = 0; k < scene.candidates.num_poses; ++k) {
        const core::Pose2 q = core::LocalToGlobal(
            e, scene.candidates.poses[static_cast<size_t>(i) * scene.candidates.num_poses + k]);
        plan.points.push_back({q.x, q.y});
      }
      paths.push_back(std::move(plan));
    }
    render::BevOptions bev_options = options.bev;  // turned with the rig, as the raster is
    bev_options.yaw_deg = options.views.perturbation.yaw_deg;
    render::DrawBevPaths(scene, bev_options, paths, &bev);
    core::WritePng(render::ViewSheet(v.front, v.back, bev), args.out_path);
    out << "wrote " << args.out_path << " (" << scene.token << ")\n";
    return;
  }

  const scenarios::Suite suite = scenarios::LoadSuite(args.suite_path);
  const size_t slash = args.token.find('/');
  core::Require(slash != std::string::npos, "--scene",
                "expected a scene token SCENARIO/a, SCENARIO/b or SCENARIO/f<i>/now|prev, got '" +
                    args.token + "'");
  const std::string name = args.token.substr(0, slash), which = args.token.substr(slash + 1);
  const scenarios::Scenario* scenario = nullptr;
  for (const scenarios::Scenario& s : suite.scenarios)
    if (s.name == name) scenario = &s;
  core::Require(scenario != nullptr, "--scene", "the suite has no scenario '" + name + "'");
  bool known = which == "a" || which == "b";
  for (int i = 0; i < scenario->followups; ++i)
    known |=
        which == "f" + std::to_string(i) + "/now" || which == "f" + std::to_string(i) + "/prev";
  core::Require(known, "--scene",
                "scenario " + name + " makes scenes a, b and f0 ... f" +
                    std::to_string(scenario->followups - 1) + " (/now, /prev), not '" + which +
                    "'");

  // The scene may be rendered in a rollout process: the picture goes
  // straight to its file, and this process checks that it came.
  const fs::path path = fs::absolute(args.out_path);
  std::error_code ec;
  fs::remove(path, ec);
  auto rig = std::make_shared<render::SensorRig>(SensorOptionsFor(args.views, suite));
  rig->Render(core::Scene{}, false);  // warm up before the runner forks
  sim::EvalOptions options;
  options.reactive = args.traffic == "reactive";
  const std::string token = args.token;
  options.cameras = [rig, token, path](const core::Scene& scene, bool synthetic) {
    if (scene.token != token) return core::CameraViews{};
    core::CameraViews views = rig->Render(scene, synthetic);
    WriteSheet(views, path.string());
    return views;
  };
  CameraProbe probe;
  const sim::ScenarioResult result = sim::RunTwoStage(*scenario, factory, probe, options);
  if (result.harness_failure)
    throw std::runtime_error("the simulator failed on " + name + ": " + result.error);
  core::Require(fs::exists(path), "--scene", "scene " + token + " was not planned on in this run");
  out << "wrote " << args.out_path << " (" << token << ")\n";
}

void AddRenderCommand(CLI::App& app, const sim::WorldFactory& factory) {
  auto ren = std::make_shared<RenderArgs>();
  CLI::App* render_cmd = app.add_subcommand("render", Describe("render"));
  render_cmd->add_option("--suite", ren->suite_path, "Suite file (gtrs-suite/1 JSON)");
  render_cmd->add_option("--scene", ren->token,
                         "Scene token: SCENARIO/a, SCENARIO/b, SCENARIO/f<i>/now|prev");
  render_cmd->add_option("--scene-file", ren->scene_file,
                         "An epdms-scene/1 file instead of a suite scene");
  AddViewOptions(*render_cmd, ren->views);
  render_cmd->add_option("--traffic", ren->traffic, "reactive or log-replay")
      ->capture_default_str();
  render_cmd->add_option("--out", ren->out_path, "PNG file to write")->required();
  render_cmd->callback([ren, factory] { RunRender(*ren, factory, std::cout); });
}

}  // namespace gtrs::bench

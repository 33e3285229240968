#include "sim/expert_drive.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <set>
#include <unordered_map>

#include "core/child_process.h"
#include "core/scene_io.h"
#include "metrics/route_centerline.h"
#include "planner/pdm_closed.h"
#include "sim/scene_assembly.h"

namespace gtrs::sim {

namespace {

constexpr int kHandoverSteps = 20;  // t0 - 2 s (OpenBeforeT0)
constexpr int kHorizon = core::kHorizonSteps;

core::Vec2 EgoCenter(const core::Pose2& rear_axle) {
  const double d = core::VehicleParams{}.rear_axle_to_center();
  return {rear_axle.x + d * std::cos(rear_axle.heading),
          rear_axle.y + d * std::sin(rear_axle.heading)};
}

core::Pose2 ToLocal(const core::Pose2& origin, const core::Pose2& p) {
  const double c = std::cos(origin.heading), s = std::sin(origin.heading);
  const double dx = p.x - origin.x, dy = p.y - origin.y;
  return {c * dx + s * dy, -s * dx + c * dy, core::NormalizeAngle(p.heading - origin.heading)};
}

// Follow-up `i` of frame `k` (the world at that frame), in this process:
// the caller forks first.
core::Scene FollowUpScene(World& world, const scenarios::Scenario& scenario, const EgoSnapshot& e,
                          int k, int i, const FollowUpOptions& o, double map_radius_m) {
  const std::array<double, 4> d = FollowUpOffset(
      o.ranges,
      {static_cast<uint64_t>(scenario.seed), static_cast<uint64_t>(i), static_cast<uint64_t>(k)});
  world.SetEgoExternal(core::LocalToGlobal(e.rear_axle, {d[0], d[1], d[2]}),
                       std::max(0.0, e.vx + d[3]));
  world.Step();
  std::vector<Snapshot> timeline = {world.Observe()};
  const core::Map map = world.MapNear(EgoCenter(timeline[0].ego.rear_axle), map_radius_m);
  const std::vector<std::string> route = world.EgoRouteRoadblocks();
  const SceneSpec spec{"follow-up", core::SceneKind::kSynthetic, false, true};
  core::Scene plan_scene = PlanningScene(spec, timeline[0], map, route);
  plan_scene.route.centerline = metrics::BuildRouteCenterline(plan_scene).path.poses();
  plan_scene.pdm_closed =
      planner::PdmClosedPlanner(planner::PdmClosedConfig::Navsim()).Plan({plan_scene});
  world.SetEgoExpert();
  for (int s = 1; s <= kHorizon; ++s) {
    world.Step();
    timeline.push_back(world.Observe());
  }
  core::Scene scene = AssembleScene(spec, timeline, 0, map, route);
  scene.route.centerline = plan_scene.route.centerline;
  scene.pdm_closed = plan_scene.pdm_closed;
  // The scene file needs candidates: PDM-Closed's plan until the caller sets its own.
  scene.candidates.interval = scene.pdm_closed->interval;
  scene.candidates.num_poses = static_cast<int>(scene.pdm_closed->poses.size());
  scene.candidates.poses = scene.pdm_closed->poses;
  return scene;
}

}  // namespace

ExpertDrive RecordExpertDrive(const scenarios::Scenario& scenario, const WorldFactory& open_world,
                              double until_s, const std::vector<int>& frames, double map_radius_m,
                              const FollowUpOptions& followups) {
  std::unique_ptr<World> world = OpenBeforeT0(scenario, open_world);
  ExpertDrive drive;
  drive.t0 = kHandoverSteps;
  const int last = kHandoverSteps + static_cast<int>(std::lround(until_s / kStepS)) + kHorizon;
  const std::set<int> wanted(frames.begin(), frames.end());
  for (int k = 0; k <= last; ++k) {
    if (k > 0) world->Step();
    drive.timeline.push_back(world->Observe());
    if (wanted.count(k)) {
      drive.maps[k] = world->MapNear(EgoCenter(drive.timeline.back().ego.rear_axle), map_radius_m);
      drive.routes[k] = world->EgoRouteRoadblocks();
      for (int i = 0; i < followups.count; ++i) {
        const std::filesystem::path result =
            std::filesystem::path(followups.scratch_dir) /
            ("followup_" + std::to_string(k) + "_" + std::to_string(i) + ".json");
        std::filesystem::create_directories(result.parent_path());
        const core::ChildResult r = core::RunChild(result, [&] {
          return core::SceneToJson(FollowUpScene(*world, scenario, drive.timeline.back().ego, k, i,
                                                 followups, map_radius_m));
        });
        if (!r.ok)
          throw SimulatorError(scenario.name + ": follow-up " + std::to_string(i) + " at step " +
                               std::to_string(k) + ": " + r.error);
        drive.followups[k].push_back(core::ParseScene(r.text, result.string(), ""));
        std::error_code ec;
        std::filesystem::remove(result, ec);
      }
    }
  }
  return drive;
}

core::Scene ExpertFrame(const ExpertDrive& drive, int k, const std::string& token) {
  const SceneSpec spec{token, core::SceneKind::kOriginal, true, true};
  core::Scene scene = AssembleScene(spec, drive.timeline, k, drive.maps.at(k), drive.routes.at(k));
  scene.route.centerline = metrics::BuildRouteCenterline(scene).path.poses();
  planner::PdmClosedPlanner reference(planner::PdmClosedConfig::Navsim());
  scene.pdm_closed = reference.Plan({scene});
  return scene;
}

std::vector<core::Trajectory> DriveTrajectories(const std::vector<Snapshot>& timeline, int stride) {
  // Rear-axle poses per vehicle and step; a vehicle missing at a step ends
  // its run there.
  std::unordered_map<std::string, std::vector<std::pair<int, core::Pose2>>> tracks;
  std::vector<std::string> order;  // first appearance, for a stable output
  const std::string kEgo = "\x01ego";
  for (int k = 0; k < static_cast<int>(timeline.size()); ++k) {
    auto add = [&](const std::string& id, const core::Pose2& p) {
      auto [it, fresh] = tracks.try_emplace(id);
      if (fresh) order.push_back(id);
      it->second.push_back({k, p});
    };
    add(kEgo, timeline[k].ego.rear_axle);
    for (const ObjectSnapshot& o : timeline[k].objects) {
      if (o.type != core::ObjectType::kVehicle) continue;
      const double back = 0.282 * o.length;
      add(o.id, {o.center.x - back * std::cos(o.center.heading),
                 o.center.y - back * std::sin(o.center.heading), o.center.heading});
    }
  }
  std::vector<core::Trajectory> out;
  for (const std::string& id : order) {
    const auto& track = tracks[id];
    for (size_t i = 0; i + kHorizon < track.size(); ++i) {
      if (track[i].first % stride != 0) continue;
      if (track[i + kHorizon].first != track[i].first + kHorizon) continue;  // a gap in view
      core::Trajectory t;
      t.interval = kStepS;
      for (int j = 1; j <= kHorizon; ++j)
        t.poses.push_back(ToLocal(track[i].second, track[i + j].second));
      out.push_back(std::move(t));
    }
  }
  return out;
}

}  // namespace gtrs::sim

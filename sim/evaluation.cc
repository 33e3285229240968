#include "sim/evaluation.h"

#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>

#include "core/error.h"
#include "planner/expert.h"
#include "planner/pdm_closed.h"
#include "planner/route_centerline.h"
#include "sim/scene_assembly.h"

namespace gtrs::sim {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kHorizon = core::kHorizonSteps;
// Indices into the expert timeline, which starts at t0 - 2.0 s.
constexpr int kPrev = 15, kNow = 20, kFollowPrev = 55, kFollowNow = 60, kExpertEnd = kFollowNow + 1 + kHorizon;

// A file-name-safe form of a scenario name.
std::string Safe(const std::string& name) {
  std::string out = name;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return out;
}

double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

core::Vec2 EgoCenter(const EgoSnapshot& e) {
  const double d = core::VehicleParams{}.rear_axle_to_center();
  return {e.rear_axle.x + d * std::cos(e.rear_axle.heading), e.rear_axle.y + d * std::sin(e.rear_axle.heading)};
}

void FillCenterline(core::Scene* scene) {
  scene->route.centerline = planner::BuildRouteCenterline(*scene).path.poses();
}

void SetCandidate(core::Scene* scene, const core::Trajectory& plan) {
  scene->candidates = {};
  scene->candidates.interval = plan.interval;
  scene->candidates.num_poses = static_cast<int>(plan.poses.size());
  scene->candidates.poses = plan.poses;
}

core::Vec2 PlannedEndpoint(const core::Scene& scene, const core::Trajectory& plan) {
  const core::Pose2 g = core::LocalToGlobal(scene.ego.pose, plan.poses.back());
  return {g.x, g.y};
}

metrics::MetricScores Failed() {
  metrics::MetricScores m;
  m.nc = m.dac = m.ddc = m.tlc = m.ep = m.ttc = m.lk = m.hc = 0.0;
  m.ec = 0.0;
  m.epdms = 0.0;
  return m;
}

struct Planned {
  core::Scene scene;  // scored scene (candidate = the plan) once rolled out
  // Original scenes: the scene as the expert drove it, where the human
  // (the expert) is scored for the human filter, as NAVSIM scores the human
  // against traffic reacting to the human.
  std::optional<core::Scene> log_scene;
  core::Trajectory plan;
  bool failed = false;
  std::string failure;
};

}  // namespace

void CheckPlan(const core::Trajectory& plan) {
  const bool shape_ok = (plan.poses.size() == 40 && std::abs(plan.interval - 0.1) < 1e-9) ||
                        (plan.poses.size() == 8 && std::abs(plan.interval - 0.5) < 1e-9);
  if (!shape_ok)
    throw std::runtime_error("plan has " + std::to_string(plan.poses.size()) + " poses at " +
                             std::to_string(plan.interval) + " s; expected 40 at 0.1 s or 8 at 0.5 s");
  for (size_t i = 0; i < plan.poses.size(); ++i) {
    const core::Pose2& p = plan.poses[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.heading))
      throw std::runtime_error("plan pose " + std::to_string(i) + " is not finite");
  }
}

ScenarioResult RunTwoStage(const scenarios::Scenario& scenario, const WorldFactory& open_world,
                           planner::Planner& planner, const EvalOptions& options) {
  ScenarioResult result;
  result.scenario = scenario.name;
  const std::string a_token = scenario.name + "/a", b_token = scenario.name + "/b";
  namespace fs = std::filesystem;
  const fs::path dir = options.checkpoint_dir.empty()
                           ? fs::temp_directory_path() / ("gtrs_" + std::to_string(::getpid()))
                           : fs::path(options.checkpoint_dir);
  try {
    fs::create_directories(dir);
    scenarios::Scenario handover = scenario;
    handover.t0_s = scenario.t0_s - 2.0;
    auto t_sim = Clock::now();
    std::unique_ptr<World> world = open_world(handover);

    // The expert run, with checkpoints and per-frame maps and routes.
    std::vector<Snapshot> expert;
    std::map<int, std::string> checkpoint;
    std::map<int, core::Map> maps;
    std::map<int, std::vector<std::string>> routes;
    for (int k = 0; k <= kExpertEnd; ++k) {
      if (k > 0) world->Step();
      expert.push_back(world->Observe());
      if (k == kPrev || k == kNow || k == kFollowPrev || k == kFollowNow) {
        checkpoint[k] = (dir / (Safe(scenario.name) + "_" + std::to_string(k) + ".xml")).string();
        world->SaveState(checkpoint[k]);
        maps[k] = world->MapNear(EgoCenter(expert.back().ego), options.map_radius_m);
        routes[k] = world->EgoRouteRoadblocks();
      }
    }
    result.sim_s += Seconds(t_sim);

    metrics::ScoreOptions score_options;
    score_options.human_filter = options.human_filter;
    planner::PdmClosedPlanner reference;

    // Plans on `plan_scene`, then builds the scored scene: a reactive
    // rollout from the current world state, or `log_timeline` replayed.
    const bool expert_planner = dynamic_cast<planner::ExpertPlanner*>(&planner) != nullptr;
    auto plan_and_roll = [&](core::Scene plan_scene, const std::vector<Snapshot>& prefix,
                             const std::vector<Snapshot>* log_timeline, int log_now, const SceneSpec& spec,
                             const core::Map& map, const std::vector<std::string>& route,
                             const std::optional<core::Trajectory>& forced_plan = std::nullopt) {
      Planned out;
      auto t_metrics = Clock::now();
      FillCenterline(&plan_scene);
      const core::Trajectory pdm = reference.Plan({plan_scene});
      plan_scene.pdm_closed = pdm;
      result.metrics_s += Seconds(t_metrics);
      auto t_plan = Clock::now();
      try {
        out.plan = forced_plan ? *forced_plan : planner.Plan({plan_scene});
        CheckPlan(out.plan);
        const double took = Seconds(t_plan);
        if (took > options.planner_budget_s)
          throw std::runtime_error("planning took " + std::to_string(took) + " s, over the budget of " +
                                   std::to_string(options.planner_budget_s) + " s");
      } catch (const std::exception& e) {
        out.failed = true;
        out.failure = e.what();
      }
      result.planner_s += Seconds(t_plan);
      if (options.reactive) {
        t_sim = Clock::now();
        std::vector<Snapshot> timeline = prefix;
        const int now = static_cast<int>(timeline.size()) - 1;
        const core::Trajectory& drive = out.failed ? pdm : out.plan;  // a failed plan: the ego still has to move
        metrics::TrajectoryScorer tracker(plan_scene, score_options.config);
        metrics::TrackedStates st;
        tracker.Track(drive, &st);
        for (int k = 1; k <= kHorizon; ++k) {
          world->SetEgoExternal({st.x[k], st.y[k], st.heading[k]}, std::max(0.0, st.vx[k]));
          world->Step();
          timeline.push_back(world->Observe());
        }
        result.sim_s += Seconds(t_sim);
        out.scene = AssembleScene(spec, timeline, now, map, route);
      } else {
        out.scene = AssembleScene(spec, *log_timeline, log_now, map, route);
      }
      out.scene.route.centerline = plan_scene.route.centerline;
      out.scene.pdm_closed = pdm;
      if (spec.with_human) {
        out.scene.human = EgoFuture(expert, log_now);
        out.log_scene = AssembleScene(spec, expert, log_now, map, route);
        out.log_scene->route.centerline = plan_scene.route.centerline;
        out.log_scene->pdm_closed = pdm;
      }
      SetCandidate(&out.scene, out.failed ? pdm : out.plan);
      return out;
    };

    // Stage 1: b and a.
    auto stage_one = [&](int f, const std::string& token) {
      if (options.reactive) {
        t_sim = Clock::now();
        world->LoadState(checkpoint[f]);
        world->SetEgoExpert();
        result.sim_s += Seconds(t_sim);
      }
      const SceneSpec spec{token, core::SceneKind::kOriginal, true, true};
      core::Scene log_scene = AssembleScene(spec, expert, f, maps[f], routes[f]);
      const std::vector<Snapshot> prefix(expert.begin(), expert.begin() + f + 1);
      return plan_and_roll(log_scene, prefix, &expert, f, spec, maps[f], routes[f]);
    };
    Planned b = stage_one(kPrev, b_token);
    Planned a = stage_one(kNow, a_token);

    // Stage 2: perturbed starts at t0 + 3.5 / t0 + 4 (placed one step later).
    std::vector<std::array<double, 4>> offsets;
    for (int i = 0; i < scenario.followups; ++i) {
      std::seed_seq seq{static_cast<uint64_t>(scenario.seed), static_cast<uint64_t>(i)};
      std::mt19937_64 rng(seq);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      offsets.push_back({u(rng) * options.perturb_longitudinal_m, u(rng) * options.perturb_lateral_m,
                         u(rng) * options.perturb_heading_rad, u(rng) * options.perturb_speed_mps});
    }
    struct FollowUp {
      Planned planned;
      core::Vec2 start;
    };
    auto follow_up = [&](int g, int i, const std::string& token) {
      t_sim = Clock::now();
      world->LoadState(checkpoint[g]);
      world->SetEgoExpert();
      const EgoSnapshot& e = expert[g].ego;
      const auto& d = offsets[i];
      const core::Pose2 start = core::LocalToGlobal(e.rear_axle, {d[0], d[1], d[2]});
      world->SetEgoExternal(start, std::max(0.0, e.vx + d[3]));
      world->Step();
      const Snapshot now = world->Observe();
      const core::Map map = world->MapNear(EgoCenter(now.ego), options.map_radius_m);
      const std::vector<std::string> route = world->EgoRouteRoadblocks();
      result.sim_s += Seconds(t_sim);
      const SceneSpec spec{token, core::SceneKind::kSynthetic, false, false};
      core::Scene plan_scene = PlanningScene(spec, now, map, route);
      std::optional<core::Trajectory> expert_plan;
      if (expert_planner) {
        // No log here: SUMO's driver drives on from the perturbed start.
        t_sim = Clock::now();
        const std::string tmp = (dir / (Safe(scenario.name) + "_expert.xml")).string();
        world->SaveState(tmp);
        world->SetEgoExpert();
        std::vector<Snapshot> drive = {now};
        for (int k = 1; k <= kHorizon; ++k) {
          world->Step();
          drive.push_back(world->Observe());
        }
        expert_plan = EgoFuture(drive, 0);
        world->LoadState(tmp);
        std::error_code rm;
        fs::remove(tmp, rm);
        result.sim_s += Seconds(t_sim);
      }
      // Log replay: traffic as in the expert run after the placement step.
      std::vector<Snapshot> replay(expert.begin() + g + 1, expert.begin() + g + 2 + kHorizon);
      replay[0] = now;
      for (size_t k = 1; k < replay.size(); ++k) replay[k].ego = now.ego;  // the ego's future is not used
      FollowUp f{plan_and_roll(plan_scene, {now}, &replay, 0, spec, map, route, expert_plan),
                 {now.ego.rear_axle.x, now.ego.rear_axle.y}};
      return f;
    };
    std::vector<FollowUp> fnow, fprev;
    for (int i = 0; i < scenario.followups; ++i) {
      fprev.push_back(follow_up(kFollowPrev, i, scenario.name + "/f" + std::to_string(i) + "/prev"));
      fnow.push_back(follow_up(kFollowNow, i, scenario.name + "/f" + std::to_string(i) + "/now"));
    }

    // Scores, with EC from each pair.
    auto t_metrics = Clock::now();
    metrics::ScoreOptions raw_options = score_options;
    raw_options.human_filter = false;
    auto filter = [&](const Planned& p, metrics::MetricScores* s) {
      if (!options.human_filter || !p.log_scene) return;
      const metrics::SceneScores hs = metrics::ScoreScene(*p.log_scene, score_options);
      if (hs.human) *s = metrics::ApplyHumanFilter(*s, *hs.human, score_options.config.weights);
    };
    auto score_pair = [&](const Planned& now, const Planned& prev, metrics::MetricScores* s_now,
                          metrics::MetricScores* s_prev) {
      const auto& w = score_options.config.weights;
      if (now.failed || prev.failed) {
        // No EC without both plans; a failed plan scores 0.
        *s_now = now.failed ? Failed() : metrics::ScoreScene(now.scene, raw_options).candidates[0];
        *s_prev = prev.failed ? Failed() : metrics::ScoreScene(prev.scene, raw_options).candidates[0];
        s_now->ec = s_prev->ec = 0.0;
        if (!now.failed) {
          s_now->epdms = metrics::CombineEpdms(*s_now, w);
          filter(now, s_now);
        }
        if (!prev.failed) {
          s_prev->epdms = metrics::CombineEpdms(*s_prev, w);
          filter(prev, s_prev);
        }
        return;
      }
      *s_now = metrics::ScoreScene(now.scene, raw_options, &prev.scene).candidates[0];
      *s_prev = metrics::ScoreScene(prev.scene, raw_options).candidates[0];
      s_prev->ec = s_now->ec;  // both frames of the pair get that EC
      s_prev->epdms = metrics::CombineEpdms(*s_prev, w);
      filter(now, s_now);
      filter(prev, s_prev);
    };
    metrics::TwoStageGroup& group = result.group;
    group.token = a_token;
    score_pair(a, b, &group.now, &group.previous);
    group.now_endpoint = a.failed ? core::Vec2{NAN, NAN} : PlannedEndpoint(a.scene, a.plan);
    group.previous_endpoint = b.failed ? core::Vec2{NAN, NAN} : PlannedEndpoint(b.scene, b.plan);
    for (int i = 0; i < scenario.followups; ++i) {
      metrics::StageTwoScene sn, sp;
      sn.token = fnow[i].planned.scene.token;
      sp.token = fprev[i].planned.scene.token;
      sn.start_position = fnow[i].start;
      sp.start_position = fprev[i].start;
      score_pair(fnow[i].planned, fprev[i].planned, &sn.scores, &sp.scores);
      group.followups_now.push_back(sn);
      group.followups_previous.push_back(sp);
    }
    const metrics::TwoStageResult agg = metrics::AggregateTwoStage({group});
    result.metrics_s += Seconds(t_metrics);

    auto row = [&](const Planned& p, const metrics::MetricScores& s, int stage, double weight) {
      SceneRow r;
      r.token = p.scene.token;
      r.scenario = scenario.name;
      r.stage = stage;
      r.group = a_token;
      r.weight = weight;
      r.scores = s;
      r.planner_failure = p.failed;
      r.failure = p.failure;
      return r;
    };
    result.rows.push_back(row(b, group.previous, 1, 1.0));
    result.rows.push_back(row(a, group.now, 1, 1.0));
    for (int i = 0; i < scenario.followups; ++i) {
      result.rows.push_back(row(fprev[i].planned, group.followups_previous[i].scores, 2, agg.groups[0].weights_previous[i]));
      result.rows.push_back(row(fnow[i].planned, group.followups_now[i].scores, 2, agg.groups[0].weights_now[i]));
    }
  } catch (const core::InputError& e) {
    result.harness_failure = true;
    result.error = e.what();
  } catch (const SimulatorError& e) {
    result.harness_failure = true;
    result.error = e.what();
  } catch (const std::exception& e) {
    result.harness_failure = true;
    result.error = std::string("harness: ") + e.what();
  }
  std::error_code ec;
  for (int k : {kPrev, kNow, kFollowPrev, kFollowNow})
    fs::remove(dir / (Safe(scenario.name) + "_" + std::to_string(k) + ".xml"), ec);
  return result;
}

}  // namespace gtrs::sim

namespace gtrs::sim {

std::vector<core::Scene> StageOneScenes(const scenarios::Scenario& scenario, const WorldFactory& open_world,
                                        const EvalOptions& options) {
  scenarios::Scenario handover = scenario;
  handover.t0_s = scenario.t0_s - 2.0;
  std::unique_ptr<World> world = open_world(handover);
  std::vector<Snapshot> expert;
  std::map<int, core::Map> maps;
  std::map<int, std::vector<std::string>> routes;
  for (int k = 0; k <= kNow + kHorizon; ++k) {
    if (k > 0) world->Step();
    expert.push_back(world->Observe());
    if (k == kPrev || k == kNow) {
      maps[k] = world->MapNear(EgoCenter(expert.back().ego), options.map_radius_m);
      routes[k] = world->EgoRouteRoadblocks();
    }
  }
  planner::PdmClosedPlanner reference;
  std::vector<core::Scene> out;
  for (const auto& [k, token] : std::vector<std::pair<int, std::string>>{{kPrev, scenario.name + "/b"},
                                                                       {kNow, scenario.name + "/a"}}) {
    core::Scene scene = AssembleScene({token, core::SceneKind::kOriginal, true, true}, expert, k, maps[k], routes[k]);
    FillCenterline(&scene);
    scene.pdm_closed = reference.Plan({scene});
    SetCandidate(&scene, *scene.pdm_closed);
    scene.candidates.names = {"pdm-closed"};
    out.push_back(std::move(scene));
  }
  return out;
}

}  // namespace gtrs::sim

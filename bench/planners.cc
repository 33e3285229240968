#include "bench/planners.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "bench/workers.h"
#include "core/error.h"
#include "core/sha256.h"
#include "planner/constant_velocity.h"
#include "planner/expert.h"
#include "planner/external/external_planner.h"
#include "planner/gtrs/dp_planner.h"
#include "planner/gtrs/ensemble_planner.h"
#include "planner/gtrs/gtrs_dense_planner.h"
#include "planner/gtrs/random_vocab_planner.h"
#include "planner/gtrs/train_run.h"
#include "planner/pdm_closed.h"

namespace gtrs::bench {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

ordered_json PdmClosedJson(const planner::PdmClosedConfig& c) {
  return {{"lateral_offsets_m", c.lateral_offsets_m},
          {"speed_limit_fractions", c.speed_limit_fractions},
          {"fallback_speed_mps", c.fallback_speed_mps},
          {"idm",
           {{"min_gap_m", c.min_gap_m},
            {"headway_s", c.headway_s},
            {"accel_max_mps2", c.accel_max_mps2},
            {"decel_max_mps2", c.decel_max_mps2}}},
          {"map_radius_m", c.map_radius_m},
          {"closed_loop_rules",
           {{"stop_for_yellow", c.stop_for_yellow},
            {"yellow_decel_max_mps2", c.yellow_decel_max_mps2},
            {"yellow_stop_margin_m", c.yellow_stop_margin_m},
            {"hard_brake_decel_mps2", c.hard_brake_decel_mps2},
            {"hold_before_blocked_junction", c.hold_before_blocked_junction},
            {"slow_for_lanes_ahead", c.slow_for_lanes_ahead},
            {"lane_change_paths", c.lane_change_paths},
            {"lane_change_trigger_m", c.lane_change_trigger_m},
            {"queue_gap_m", c.queue_gap_m},
            {"lane_change_min_m", c.lane_change_min_m},
            {"lane_change_time_s", c.lane_change_time_s},
            {"lane_change_short_m", c.lane_change_short_m},
            {"blocked_standoff_m", c.blocked_standoff_m},
            {"progress_breaks_ties", c.progress_breaks_ties}}}};
}

BuiltPlanner PdmClosed(const planner::PdmClosedConfig& c, const std::string& name) {
  return {std::make_unique<planner::PdmClosedPlanner>(c, name), [c] { return PdmClosedJson(c); }};
}

// A checkpoint's identity: a TorchScript file by its bytes; a training
// folder by its manifest and the SHA-256 of its weights.
ordered_json CheckpointIdentity(const std::string& ckpt) {
  if (fs::is_regular_file(ckpt)) return {{"torchscript_sha256", core::Sha256Hex(ReadFile(ckpt))}};
  ordered_json j;
  j["checkpoint_manifest"] = nlohmann::json::parse(ReadFile(ckpt + "/checkpoint.json"));
  const fs::path weights = fs::path(ckpt) / "checkpoint.pt";
  if (fs::is_regular_file(weights)) j["weights_sha256"] = core::Sha256Hex(ReadFile(weights));
  const fs::path teacher = fs::path(ckpt) / planner::kTeacherFile;
  if (fs::is_regular_file(teacher)) j["teacher_sha256"] = core::Sha256Hex(ReadFile(teacher));
  return j;
}

// A generator folder's identity: its manifest and the SHA-256 of its weights.
ordered_json GeneratorIdentity(const std::string& dir) {
  return {{"manifest", nlohmann::json::parse(ReadFile(dir + "/checkpoint.json"))},
          {"weights_sha256", core::Sha256Hex(ReadFile(dir + "/generator.pt"))}};
}

// GTRS-Dense, or GTRS-Aug (its EMA teacher, GTRS-Aug's selection weights
// unless --variant says otherwise, its shipped model unless --checkpoint
// names another).
BuiltPlanner GtrsDense(PlannerArgs a, const std::string& name) {
  const PlannerArgs defaults;
  if (name == "gtrs-aug") {
    if (a.checkpoint == defaults.checkpoint) a.checkpoint = kShippedAugModel;
    if (a.variant == defaults.variant) a.variant = "gtrs-aug";
  }
  planner::GtrsDenseOptions o;
  o.name = name;
  o.checkpoint_dir = a.checkpoint;
  o.vocab_path = a.vocab;
  o.variant = a.variant;
  o.candidate_block = a.candidate_block;
  o.torchscript_width = a.view_width;
  o.torchscript_height = a.view_height;
  o.generator_dir = a.generator;
  o.proposals = a.proposals;
  o.refined = a.refined;
  auto p = std::make_unique<planner::GtrsDensePlanner>(o);
  const planner::GtrsDensePlanner* dense = p.get();
  return BuiltPlanner{std::move(p), [a, dense] {
                        ordered_json config = {{"checkpoint", a.checkpoint},
                                               {"vocab", a.vocab},
                                               {"variant", a.variant},
                                               {"candidate_block", dense->candidate_block()}};
                        if (a.refined) config["refined"] = true;
                        config.update(CheckpointIdentity(a.checkpoint));
                        if (!a.generator.empty()) {
                          config["generator"] = a.generator;
                          config["proposals"] = a.proposals;
                          config["generator_manifest"] = GeneratorIdentity(a.generator);
                        }
                        return config;
                      }};
}

std::map<std::string, PlannerFactory>& Registry() {
  static std::map<std::string, PlannerFactory> registry = {
      {"pdm-closed",
       [](const PlannerArgs&) { return PdmClosed(planner::PdmClosedConfig{}, "pdm-closed"); }},
      {"pdm-closed-navsim",
       [](const PlannerArgs&) {
         return PdmClosed(planner::PdmClosedConfig::Navsim(), "pdm-closed-navsim");
       }},
      {"constant-velocity",
       [](const PlannerArgs&) {
         return BuiltPlanner{std::make_unique<planner::ConstantVelocityPlanner>()};
       }},
      {"expert",
       [](const PlannerArgs&) { return BuiltPlanner{std::make_unique<planner::ExpertPlanner>()}; }},
      {"external",
       [](const PlannerArgs& a) {
         planner::ExternalPlannerOptions o;
         o.endpoint = a.endpoint;
         o.command = a.planner_cmd;
         o.deadline_s = a.call_deadline_s;
         BuiltPlanner b{planner::ConnectExternalPlanner(o)};
         b.describe = [p = b.planner.get(), a] {
           const planner::ExternalPlannerInfo& i = planner::ExternalInfo(*p);
           ordered_json config = {{"name", i.name}, {"version", i.version}};
           if (a.planner_cmd.empty())
             config["endpoint"] = a.endpoint;
           else
             config["command"] = a.planner_cmd;
           config["needs_cameras"] = i.needs_cameras;
           return config;
         };
         return b;
       }},
      {"random-vocab",
       [](const PlannerArgs& a) {
         return BuiltPlanner{std::make_unique<planner::RandomVocabPlanner>(a.vocab),
                             [vocab = a.vocab] {
                               return ordered_json{{"vocab", vocab}};
                             }};
       }},
      {"gtrs-dp-random",
       [](const PlannerArgs& a) {
         planner::GtrsDpOptions o;
         o.generator_dir = a.generator;
         o.proposals = a.proposals;
         if (o.generator_dir.empty())
           throw core::InputError("--generator", "gtrs-dp-random needs a generator folder");
         return BuiltPlanner{std::make_unique<planner::GtrsDpRandomPlanner>(o), [a] {
                               return ordered_json{
                                   {"generator", a.generator},
                                   {"proposals", a.proposals},
                                   {"generator_manifest", GeneratorIdentity(a.generator)}};
                             }};
       }},
      {"gtrs-e",
       [](const PlannerArgs& a) {
         planner::GtrsEnsembleOptions o;
         o.members = a.members;
         o.member_weights = a.member_weights;
         o.common.vocab_path = a.vocab;
         o.common.variant = a.variant;
         o.common.candidate_block = a.candidate_block;
         o.common.torchscript_width = a.view_width;
         o.common.torchscript_height = a.view_height;
         if (o.members.size() < 2)
           throw core::InputError("--members", "gtrs-e needs at least two member checkpoints");
         if (!o.member_weights.empty() && o.member_weights.size() != o.members.size())
           throw core::InputError("--member-weights",
                                  std::to_string(o.member_weights.size()) + " weights for " +
                                      std::to_string(o.members.size()) + " members");
         for (size_t k = 0; k < o.member_weights.size(); ++k)
           if (!(o.member_weights[k] >= 0.0) || !std::isfinite(o.member_weights[k]))
             throw core::InputError("--member-weights", "weight " + std::to_string(k + 1) +
                                                            " must be a non-negative number");
         auto p = std::make_unique<planner::GtrsEnsemblePlanner>(o);
         const planner::GtrsEnsemblePlanner* e = p.get();
         return BuiltPlanner{std::move(p), [a, e] {
                               ordered_json members = ordered_json::array();
                               for (size_t k = 0; k < a.members.size(); ++k) {
                                 ordered_json m = {{"checkpoint", a.members[k]},
                                                   {"weight", e->member_weights()[k]}};
                                 m.update(CheckpointIdentity(a.members[k]));
                                 members.push_back(m);
                               }
                               return ordered_json{{"members", members},
                                                   {"rule", "weighted mean of log sub-scores"},
                                                   {"vocab", a.vocab},
                                                   {"variant", a.variant}};
                             }};
       }},
      {"gtrs-dense", [](const PlannerArgs& a) { return GtrsDense(a, "gtrs-dense"); }},
      {"gtrs-aug", [](const PlannerArgs& a) { return GtrsDense(a, "gtrs-aug"); }}};
  return registry;
}

}  // namespace

void RegisterPlanner(const std::string& name, PlannerFactory make) {
  if (!Registry().emplace(name, std::move(make)).second)
    throw core::ProgrammerError("planner '" + name + "' is registered twice");
}

void RegisterPlanner(const std::string& name,
                     std::function<std::unique_ptr<planner::Planner>()> make) {
  RegisterPlanner(name, [make](const PlannerArgs&) { return BuiltPlanner{make()}; });
}

std::vector<std::string> PlannerNames() {
  std::vector<std::string> names;
  for (const auto& entry : Registry()) names.push_back(entry.first);
  return names;
}

BuiltPlanner BuildPlanner(const std::string& name, const PlannerArgs& args) {
  auto it = Registry().find(name);
  if (it != Registry().end()) return it->second(args);
  std::string known;
  for (const std::string& n : PlannerNames()) known += (known.empty() ? "" : ", ") + n;
  throw core::InputError("--planner", "unknown planner '" + name + "' (known: " + known + ")");
}

std::unique_ptr<planner::Planner> MakePlanner(const std::string& name, const PlannerArgs& args) {
  return BuildPlanner(name, args).planner;
}

}  // namespace gtrs::bench

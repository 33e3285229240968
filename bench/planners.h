#pragma once

// The planner registry: every planner the commands build by name, how each
// is built from the command line's PlannerArgs, and what of its
// configuration a run's manifest records (for a learned planner, the
// checkpoint's identity). Adding a planner is one entry in planners.cc, or
// one RegisterPlanner call from a library or test.

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "planner/planner.h"

namespace gtrs::bench {

// Options for learned planners (gtrs-dense, random-vocab).
struct PlannerArgs {
  std::string checkpoint = "data/models/gtrs_dense";  // a `gtrs-bench train` folder
  std::string vocab = "data/vocab/train_8192.npy";    // the candidates: the shipped V_L
  std::string variant = "gtrs-dense";                 // selection weights
  int candidate_block =
      -1;  // candidate attention blocks (GtrsDenseOptions): -1 as trained, 0 whole set
  int view_width = 512, view_height = 128;  // the run's views (a TorchScript scorer takes these)
  std::vector<std::string> members;         // gtrs-e: the member checkpoints
  std::vector<double> member_weights;       // gtrs-e: one per member (empty: equal)
  std::string generator;  // gtrs-dp-random, gtrs-dense: a generator folder (V_dp); "" none
  int proposals = 100;    // the generator's proposals per scene
  bool refined = false;   // gtrs-dense, gtrs-aug: pick by the refinement stage's scores
  std::string endpoint;     // external: HOST:PORT of a running planner server
  std::string planner_cmd;  // external: a command that starts one
  double call_deadline_s = 5.0;  // external: per plan (the run's --planner-budget-s)
};
// gtrs-aug's checkpoint when --checkpoint is left at gtrs-dense's.
inline constexpr const char* kShippedAugModel = "data/models/gtrs_aug";

// A built planner and how to describe its configuration for the manifest.
// The description is made only when asked (a checkpoint's is a SHA-256 of
// its weights): the workers build a planner per scenario and never ask.
struct BuiltPlanner {
  std::unique_ptr<planner::Planner> planner;
  std::function<nlohmann::ordered_json()> describe;  // may read `planner`; empty: nothing to record

  // The configuration to record (an empty object: nothing); while `planner` lives.
  nlohmann::ordered_json Config() const {
    return describe ? describe() : nlohmann::ordered_json::object();
  }
};
using PlannerFactory = std::function<BuiltPlanner(const PlannerArgs&)>;

// Registers `name`; a name registered twice is a programmer error
// (std::logic_error), so no entry silently replaces another.
void RegisterPlanner(const std::string& name, PlannerFactory make);
// A planner without options or configuration to record.
void RegisterPlanner(const std::string& name,
                     std::function<std::unique_ptr<planner::Planner>()> make);

// Builds `name`; an unknown name is an input error listing the known ones.
BuiltPlanner BuildPlanner(const std::string& name, const PlannerArgs& args = {});
std::unique_ptr<planner::Planner> MakePlanner(const std::string& name,
                                              const PlannerArgs& args = {});
// Every registered planner's name, sorted.
std::vector<std::string> PlannerNames();

}  // namespace gtrs::bench

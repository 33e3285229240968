#include "planner/gtrs/dp_planner.h"

#include <stdexcept>

#include "core/error.h"
#include "core/random.h"
#include "planner/driving_command.h"
#include "planner/gtrs/random_vocab_planner.h"
#include "planner/gtrs/scorer.h"

namespace gtrs::planner {

DpInput GeneratorInput(const DiffusionPolicy& generator, const planner::PlannerInput& input,
                       const std::string& planner_name) {
  const DpConfig& c = generator.config();
  if (!input.cameras || input.cameras->front.empty())
    throw std::runtime_error(planner_name + " needs the front view");
  auto check = [&](const core::Image& view, const char* which) {
    if (view.width != c.image_width || view.height != c.image_height)
      throw std::runtime_error(planner_name + ": the generator was trained on " +
                               std::to_string(c.image_width) + "x" +
                               std::to_string(c.image_height) + " views, got a " + which +
                               " view of " + std::to_string(view.width) + "x" +
                               std::to_string(view.height) + " (run with --view-size)");
  };
  check(input.cameras->front, "front");
  DpInput in;
  in.front_chw = core::ToChwFloat(input.cameras->front);
  if (c.back_view) {
    if (input.cameras->back.empty())
      throw std::runtime_error(planner_name + ": the generator needs the back view");
    check(input.cameras->back, "back");
    in.back_chw = core::ToChwFloat(input.cameras->back);
  }
  const core::Scene& scene = input.scene;
  in.status = StatusVector(static_cast<int>(planner::CommandFromRoute(scene)), scene.ego.vx,
                           scene.ego.vy, scene.ego.ax, scene.ego.ay);
  return in;
}

GtrsDpRandomPlanner::GtrsDpRandomPlanner(const GtrsDpOptions& o) : options_(o) {
  core::Require(!o.generator_dir.empty(), "gtrs-dp-random",
                "a generator folder is required (--generator)");
  core::Require(o.proposals >= 1, "--proposals",
                "at least one proposal, got " + std::to_string(o.proposals));
  ConfigureRuntime(o.threads);
  generator_ = std::make_unique<DiffusionPolicy>(LoadGenerator(o.generator_dir));
}

GtrsDpRandomPlanner::~GtrsDpRandomPlanner() = default;

bool GtrsDpRandomPlanner::needs_back_view() const { return generator_->config().back_view; }

core::Trajectory GtrsDpRandomPlanner::Plan(const planner::PlannerInput& input) {
  const uint64_t seed = SceneSeed(input.scene.token, options_.seed);
  const core::CandidateSet proposals =
      generator_->Propose(GeneratorInput(*generator_, input, name()), options_.proposals, seed);
  const int pick =
      static_cast<int>(core::SplitMix64(seed) % static_cast<uint64_t>(proposals.size()));
  return proposals.Get(pick);
}

}  // namespace gtrs::planner

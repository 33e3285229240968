#include "bench/planners.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/sha256.h"
#include "planner/constant_velocity.h"
#include "tests/support/test_support.h"

namespace gtrs::bench {
namespace {

TEST(Planners, EveryShippedPlannerIsRegistered) {
  const std::vector<std::string> names = PlannerNames();
  for (const char* n : {"constant-velocity", "expert", "gtrs-dense", "gtrs-e", "pdm-closed",
                        "pdm-closed-navsim", "random-vocab"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  testing::ExpectInputError([] { BuildPlanner("no-such-planner"); }, "--planner",
                            {"pdm-closed-navsim", "expert"});
}

TEST(Planners, ANameRegisteredTwiceIsRefused) {
  RegisterPlanner("planners-test-once",
                  [] { return std::make_unique<planner::ConstantVelocityPlanner>(); });
  EXPECT_EQ(MakePlanner("planners-test-once")->name(), "constant-velocity");
  EXPECT_THROW(RegisterPlanner("planners-test-once",
                               [] { return std::make_unique<planner::ConstantVelocityPlanner>(); }),
               core::ProgrammerError);
  EXPECT_THROW(RegisterPlanner("pdm-closed",
                               [] { return std::make_unique<planner::ConstantVelocityPlanner>(); }),
               core::ProgrammerError);
}

TEST(Planners, EntriesDescribeTheirConfiguration) {
  // Every PDM-Closed rule is recorded, with the values that tell the two apart.
  const BuiltPlanner rules = BuildPlanner("pdm-closed");
  const BuiltPlanner navsim = BuildPlanner("pdm-closed-navsim");
  EXPECT_EQ(rules.planner->name(), "pdm-closed");
  EXPECT_EQ(navsim.planner->name(), "pdm-closed-navsim");
  const nlohmann::ordered_json rules_config = rules.Config(), navsim_config = navsim.Config();
  const auto& r = rules_config["closed_loop_rules"];
  const auto& n = navsim_config["closed_loop_rules"];
  for (const char* key : {"stop_for_yellow", "lane_change_paths", "progress_breaks_ties"}) {
    EXPECT_EQ(r[key], true) << key;
    EXPECT_EQ(n[key], false) << key;
  }
  EXPECT_EQ(r["blocked_standoff_m"], 4.0);
  EXPECT_EQ(navsim_config["idm"]["min_gap_m"], 1.0);
  EXPECT_TRUE(BuildPlanner("constant-velocity").Config().empty());
}

TEST(Planners, ALearnedPlannerRecordsItsCheckpointsIdentity) {
  PlannerArgs args;
  args.checkpoint = std::string(GTRS_SOURCE_DIR) + "/data/models/gtrs_dense";
  args.vocab = std::string(GTRS_SOURCE_DIR) + "/" + PlannerArgs{}.vocab;
  const BuiltPlanner built = BuildPlanner("gtrs-dense", args);
  const nlohmann::ordered_json config = built.Config();
  std::ifstream in(args.checkpoint + "/checkpoint.pt", std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  EXPECT_EQ(config["weights_sha256"], core::Sha256Hex(bytes.str()));
  EXPECT_EQ(config["checkpoint_manifest"]["format"], "gtrs-scorer-checkpoint/1");
  EXPECT_EQ(config["candidate_block"], 1024);
}

TEST(Planners, AnEnsembleRecordsEachMembersIdentityAndWeight) {
  PlannerArgs args;
  const std::string shipped = std::string(GTRS_SOURCE_DIR) + "/data/models/gtrs_dense";
  args.vocab = std::string(GTRS_SOURCE_DIR) + "/" + PlannerArgs{}.vocab;
  testing::ExpectInputError([&] { BuildPlanner("gtrs-e", args); }, "--members", {"at least two"});
  args.members = {shipped, shipped};
  args.member_weights = {1.0};
  testing::ExpectInputError([&] { BuildPlanner("gtrs-e", args); }, "--member-weights",
                            {"1 weights for 2 members"});
  args.member_weights = {1.0, -3.0};
  testing::ExpectInputError([&] { BuildPlanner("gtrs-e", args); }, "--member-weights",
                            {"weight 2"});
  args.member_weights = {1.0, 3.0};
  const BuiltPlanner built = BuildPlanner("gtrs-e", args);
  EXPECT_EQ(built.planner->name(), "gtrs-e");
  const nlohmann::ordered_json config = built.Config();
  ASSERT_EQ(config["members"].size(), 2u);
  EXPECT_EQ(config["members"][1]["weight"], 3.0);
  EXPECT_EQ(config["members"][0]["weights_sha256"], BuildPlanner("gtrs-dense",
                                                                 [&] {
                                                                   PlannerArgs d = args;
                                                                   d.checkpoint = shipped;
                                                                   return d;
                                                                 }())
                                                        .Config()["weights_sha256"]);
}

TEST(Planners, OnlyTheExpertIsTheSimulatorsDriver) {
  for (const std::string& name : {"pdm-closed", "pdm-closed-navsim", "constant-velocity"})
    EXPECT_FALSE(MakePlanner(name)->is_simulator_driver()) << name;
  EXPECT_TRUE(MakePlanner("expert")->is_simulator_driver());
}

}  // namespace
}  // namespace gtrs::bench

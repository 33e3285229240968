// `gtrs-bench run` on fake worlds: the results folder, reproducibility
// across repeats and job counts, failures recorded rather than scored.

#include "bench/run_command.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "bench/planners.h"
#include "bench/results/run_folder.h"
#include "core/error.h"
#include "core/sha256.h"
#include "planner/constant_velocity.h"
#include "planner/gtrs/checkpoint_manifest.h"
#include "planner/gtrs/diffusion_policy.h"
#include "planner/gtrs/scorer.h"
#include "tests/support/disk_faults.h"
#include "tests/support/fake_suite.h"
#include "tests/support/fake_world.h"
#include "tests/support/test_support.h"

namespace gtrs::bench {
namespace {

using testing::Read;
namespace fs = std::filesystem;

using testing::FakeSuite;

sim::WorldFactory Factory() { return testing::FakeSuiteFactory(); }

class RunCommand : public testing::TempDirTest {};

TEST_F(RunCommand, WritesTheResultsFolderReproduciblyForAnyJobCount) {
  RunArgs args;
  args.progress = false;
  args.out_dir = Temp("one");
  std::ostringstream out1, out2, progress;
  RunSuite(args, FakeSuite(), Factory(), out1, progress);
  args.out_dir = Temp("two");
  args.jobs = 2;
  RunSuite(args, FakeSuite(), Factory(), out2, progress);
  for (const char* f : {"scenes.csv", "summary.json"})
    EXPECT_EQ(Read(Temp(std::string("one/") + f)), Read(Temp(std::string("two/") + f))) << f;
  EXPECT_EQ(out1.str().substr(0, out1.str().find("time:")),
            out2.str().substr(0, out2.str().find("time:")));
  const auto summary = nlohmann::json::parse(Read(Temp("one/summary.json")));
  EXPECT_EQ(summary["scenarios"], 4);
  EXPECT_EQ(summary["scenes"], 3 * (2 + 2 * 2));
  ASSERT_EQ(summary["harness_failures"].size(), 1u);
  EXPECT_EQ(summary["harness_failures"][0]["scenario"], "s3");
  EXPECT_TRUE(summary["epdms"].is_number());
  const auto manifest = nlohmann::json::parse(Read(Temp("one/manifest.json")));
  for (const char* k : {"harness_revision", "metric_spec", "suite", "planner", "seeds", "options"})
    EXPECT_TRUE(manifest.contains(k)) << k;
  EXPECT_EQ(manifest["seeds"]["s2"], 102);
  EXPECT_EQ(manifest["options"]["traffic"], "reactive");
  EXPECT_EQ(manifest["options"]["planner_budget_s"], 5.0);
  EXPECT_FALSE(manifest["options"].contains("planner_memory_mb"));  // written only when set
  // scenes.csv: header plus one row per scene.
  std::istringstream csv(Read(Temp("one/scenes.csv")));
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "token,scenario,stage,group,weight,metric,nc,dac,ddc,tlc,ep,ttc,lk,hc,ec,epdms,"
            "planner_failure,failure");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 18);
  EXPECT_NE(out1.str().find("stage 1"), std::string::npos);
  EXPECT_NE(out1.str().find("EPDMS"), std::string::npos);
  // The results module reads the folder back whole.
  const results::RunFolder back = results::ReadRunFolder(Temp("one"));
  EXPECT_EQ(back.scenes.size(), 18u);
  EXPECT_EQ(back.scenes.front().scenario, "s0");
  EXPECT_EQ(back.scenes.front().metric, metrics::MetricVersion::kEpdms);
  EXPECT_NE(Read(Temp("one/scenes.csv")).find(",navsim-v2-epdms,"), std::string::npos);
  EXPECT_EQ(back.manifest["options"]["mode"], "two-stage");
  EXPECT_EQ(results::ScenesCsv(back.scenes), Read(Temp("one/scenes.csv")));
}

TEST_F(RunCommand, PdmClosedAboveConstantVelocityAndExpertRowRuns) {
  std::map<std::string, double> score;
  for (const std::string& planner : {"pdm-closed", "constant-velocity", "expert"}) {
    RunArgs args;
    args.progress = false;
    args.planner = planner;
    args.out_dir = Temp(planner);
    std::ostringstream out, progress;
    RunSuite(args, FakeSuite(), Factory(), out, progress);
    score[planner] =
        nlohmann::json::parse(Read(Temp(planner + "/summary.json")))["epdms"].get<double>();
  }
  EXPECT_GT(score["pdm-closed"], score["constant-velocity"]);
  EXPECT_GT(score["expert"], 0.0);
}

// Constant velocity that insists on real rendered views, rotated as asked.
class RenderedViewsPlanner : public planner::Planner {
 public:
  std::string name() const override { return "rendered-views"; }
  bool needs_cameras() const override { return true; }
  bool needs_back_view() const override { return true; }
  core::Trajectory Plan(const planner::PlannerInput& in) override {
    if (!in.cameras || in.cameras->front.width != 256 || in.cameras->front.height != 64 ||
        in.cameras->back.empty() || in.cameras->bev.empty() || in.cameras->rotation_deg != 12.5)
      throw std::runtime_error("views missing or not as configured");
    return cv_.Plan(in);
  }

 private:
  planner::ConstantVelocityPlanner cv_;
};

TEST_F(RunCommand, SensorPlannersGetRenderedViewsAndTheManifestSaysHow) {
  RegisterPlanner("rendered-views", [] { return std::make_unique<RenderedViewsPlanner>(); });
  RunArgs args;
  args.progress = false;
  args.planner = "rendered-views";
  args.views.rotation_deg = 12.5;
  args.views.shift = "0.2,0,0.1";
  args.views.view_size = "256x64";
  args.limit = 1;
  args.out_dir = Temp("views");
  std::ostringstream out, progress;
  RunSuite(args, FakeSuite(), Factory(), out, progress);
  const auto manifest = nlohmann::json::parse(Read(Temp("views/manifest.json")));
  EXPECT_EQ(manifest["views"]["rendered"], true);
  EXPECT_EQ(manifest["views"]["rotation_deg"], 12.5);
  EXPECT_EQ(manifest["views"]["back_view"], true);
  EXPECT_EQ(manifest["views"]["shift_m"], nlohmann::json::parse("[0.2, 0.0, 0.1]"));
  EXPECT_EQ(manifest["views"]["degrade_stage1"], "none,seed=0");
  EXPECT_NE(manifest["views"]["degrade_stage2"].get<std::string>().find("warp:"),
            std::string::npos);
  const std::string csv = Read(Temp("views/scenes.csv"));
  EXPECT_EQ(csv.find(",1,\""), std::string::npos) << csv;  // no planner failure
  const auto timing = nlohmann::json::parse(Read(Temp("views/timing.json")));
  EXPECT_GT(timing["render_s"].get<double>(), 0.0);
  EXPECT_NE(out.str().find("rendering"), std::string::npos);

  args.views.degrade = "gauss:sigma=-1";
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--degrade", {"sigma"});
  args.views.degrade = "";
  args.views.view_size = "256by64";
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--view-size", {"WIDTHxHEIGHT"});
  args.views.view_size = "256x64";
  args.views.shift = "0.5,0.1";
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--shift", {"DX,DY,DZ"});
  args.views.shift = "";
  args.views.pitch_deg = 60.0;
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--pitch", {"[-45, 45]"});
}

// The shipped GTRS-Dense model drives from the command line's defaults:
// V_L candidates in blocks of the 1024 it was trained on, all in the manifest.
TEST_F(RunCommand, ShippedGtrsDenseScoresVLInTrainedBlocks) {
  RunArgs args;
  args.progress = false;
  args.planner = "gtrs-dense";
  args.planner_args.checkpoint = std::string(GTRS_SOURCE_DIR) + "/data/models/gtrs_dense";
  args.planner_args.vocab = std::string(GTRS_SOURCE_DIR) + "/" + PlannerArgs{}.vocab;
  args.limit = 1;
  args.out_dir = Temp("dense");
  std::ostringstream out, progress;
  RunSuite(args, FakeSuite(), Factory(), out, progress);
  const auto manifest = nlohmann::json::parse(Read(Temp("dense/manifest.json")));
  const auto& config = manifest["planner"]["config"];
  EXPECT_NE(config["vocab"].get<std::string>().find("train_8192.npy"), std::string::npos);
  EXPECT_EQ(config["candidate_block"], 1024);
  EXPECT_EQ(config["checkpoint_manifest"]["format"], "gtrs-scorer-checkpoint/1");
  const std::string csv = Read(Temp("dense/scenes.csv"));
  EXPECT_EQ(csv.find(",1,\""), std::string::npos) << csv;  // no planner failure
  const auto summary = nlohmann::json::parse(Read(Temp("dense/summary.json")));
  EXPECT_GT(summary["scenes"].get<int>(), 0);
}

// GTRS-E of two members (the shipped model twice, weighted 1 and 3) drives
// from the command line and records its members.
TEST_F(RunCommand, AnEnsembleRunsAndRecordsItsMembers) {
  RunArgs args;
  args.progress = false;
  args.planner = "gtrs-e";
  const std::string shipped = std::string(GTRS_SOURCE_DIR) + "/data/models/gtrs_dense";
  args.planner_args.members = {shipped, shipped};
  args.planner_args.member_weights = {1.0, 3.0};
  args.planner_args.vocab = std::string(GTRS_SOURCE_DIR) + "/" + PlannerArgs{}.vocab;
  args.limit = 1;
  args.out_dir = Temp("ensemble");
  std::ostringstream out, progress;
  RunSuite(args, FakeSuite(), Factory(), out, progress);
  const auto manifest = nlohmann::json::parse(Read(Temp("ensemble/manifest.json")));
  EXPECT_EQ(manifest["planner"]["config"]["members"].size(), 2u);
  const std::string csv = Read(Temp("ensemble/scenes.csv"));
  EXPECT_EQ(csv.find(",1,\""), std::string::npos) << csv;  // no planner failure
}

// The generator's planners drive from the command line: gtrs-dp-random on
// an (untrained) generator that looks at the front and back views, and the
// shipped GTRS-Dense scoring its proposals with V_L; both recorded.
TEST_F(RunCommand, GeneratorPlannersRunAndRecordTheGenerator) {
  planner::DpConfig c;
  c.back_view = true;
  c.cnn_channels = {8, 8, 8, 8};
  c.d_model = 16, c.heads = 2, c.ffn = 32, c.decoder_layers = 1, c.diffusion_steps = 10;
  planner::WriteGeneratorCheckpoint(Temp("gen"), planner::DiffusionPolicy(c, {0.0, 0.0, 5.0, 2.0}),
                                    {{"steps", 0}});
  for (const std::string name : {"gtrs-dp-random", "gtrs-dense"}) {
    RunArgs args;
    args.progress = false;
    args.planner = name;
    args.planner_args.checkpoint = std::string(GTRS_SOURCE_DIR) + "/data/models/gtrs_dense";
    args.planner_args.vocab = std::string(GTRS_SOURCE_DIR) + "/" + PlannerArgs{}.vocab;
    args.planner_args.generator = Temp("gen");
    args.planner_args.proposals = 7;
    args.limit = 1;
    args.out_dir = Temp(name);
    std::ostringstream out, progress;
    RunSuite(args, FakeSuite(), Factory(), out, progress);
    const auto manifest = nlohmann::json::parse(Read(Temp(name + "/manifest.json")));
    const auto& config = manifest["planner"]["config"];
    EXPECT_EQ(config["proposals"], 7) << name;
    EXPECT_EQ(config["generator_manifest"]["manifest"]["format"], "gtrs-dp-checkpoint/1") << name;
    EXPECT_EQ(config["generator_manifest"]["weights_sha256"].get<std::string>().size(), 64u);
    const std::string csv = Read(Temp(name + "/scenes.csv"));
    EXPECT_EQ(csv.find(",1,\""), std::string::npos) << csv;  // no planner failure
  }
  RunArgs args;
  args.out_dir = Temp("none");
  args.planner = "gtrs-dp-random";
  std::ostringstream out, progress;
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--generator", {"needs a generator folder"});
}

TEST_F(RunCommand, GtrsAugRunsAndRecordsItsTeacher) {
  // A GTRS-Aug folder as training leaves it: the student, the EMA teacher
  // (other weights) and the manifest.
  planner::ScorerConfig c;
  c.cnn_channels = {8, 8, 8, 8};
  c.d_model = 16, c.heads = 2, c.ffn = 32, c.decoder_layers = 1;
  c.tokenizer_hidden = c.head_hidden = 32;
  c.hc_head = true;
  c.refine_layers = 1;
  c.refine_topk = 16;
  fs::create_directories(Temp("aug"));
  planner::Scorer(c).Save(Temp("aug/checkpoint.pt"));
  c.seed = 1;
  planner::Scorer(c).Save(Temp("aug/teacher.pt"));
  const std::string vocab = std::string(GTRS_SOURCE_DIR) + "/" + PlannerArgs{}.vocab;
  nlohmann::json m = {
      {"format", planner::kCheckpointFormat},
      {"vocabulary", {{"file", "train_8192.npy"}, {"hash", "x"}, {"candidates", 2048}}},
      {"dataset_hash", "y"},
      {"steps", 0},
      {"config", {{"scorer", c}, {"train", {{"keep_fraction", 0.5}, {"ema_teacher", true}}}}}};
  std::ofstream(Temp("aug/checkpoint.json")) << m.dump(1);
  for (bool refined : {false, true}) {
    RunArgs args;
    args.progress = false;
    args.db.clear();
    args.planner = "gtrs-aug";
    args.planner_args.checkpoint = Temp("aug");
    args.planner_args.vocab = vocab;
    args.planner_args.refined = refined;
    args.limit = 1;
    args.out_dir = Temp(refined ? "refined" : "first");
    std::ostringstream out, progress;
    RunSuite(args, FakeSuite(), Factory(), out, progress);
    const auto manifest = nlohmann::json::parse(Read(args.out_dir + "/manifest.json"));
    const auto& config = manifest["planner"]["config"];
    EXPECT_EQ(manifest["planner"]["name"], "gtrs-aug");
    EXPECT_EQ(config["variant"], "gtrs-aug");  // GTRS-Aug's selection weights by default
    EXPECT_EQ(config["teacher_sha256"], core::Sha256Hex(Read(Temp("aug/teacher.pt"))));
    EXPECT_EQ(config.value("refined", false), refined);
    const std::string csv = Read(args.out_dir + "/scenes.csv");
    EXPECT_EQ(csv.find(",1,\""), std::string::npos) << csv;  // no planner failure
  }
  EXPECT_NE(Read(Temp("first/plans.csv")), "");
  // gtrs-aug refuses a folder without a teacher.
  RunArgs args;
  args.progress = false;
  args.db.clear();
  args.planner = "gtrs-aug";
  args.planner_args.checkpoint = std::string(GTRS_SOURCE_DIR) + "/data/models/gtrs_dense";
  args.planner_args.vocab = vocab;
  args.out_dir = Temp("no_teacher");
  std::ostringstream out, progress;
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            args.planner_args.checkpoint, {"EMA teacher"});
}

TEST_F(RunCommand, ShardsMergeIntoTheUnshardedRunByteForByte) {
  const scenarios::Suite suite = FakeSuite(6);
  // A scenario's shard is its name's: the same in a reordered suite.
  scenarios::Suite reversed = suite;
  std::reverse(reversed.scenarios.begin(), reversed.scenarios.end());
  std::vector<int> counts(3, 0);
  for (const scenarios::Scenario& s : suite.scenarios) ++counts[ShardOf(s.name, 3)];
  for (int c : counts) EXPECT_GT(c, 0);  // (this suite's names fill every shard)
  EXPECT_EQ(ShardOf("s1", 3), ShardOf("s1", 3));
  for (const std::string mode : {"two-stage", "closed-loop"}) {
    RunArgs args;
    args.progress = false;
    args.db.clear();
    args.mode = mode;
    args.jobs = 1;
    args.out_dir = Temp(mode + "/whole");
    std::ostringstream out, progress;
    RunSuite(args, suite, Factory(), out, progress);
    std::vector<std::string> shards;
    for (int i = 0; i < 3; ++i) {
      args.shard = std::to_string(i) + "/3";
      args.jobs = 1 + i % 2;  // any job count
      args.out_dir = Temp(mode + "/shard" + std::to_string(i));
      RunSuite(args, suite, Factory(), out, progress);
      shards.push_back(args.out_dir);
      EXPECT_TRUE(fs::exists(args.out_dir + "/shard.json"));
    }
    // Given in any order.
    std::reverse(shards.begin(), shards.end());
    MergeShards(shards, Temp(mode + "/merged"), "", out);
    for (const char* f : {"scenes.csv", "plans.csv", "summary.json"})
      EXPECT_EQ(Read(Temp(mode + "/whole/" + f)), Read(Temp(mode + "/merged/" + f)))
          << mode << " " << f;
    auto whole = nlohmann::json::parse(Read(Temp(mode + "/whole/manifest.json")));
    auto merged = nlohmann::json::parse(Read(Temp(mode + "/merged/manifest.json")));
    EXPECT_EQ(merged["merged_shards"], 3);
    merged.erase("merged_shards");
    whole["options"].erase("jobs");
    merged["options"].erase("jobs");
    EXPECT_EQ(whole, merged) << mode;
  }
  // Refusals: a shard missing, one given twice, a shard of another run, a
  // folder that is no shard.
  const std::string a = Temp("two-stage/shard0"), b = Temp("two-stage/shard1"),
                    c = Temp("two-stage/shard2");
  std::ostringstream out, progress;
  testing::ExpectInputError(
      [&] {
        MergeShards({a, b}, Temp("m1"), "", out);
      },
      "merge", {"shard 2 of 3 is missing"});
  testing::ExpectInputError(
      [&] {
        MergeShards({a, b, c, b}, Temp("m2"), "", out);
      },
      b, {"is shard 1 of 3, which " + b + " is too"});
  RunArgs other;
  other.progress = false;
  other.db.clear();
  other.planner = "constant-velocity";
  other.shard = "1/3";
  other.out_dir = Temp("other1");
  RunSuite(other, suite, Factory(), out, progress);
  testing::ExpectInputError(
      [&] {
        MergeShards({a, Temp("other1"), c}, Temp("m3"), "", out);
      },
      Temp("other1"), {"another run", "planner"});
  testing::ExpectInputError(
      [&] {
        MergeShards({a, b, Temp("two-stage/whole")}, Temp("m4"), "", out);
      },
      Temp("two-stage/whole"), {"not a shard folder"});
  EXPECT_FALSE(fs::exists(Temp("m1")));
  // A damaged record is refused naming the file and the field.
  fs::copy(c, Temp("damaged"), fs::copy_options::recursive);
  auto record = nlohmann::json::parse(Read(Temp("damaged/shard.json")));
  record["results"][0].erase("text");
  std::ofstream(Temp("damaged/shard.json")) << record.dump();
  testing::ExpectInputError(
      [&] {
        MergeShards({a, b, Temp("damaged")}, Temp("m5"), "", out);
      },
      Temp("damaged/shard.json") + ": results[0].text", {"missing field"});
  // The reordered suite's shard 1 holds the same scenarios.
  other.planner = "pdm-closed";
  other.out_dir = Temp("reversed1");
  RunSuite(other, reversed, Factory(), out, progress);
  auto scenarios_of = [](const std::string& dir) {
    std::set<std::string> names;
    for (const auto& r : results::ReadRunFolder(dir).scenes) names.insert(r.scenario);
    return names;
  };
  EXPECT_EQ(scenarios_of(Temp("reversed1")), scenarios_of(b));
  EXPECT_FALSE(scenarios_of(b).empty());
  // Bad --shard values; several planners shard entry by entry (sweep --merge joins them).
  for (const std::string bad : {"3/3", "a/3", "1", "-1/3", "0/0", "1/3x"})
    testing::ExpectInputError([&] { ParseShard(bad); }, "--shard", {"expected I/N"});
  EXPECT_EQ(ParseShard("2/5").index, 2);
  EXPECT_EQ(ParseShard("").count, 1);
  other.planner = "pdm-closed,constant-velocity";
  other.out_dir = Temp("several");
  RunSuite(other, suite, Factory(), out, progress);
  for (const char* p : {"pdm-closed", "constant-velocity"})
    EXPECT_TRUE(std::filesystem::exists(Temp("several/") + p + "/" + kShardFile)) << p;
}

TEST_F(RunCommand, BadArgumentsAreRefusedBeforeAnyWork) {
  std::ostringstream out, progress;
  RunArgs args;
  args.out_dir = Temp("x");
  args.planner = "magic";
  EXPECT_THROW(RunSuite(args, FakeSuite(), Factory(), out, progress), core::InputError);
  args.planner = "pdm-closed";
  args.traffic = "psychic";
  EXPECT_THROW(RunSuite(args, FakeSuite(), Factory(), out, progress), core::InputError);
  args.traffic = "reactive";
  args.jobs = 0;
  EXPECT_THROW(RunSuite(args, FakeSuite(), Factory(), out, progress), core::InputError);
  args.jobs = 1;
  args.planner_budget_s = 0.0;
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--planner-budget-s", {"must be a positive number of seconds, got 0"});
  args.planner_budget_s = 5.0;
  args.planner_memory_mb = -1.0;
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--planner-memory-mb", {"0 (no limit) or a positive number, got -1"});
  args.planner_memory_mb = 0.0;
  args.diagnostics_dir = Temp("diag");  // closed loop only
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--diagnostics", {"--mode closed-loop only"});
  EXPECT_FALSE(std::filesystem::exists(Temp("diag")));
  EXPECT_FALSE(std::filesystem::exists(Temp("x/summary.json")));
}

}  // namespace
}  // namespace gtrs::bench

namespace gtrs::bench {
namespace {

TEST_F(RunCommand, ClosedLoopResultsAreReproducibleForAnyJobCount) {
  RunArgs args;
  args.progress = false;
  args.mode = "closed-loop";
  scenarios::Suite suite = FakeSuite();
  for (auto& s : suite.scenarios) s.duration_s = 3.0;
  std::ostringstream out, progress;
  args.out_dir = Temp("cl1");
  RunSuite(args, suite, Factory(), out, progress);
  args.out_dir = Temp("cl2");
  args.jobs = 3;
  RunSuite(args, suite, Factory(), out, progress);
  for (const char* f : {"scenes.csv", "summary.json"})
    EXPECT_EQ(Read(Temp(std::string("cl1/") + f)), Read(Temp(std::string("cl2/") + f))) << f;
  const auto summary = nlohmann::json::parse(Read(Temp("cl1/summary.json")));
  EXPECT_EQ(summary["mode"], "closed-loop");
  EXPECT_EQ(summary["plans"], 3 * 6);
  EXPECT_TRUE(summary["driven"].contains("mean_route_completion"));
  // nuPlan's CLS for the suite and per scenario.
  EXPECT_GE(summary["driven"]["cls"]["score"].get<double>(), 0.0);
  ASSERT_EQ(summary["driven_per_scenario"].size(),
            suite.scenarios.size() - summary["harness_failures"].size());
  ASSERT_FALSE(summary["driven_per_scenario"].empty());
  EXPECT_TRUE(summary["driven_per_scenario"][0]["cls"].contains("ego_progress_along_expert_route"));
  const auto timing = nlohmann::json::parse(Read(Temp("cl1/timing.json")));
  EXPECT_GT(timing["real_time_factor"].get<double>(), 0.0);
  // The driven part alone runs faster than the whole (which opens worlds).
  EXPECT_GT(timing["driven_real_time_factor"].get<double>(),
            timing["real_time_factor"].get<double>());
  args.traffic = "log-replay";
  EXPECT_THROW(RunSuite(args, suite, Factory(), out, progress), core::InputError);
}

TEST_F(RunCommand, PlannersThatCannotDriveClosedLoopAreRefusedBeforeAnyWork) {
  // The expert replays the logged future, which a closed-loop drive lacks:
  // before, every plan was a planner failure.
  RunArgs args;
  args.progress = false;
  args.mode = "closed-loop";
  args.planner = "expert";
  args.out_dir = Temp("expert-cl");
  std::ostringstream out, progress;
  testing::ExpectInputError(
      [&] { RunSuite(args, FakeSuite(), Factory(), out, progress); }, "--planner",
      {"'expert' cannot drive closed loop", "logged future", "--mode two-stage"});
  EXPECT_FALSE(std::filesystem::exists(Temp("expert-cl")));
}

}  // namespace
}  // namespace gtrs::bench

namespace gtrs::bench {
namespace {

// Several planners in one run share each scenario's warm-up and give the
// files separate runs give, in two-stage and in closed loop.
TEST_F(RunCommand, SeveralPlannersInOneRunEqualSeparateRuns) {
  for (const std::string mode : {"two-stage", "closed-loop"}) {
    scenarios::Suite suite = FakeSuite();
    for (auto& s : suite.scenarios) s.duration_s = 3.0;
    RunArgs args;
    args.progress = false;
    args.mode = mode;
    args.planner = "pdm-closed,constant-velocity";
    args.out_dir = Temp(mode + "/both");
    std::ostringstream out, progress;
    EXPECT_EQ(RunSuite(args, suite, Factory(), out, progress), Temp(mode + "/both"));
    EXPECT_NE(out.str().find("== constant-velocity"), std::string::npos);
    for (const std::string planner : {"pdm-closed", "constant-velocity"}) {
      RunArgs one = args;
      one.planner = planner;
      one.out_dir = Temp(mode + "/" + planner);
      RunSuite(one, suite, Factory(), out, progress);
      for (const char* f : {"scenes.csv", "summary.json", "manifest.json"})
        EXPECT_EQ(Read(Temp(mode + "/both/" + planner + "/" + f)),
                  Read(Temp(mode + "/" + planner + "/" + f)))
            << mode << " " << planner << " " << f;
    }
    // s3's simulator fails: a harness failure in each, as in a run of its own.
    const auto summary =
        nlohmann::json::parse(Read(Temp(mode + "/both/constant-velocity/summary.json")));
    ASSERT_EQ(summary["harness_failures"].size(), 1u);
    EXPECT_EQ(summary["harness_failures"][0]["error"], "SUMO failed on s3");
  }
}

TEST_F(RunCommand, SeveralCheckpointsNeedOnePlannerAndDistinctNames) {
  RunArgs args;
  args.progress = false;
  args.planner = "pdm-closed,constant-velocity";
  args.planner_args.checkpoint = "a,b";
  std::ostringstream out, progress;
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--checkpoint", {"one planner"});
  args.planner = "pdm-closed,pdm-closed";
  args.planner_args.checkpoint = "a";
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--planner", {"given twice"});
  args.planner = "pdm-closed,nope";
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            "--planner", {"unknown planner 'nope'"});
}

// Registers test planner P under `name` the first time a test asks.
template <typename P>
void RegisterOnce(const std::string& name) {
  static const bool registered =
      (RegisterPlanner(name, [] { return std::make_unique<P>(); }), true);
  (void)registered;
}

// Constant velocity that kills its whole process group (the run and its
// workers, as kill -9 of a job would) when it plans a scene of the scenario
// named in GTRS_TEST_KILL_AT.
class KillSwitch : public planner::Planner {
 public:
  std::string name() const override { return "kill-switch"; }
  core::Trajectory Plan(const planner::PlannerInput& in) override {
    const char* at = std::getenv("GTRS_TEST_KILL_AT");
    if (at && in.scene.token.rfind(std::string(at) + "/", 0) == 0) ::kill(0, SIGKILL);
    return cv_.Plan(in);
  }

 private:
  planner::ConstantVelocityPlanner cv_;
};

// Runs `args` in a child process of its own process group, killed at
// scenario `at`; returns whether it died by SIGKILL.
bool RunKilledAt(const RunArgs& args, const std::string& at) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    ::setenv("GTRS_TEST_KILL_AT", at.c_str(), 1);
    std::ostringstream out, progress;
    try {
      RunSuite(args, FakeSuite(), Factory(), out, progress);
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

TEST_F(RunCommand, AKilledRunGoesOnWhereItStoppedAndWritesTheSameBytes) {
  RegisterOnce<KillSwitch>("kill-switch");
  RunArgs args;
  args.progress = false;
  args.planner = "kill-switch";
  args.jobs = 1;  // scenarios in order: those before the kill are finished
  args.out_dir = Temp("whole");
  std::ostringstream out, progress;
  RunSuite(args, FakeSuite(), Factory(), out, progress);
  EXPECT_FALSE(std::filesystem::exists(Temp("whole/.work")));
  // Killed in s1, then again in s2 (after keeping s0), then finished.
  args.out_dir = Temp("resumed");
  ASSERT_TRUE(RunKilledAt(args, "s1"));
  EXPECT_TRUE(std::filesystem::exists(Temp("resumed/.work/0.json")));
  EXPECT_FALSE(std::filesystem::exists(Temp("resumed/scenes.csv")));
  ASSERT_TRUE(RunKilledAt(args, "s2"));
  // Another planner, another option or another suite is refused, naming it.
  RunArgs other = args;
  other.planner = "constant-velocity";
  testing::ExpectInputError([&] { RunSuite(other, FakeSuite(), Factory(), out, progress); },
                            Temp("resumed"),
                            {"interrupted run of another command", "planner.name", ".work"});
  other = args;
  other.human_filter = false;
  testing::ExpectInputError([&] { RunSuite(other, FakeSuite(), Factory(), out, progress); },
                            Temp("resumed"), {"options.human_filter"});
  // Any job count goes on with it.
  args.jobs = 2;
  std::ostringstream resumed;
  RunSuite(args, FakeSuite(), Factory(), resumed, progress);
  EXPECT_NE(resumed.str().find("kept 2 of 4 finished scenarios"), std::string::npos)
      << resumed.str();
  EXPECT_FALSE(std::filesystem::exists(Temp("resumed/.work")));
  for (const char* f : {"scenes.csv", "summary.json", "plans.csv"}) {
    EXPECT_FALSE(Read(Temp(std::string("whole/") + f)).empty()) << f;
    EXPECT_EQ(Read(Temp(std::string("resumed/") + f)), Read(Temp(std::string("whole/") + f))) << f;
  }
  auto whole = nlohmann::json::parse(Read(Temp("whole/manifest.json")));
  auto again = nlohmann::json::parse(Read(Temp("resumed/manifest.json")));
  EXPECT_EQ(again["options"]["jobs"], 2);  // the manifest says how this command ran
  again["options"]["jobs"] = whole["options"]["jobs"];
  EXPECT_EQ(again, whole);
}

// Constant velocity that, the first time it plans a scene of scenario s1,
// kills the worker process running that scenario from outside it (the
// worker is the child of the process named in GTRS_TEST_RUN_PID; planning
// may happen in a rollout child of the worker).
class WorkerKiller : public planner::Planner {
 public:
  std::string name() const override { return "worker-killer"; }
  core::Trajectory Plan(const planner::PlannerInput& in) override {
    const char* mark = std::getenv("GTRS_TEST_KILL_MARK");
    if (mark && in.scene.token.rfind("s1/", 0) == 0 && !std::filesystem::exists(mark)) {
      std::ofstream(mark) << "killed once";
      const pid_t run = static_cast<pid_t>(std::atol(std::getenv("GTRS_TEST_RUN_PID")));
      pid_t worker = ::getpid();
      for (pid_t parent = ::getppid(); parent != run; parent = ParentOf(parent)) worker = parent;
      ::kill(worker, SIGKILL);
      ::_exit(1);  // a rollout child below the worker must not outlive it
    }
    return cv_.Plan(in);
  }

 private:
  static pid_t ParentOf(pid_t pid) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    std::getline(stat, line);
    // pid (comm) state ppid ...: comm may hold spaces, so read after ')'.
    std::istringstream rest(line.substr(line.rfind(')') + 2));
    char state = 0;
    long ppid = 0;
    rest >> state >> ppid;
    return static_cast<pid_t>(ppid);
  }
  planner::ConstantVelocityPlanner cv_;
};

TEST_F(RunCommand, AWorkerKilledFromOutsideIsRetriedOnceAndTheResultsAreUnchanged) {
  RegisterOnce<WorkerKiller>("worker-killer");
  RunArgs args;
  args.progress = false;
  args.planner = "worker-killer";
  args.jobs = 2;
  args.out_dir = Temp("whole");
  std::ostringstream out, progress;
  RunSuite(args, FakeSuite(), Factory(), out, progress);
  ::setenv("GTRS_TEST_RUN_PID", std::to_string(::getpid()).c_str(), 1);
  ::setenv("GTRS_TEST_KILL_MARK", Temp("killed").c_str(), 1);
  args.out_dir = Temp("retried");
  std::ostringstream progress2;
  RunSuite(args, FakeSuite(), Factory(), out, progress2);
  ::unsetenv("GTRS_TEST_KILL_MARK");
  EXPECT_TRUE(std::filesystem::exists(Temp("killed")));
  EXPECT_NE(progress2.str().find("the worker of scenario s1 was killed by signal 9; running it "
                                 "once more"),
            std::string::npos)
      << progress2.str();
  for (const char* f : {"scenes.csv", "summary.json", "plans.csv"})
    EXPECT_EQ(Read(Temp(std::string("retried/") + f)), Read(Temp(std::string("whole/") + f))) << f;
}

// A disk that fills up while the results are written: the run fails naming
// the file and the reason, leaves no folder a reader would take for a
// finished run (no summary.json, no temporary files), keeps its finished
// scenarios, and the same command afterwards writes the same bytes as a run
// that never failed. An --out that cannot be a folder is refused first.
TEST_F(RunCommand, AFullDiskLeavesNoFinishedLookingFolderAndTheRunGoesOnAfterwards) {
  RunArgs args;
  args.progress = false;
  args.out_dir = Temp("whole");
  std::ostringstream out, progress;
  RunSuite(args, FakeSuite(), Factory(), out, progress);
  const auto size = [&](const char* f) { return std::filesystem::file_size(Temp(f)); };
  // The journal (the run's key, one entry per scenario) is smaller than the
  // run's largest table, which no longer fits.
  const auto limit = std::max(size("whole/plans.csv"), size("whole/scenes.csv")) - 1;
  args.out_dir = Temp("full");
  const std::string message = testing::InChildWithFileSizeLimit(
      limit, [&] { RunSuite(args, FakeSuite(), Factory(), out, progress); });
  EXPECT_NE(message.find(": cannot write the file: File too large"), std::string::npos) << message;
  EXPECT_EQ(message.rfind(Temp("full/"), 0), 0u) << message;
  EXPECT_FALSE(std::filesystem::exists(Temp("full/summary.json")));
  for (const auto& e : std::filesystem::recursive_directory_iterator(Temp("full")))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  std::ostringstream again;
  RunSuite(args, FakeSuite(), Factory(), again, progress);
  EXPECT_NE(again.str().find("kept 4 of 4 finished scenarios"), std::string::npos) << again.str();
  for (const char* f : {"scenes.csv", "summary.json", "plans.csv"})
    EXPECT_EQ(Read(Temp(std::string("full/") + f)), Read(Temp(std::string("whole/") + f))) << f;

  std::ofstream(Temp("a-file")) << "x";
  args.out_dir = Temp("a-file/results");
  testing::ExpectInputError([&] { RunSuite(args, FakeSuite(), Factory(), out, progress); },
                            Temp("a-file/results/.work"),
                            {"cannot create the folder: Not a directory"});
}

// Constant velocity that never returns from its first plan of scenario s1.
class HangsInS1 : public planner::Planner {
 public:
  std::string name() const override { return "hangs-in-s1"; }
  core::Trajectory Plan(const planner::PlannerInput& in) override {
    if (in.scene.token.rfind("s1/", 0) == 0)
      while (true) ::pause();
    return cv_.Plan(in);
  }

 private:
  planner::ConstantVelocityPlanner cv_;
};

// Where the planner runs in the worker itself (closed loop, log replay), a
// call that never returns is stopped at the budget plus the grace period:
// the worker is killed, its scenario fails saying so, and the other
// scenarios score as they do without the hang.
TEST_F(RunCommand, AHungPlannerInTheWorkerIsStoppedAndCostsItsScenarioOnly) {
  RegisterOnce<HangsInS1>("hangs-in-s1");
  for (const auto& [mode, traffic] : std::vector<std::pair<std::string, std::string>>{
           {"closed-loop", "reactive"}, {"two-stage", "log-replay"}}) {
    RunArgs args;
    args.progress = false;
    args.jobs = 2;
    args.mode = mode;
    args.traffic = traffic;
    args.planner = "constant-velocity";
    args.out_dir = Temp(mode + "-clean");
    std::ostringstream out, progress;
    RunSuite(args, FakeSuite(), Factory(), out, progress);
    args.planner = "hangs-in-s1";
    args.planner_budget_s = 0.2;
    args.planner_grace_s = 0.3;
    args.out_dir = Temp(mode + "-hung");
    RunSuite(args, FakeSuite(), Factory(), out, progress);
    const auto summary = nlohmann::json::parse(Read(Temp(mode + "-hung/summary.json")));
    bool stopped = false;
    for (const auto& f : summary["harness_failures"])
      if (f["scenario"] == "s1") {
        stopped = true;
        EXPECT_EQ(f["error"], "the planner did not return: timed out after 0.5 s") << mode;
      }
    EXPECT_TRUE(stopped) << summary.dump(1);
    const auto rows = [](const std::string& csv) {
      std::istringstream in(csv);
      std::vector<std::string> kept;
      for (std::string line; std::getline(in, line);)
        if (line.rfind("s1/", 0) != 0) kept.push_back(line.substr(line.find(',')));
      return kept;
    };
    EXPECT_EQ(rows(Read(Temp(mode + "-hung/scenes.csv"))),
              rows(Read(Temp(mode + "-clean/scenes.csv"))))
        << mode;
  }
}

}  // namespace
}  // namespace gtrs::bench

// The gtrs-dataset/1 shards, manifest and reader: round trips, random
// access, and refusals of damaged or mismatched datasets.

#include "planner/gtrs/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/png.h"
#include "core/sha256.h"
#include "tests/support/dataset_frames.h"
#include "tests/support/test_support.h"

namespace gtrs::planner {
namespace {

namespace fs = std::filesystem;
using testing::MakeFrame;

class DatasetTest : public testing::TempDirTest {
 protected:
  // A two-shard dataset of 3 + 2 frames, 5 candidates, 2 views.
  DatasetManifest MakeDataset() {
    fs::create_directories(dir_ / "shards");
    DatasetManifest m;
    m.suite_name = "t";
    m.suite_hash = "suitehash";
    m.vocab_file = "v.npy";
    m.vocab_hash = "vocabhash";
    m.candidates = 5;
    m.revision = "test";
    m.rotations_deg = {15.0};
    m.view_width = 16, m.view_height = 8;
    for (int s = 0; s < 2; ++s) {
      std::vector<DatasetFrame> frames;
      for (int i = 0; i < 3 - s; ++i) frames.push_back(MakeFrame(10 * s + i, 5, 2));
      const std::string file = "shards/s" + std::to_string(s) + ".gds";
      WriteDatasetShard(Temp(file), frames, 5);
      std::ifstream in(Temp(file), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      m.shards.push_back({"s" + std::to_string(s), file, static_cast<uint32_t>(frames.size()),
                          bytes.size(), core::Sha256Hex(bytes)});
    }
    WriteDatasetManifest(dir_.string(), m);
    return m;
  }
};

TEST(HalfTest, DiscreteLabelsExactEpClose) {
  for (float v : {0.0f, 0.5f, 1.0f}) EXPECT_EQ(FromHalf(ToHalf(v)), v);
  for (float v : {0.1234f, 0.777f, 0.999f}) EXPECT_NEAR(FromHalf(ToHalf(v)), v, 5e-4);
}

TEST_F(DatasetTest, ShardRoundTrip) {
  const std::vector<DatasetFrame> frames = {MakeFrame(0, 7, 2), MakeFrame(1, 7, 2)};
  WriteDatasetShard(Temp("a.gds"), frames, 7);
  const std::vector<DatasetFrame> back = ReadDatasetShard(Temp("a.gds"));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].token, "s/d1");
  EXPECT_EQ(back[1].future.size(), 8u);
  EXPECT_DOUBLE_EQ(back[1].future[7].x, 20.0);
  EXPECT_EQ(back[1].command, 1);
  EXPECT_EQ(back[0].views[1].labels, frames[0].views[1].labels);
  EXPECT_EQ(back[0].Front(1), core::DecodePng(frames[0].views[1].front_png, "x"));
  EXPECT_EQ(back[0].Bev(0).labels[8], 8);
  EXPECT_FLOAT_EQ(back[1].Label(0, 2, 3), ((2 + 3 + 1) % 3) * 0.5f);
  EXPECT_FALSE(fs::exists(Temp("a.gds.tmp")));
}

TEST_F(DatasetTest, TruncatedOrForeignShardsAreRefused) {
  WriteDatasetShard(Temp("a.gds"), {MakeFrame(0, 7, 1)}, 7);
  const auto size = fs::file_size(Temp("a.gds"));
  fs::resize_file(Temp("a.gds"), size - 20);
  testing::ExpectInputError([&] { ReadDatasetShard(Temp("a.gds")); }, Temp("a.gds"), {"truncated"});
  {
    std::ofstream out(Temp("b.gds"), std::ios::binary);
    out << "NOTASHARD........";
  }
  testing::ExpectInputError([&] { ReadDatasetShard(Temp("b.gds")); }, Temp("b.gds"), {"bad magic"});
}

// Counts a damaged shard claims (found by dataset_shard_fuzz under the
// sanitizers) are checked against the bytes there before anything is
// allocated for them: refused as truncated, never a multi-gigabyte request.
TEST_F(DatasetTest, HugeCountsInADamagedShardAreRefusedBeforeAllocating) {
  WriteDatasetShard(Temp("a.gds"), {MakeFrame(0, 3, 1)}, 3);
  const std::string good = testing::Read(Temp("a.gds"));
  // Header: magic (8), frames, candidates, views (u32 each); then each
  // frame's record length (u64) and record: token length (u32), ...
  for (const auto& [offset, width] :
       std::vector<std::pair<size_t, size_t>>{{12, 4}, {16, 4}, {20, 8}, {28, 4}}) {
    std::string bad = good;
    for (size_t k = 0; k < width; ++k) bad[offset + k] = static_cast<char>(0xff);
    bad[offset + width - 1] = 0x7f;  // huge but positive as a signed count too
    { std::ofstream(Temp("bad.gds"), std::ios::binary) << bad; }
    testing::ExpectInputError([&] { ReadDatasetShard(Temp("bad.gds")); },
                              offset == 20 ? Temp("bad.gds") : Temp("bad.gds") + ": frame 0",
                              {"truncated"});
  }
}

TEST_F(DatasetTest, ReaderGivesRandomAccessAcrossShards) {
  const DatasetManifest m = MakeDataset();
  const DatasetReader r = DatasetReader::Open(dir_.string(), {"vocabhash", "suitehash", true});
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r.Get(4).token, "s/d11");
  EXPECT_EQ(r.Get(0).token, "s/d0");
  EXPECT_EQ(r.Get(3).views[1].labels, MakeFrame(10, 5, 2).views[1].labels);
  EXPECT_EQ(r.manifest().rotations_deg, std::vector<double>{15.0});
  EXPECT_EQ(ReadDatasetManifest(dir_.string()).shards[1].sha256, m.shards[1].sha256);
}

// A shard of a sharded collection records its place; an unsharded
// manifest has no "shard" entry at all (so a merged one equals it).
TEST_F(DatasetTest, ShardPlacesRoundTripAndBadOnesAreRefused) {
  DatasetManifest m = MakeDataset();
  EXPECT_EQ(testing::Read(Temp("dataset.json")).find("\"shard\""), std::string::npos);
  m.shard_index = 1, m.shard_count = 3;
  m.shard_scenarios = {"a", "s0", "s1"};
  WriteDatasetManifest(dir_.string(), m);
  const DatasetManifest back = ReadDatasetManifest(dir_.string());
  EXPECT_EQ(back.shard_index, 1);
  EXPECT_EQ(back.shard_count, 3);
  EXPECT_EQ(back.shard_scenarios, m.shard_scenarios);
  m.shard_index = 3;
  WriteDatasetManifest(dir_.string(), m);
  testing::ExpectInputError([&] { ReadDatasetManifest(dir_.string()); }, Temp("dataset.json"),
                            {"index 3 of 3 is no shard"});
}

TEST_F(DatasetTest, MismatchedOrDamagedDatasetsAreRefused) {
  MakeDataset();
  const std::string manifest = (dir_ / "dataset.json").string();
  testing::ExpectInputError([&] { DatasetReader::Open(dir_.string(), {"otherhash"}); }, manifest,
                            {"vocabulary"});
  testing::ExpectInputError(
      [&] {
        DatasetReader::Open(dir_.string(), {"", "othersuite"});
      },
      manifest, {"suite t"});
  // A shard cut short: the manifest's size catches it before any frame is read.
  const std::string shard = Temp("shards/s1.gds");
  fs::resize_file(shard, fs::file_size(shard) - 1);
  testing::ExpectInputError([&] { DatasetReader::Open(dir_.string()); }, shard,
                            {"truncated or rewritten"});
  // Same size, other bytes: only the hash check sees it.
  MakeDataset();
  {
    std::fstream f(shard, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    f.put('\x7f');
  }
  EXPECT_NO_THROW(DatasetReader::Open(dir_.string()));
  testing::ExpectInputError(
      [&] {
        DatasetReader::Open(dir_.string(), {"", "", true});
      },
      shard, {"SHA-256"});
  {
    std::ofstream out(manifest);
    out << R"({"format": "gtrs-dataset/9"})";
  }
  testing::ExpectInputError([&] { DatasetReader::Open(dir_.string()); }, manifest,
                            {"gtrs-dataset/1"});
}

}  // namespace
}  // namespace gtrs::planner

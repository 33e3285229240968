// The gtrs-dataset/1 shards, manifest and reader: round trips, random
// access, and refusals of damaged or mismatched datasets.

#include "planner/gtrs/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/png.h"
#include "core/sha256.h"
#include "tests/support/test_support.h"

namespace gtrs::planner {
namespace {

namespace fs = std::filesystem;

DatasetFrame MakeFrame(int i, uint32_t candidates, int views) {
  DatasetFrame f;
  f.token = "s/d" + std::to_string(i);
  f.scenario = "s";
  f.time_s = 10.0 + i;
  f.vx = 5.0 + i, f.vy = 0.1, f.ax = -0.5, f.ay = 0.02;
  f.command = i % 4;
  for (int k = 1; k <= 8; ++k) f.future.push_back({2.5 * k, 0.1 * k, 0.01 * k});
  for (int v = 0; v < views; ++v) {
    DatasetFrameView view;
    view.rotation_deg = v * 15.0;
    core::Image im(16, 8);
    for (size_t p = 0; p < im.rgb.size(); ++p) im.rgb[p] = static_cast<uint8_t>(p * 7 + i + v);
    view.front_png = core::EncodePng(im);
    core::LabelImage bev;
    bev.width = bev.height = 4;
    bev.labels = {0, 1, 2, 3, 4, 5, 6, 7, 8, 0, 1, 2, 3, 4, 5, 6};
    view.bev_png = core::EncodePng(bev);
    for (uint32_t c = 0; c < candidates; ++c)
      for (int m = 0; m < kNumLabels; ++m) view.labels.push_back(ToHalf(((c + m + i) % 3) * 0.5f));
    f.views.push_back(std::move(view));
  }
  return f;
}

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

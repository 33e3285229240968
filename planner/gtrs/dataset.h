#pragma once

// GTRS training data (`gtrs-dataset/1`): per frame of a suite's expert
// drives, the camera views, the ego status, the expert's future and, for
// every vocabulary trajectory, the sub-scores the metrics engine gives it
// (the labels GTRS's scorer learns), for the unrotated rig and for each
// rotated view of GTRS-Aug.
//
// On disk, a dataset folder holds `dataset.json` (the manifest: format,
// suite and vocabulary hashes, code revision, options, one entry per shard
// with its size and SHA-256) and `shards/<scenario>.gds`, one binary shard
// per scenario, written whole and atomically, which is what makes a
// collection resumable. Shard layout (little-endian):
//   "GTRSDS02", u32 frames, u32 candidates, u32 views,
//   per frame: u64 record bytes, then the record (see dataset.cc; since
//   version 2 it has a flags byte, bit 0 = synthetic), "GTRSEND1".
// Version 1 shards ("GTRSDS01", no flags) are still read.
// Labels are float16, candidate-major: labels[c * 8 + m], metrics in
// kLabelNames order.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/image.h"
#include "metrics/metric_table.h"

namespace gtrs::planner {

inline constexpr const char* kDatasetFormat = "gtrs-dataset/1";
// The labelled sub-metrics: every one the human filter covers (EC needs a
// pair of frames and is not a per-candidate label).
inline constexpr int kNumLabels = 8;
inline constexpr std::array<metrics::Metric, kNumLabels> kLabelMetrics = {
    metrics::Metric::kNc, metrics::Metric::kDac, metrics::Metric::kDdc, metrics::Metric::kTlc,
    metrics::Metric::kEp, metrics::Metric::kTtc, metrics::Metric::kLk,  metrics::Metric::kHc};
inline constexpr std::array<const char*, kNumLabels> kLabelNames = [] {
  std::array<const char*, kNumLabels> names{};
  for (int i = 0; i < kNumLabels; ++i) names[i] = metrics::Info(kLabelMetrics[i]).key;
  return names;
}();

struct DatasetFrameView {
  double rotation_deg = 0.0;  // the rig's yaw; labels are for the vocabulary in that frame
  std::vector<uint8_t> front_png, back_png, bev_png;  // back may be empty
  std::vector<uint16_t> labels;                       // float16 bits, candidates x kNumLabels
};

struct DatasetFrame {
  std::string token, scenario;
  double time_s = 0.0;                            // simulation time of the frame
  double vx = 0.0, vy = 0.0, ax = 0.0, ay = 0.0;  // ego status, rear axle, ego frame
  int command = 3;                                // planner::DrivingCommand
  // A follow-up frame (collect --followups): the ego placed off the expert's
  // path as stage 2 places it, no history, labelled as stage-2 scenes are
  // scored (no human filter); `future` is SUMO's driver from that start.
  bool synthetic = false;
  std::vector<core::Pose2> future;      // the expert's 8 poses at 0.5 s, ego frame
  std::vector<DatasetFrameView> views;  // views[0] is the unrotated rig

  float Label(size_t view, size_t candidate, int metric) const;
  core::Image Front(size_t view) const;
  core::Image Back(size_t view) const;
  core::LabelImage Bev(size_t view) const;
};

uint16_t ToHalf(float value);
float FromHalf(uint16_t bits);

// Writes a shard atomically (a temporary file, then a rename).
void WriteDatasetShard(const std::string& path, const std::vector<DatasetFrame>& frames,
                       uint32_t candidates);
// Reads a whole shard; throws core::InputError naming the file on a bad
// magic, a truncated or over-long file, or records of the wrong size.
std::vector<DatasetFrame> ReadDatasetShard(const std::string& path);

struct DatasetShardEntry {
  std::string scenario, file;  // file relative to the dataset folder
  uint32_t frames = 0;
  uint64_t bytes = 0;
  std::string sha256;
};

struct DatasetManifest {
  std::string format = kDatasetFormat;
  std::string suite_name, suite_hash;
  std::string vocab_file, vocab_hash;
  uint32_t candidates = 0;
  std::string revision;
  double frame_interval_s = 1.0;
  std::vector<double> rotations_deg;  // the extra views (0 is always views[0])
  int view_width = 0, view_height = 0;
  bool back_view = false;
  // The metric version the labels were scored with (metric_version.h):
  // navsim-v2-epdms or navsim-v1-pdms, whose comfort C sits in the hc label
  // and whose TLC and LK labels are 1.
  std::string metric = "navsim-v2-epdms";
  int followups = 0;  // synthetic follow-up frames per expert frame (collect --followups)
  std::vector<DatasetShardEntry> shards;
  // A part of a sharded collection (collect --shard I/N, for merge): its
  // index and count, and the whole collection's scenarios in suite order.
  // Written only when shard_count > 1, so a merged dataset's manifest is
  // the unsharded one's.
  int shard_index = 0, shard_count = 1;
  std::vector<std::string> shard_scenarios;
};

void WriteDatasetManifest(const std::string& dir, const DatasetManifest& manifest);
DatasetManifest ReadDatasetManifest(const std::string& dir);

// What a user of a dataset expects of it; empty hashes are not checked.
struct DatasetExpectation {
  std::string vocab_hash;  // VocabularyHash of the vocabulary to train with
  std::string suite_hash;  // scenarios::Suite::hash
  bool verify = false;     // also check every shard's SHA-256 (reads everything)
};

// Random access to a collected dataset. Opening checks the manifest, that
// every shard is there with the recorded size and header (and, with
// `verify`, its SHA-256), and the expected hashes.
class DatasetReader {
 public:
  static DatasetReader Open(const std::string& dir, const DatasetExpectation& expected = {});
  size_t size() const { return index_.size(); }
  const DatasetManifest& manifest() const { return manifest_; }
  DatasetFrame Get(size_t i) const;

 private:
  struct Where {
    size_t shard;
    uint64_t offset, bytes;
    int version;  // the shard's
  };
  std::string dir_;
  DatasetManifest manifest_;
  std::vector<Where> index_;
};

}  // namespace gtrs::planner

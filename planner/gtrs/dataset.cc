#include "planner/gtrs/dataset.h"

#include <Eigen/Core>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/files.h"
#include "core/json_reader.h"
#include "core/png.h"
#include "core/sha256.h"

namespace gtrs::planner {

namespace {

namespace fs = std::filesystem;
// Version 2 adds a flags byte per record (bit 0: synthetic); version 1
// shards are still read (their frames are not synthetic).
constexpr char kMagic[9] = "GTRSDS02";
constexpr char kMagicV1[9] = "GTRSDS01";
constexpr char kEnd[9] = "GTRSEND1";

class Out {
 public:
  void Bytes(const void* p, size_t n) { buf_.append(static_cast<const char*>(p), n); }
  template <typename T>
  void Pod(T v) {
    Bytes(&v, sizeof v);
  }
  void Blob(const std::vector<uint8_t>& b) {
    Pod<uint32_t>(static_cast<uint32_t>(b.size()));
    Bytes(b.data(), b.size());
  }
  void Str(const std::string& s) {
    Pod<uint32_t>(static_cast<uint32_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  std::string& buf() { return buf_; }

 private:
  std::string buf_;
};

// Reads from a byte range, every read checked against its end, and every
// count checked against the bytes left before anything is allocated for it
// (a damaged count must not ask for gigabytes).
class In {
 public:
  In(const char* p, size_t n, std::string where) : p_(p), end_(p + n), where_(std::move(where)) {}
  void Need(uint64_t count, uint64_t each) const {
    if (each != 0 && count > static_cast<uint64_t>(end_ - p_) / each)
      throw core::InputError(where_, "truncated: a record ends early");
  }
  void Bytes(void* out, size_t n) {
    Need(n, 1);
    if (n == 0) return;  // (memcpy may not be passed an empty vector's null data)
    std::memcpy(out, p_, n);
    p_ += n;
  }
  template <typename T>
  T Pod() {
    T v;
    Bytes(&v, sizeof v);
    return v;
  }
  std::vector<uint8_t> Blob() {
    const uint32_t n = Pod<uint32_t>();
    Need(n, 1);
    std::vector<uint8_t> b(n);
    Bytes(b.data(), n);
    return b;
  }
  std::string Str() {
    const uint32_t n = Pod<uint32_t>();
    Need(n, 1);
    std::string s(n, '\0');
    Bytes(s.data(), n);
    return s;
  }
  void Skip(size_t n) {
    if (static_cast<size_t>(end_ - p_) < n)
      throw core::InputError(where_, "truncated: a record ends early");
    p_ += n;
  }
  bool done() const { return p_ == end_; }

 private:
  const char* p_;
  const char* end_;
  std::string where_;
};

void EncodeFrame(Out& o, const DatasetFrame& f, uint32_t candidates) {
  o.Str(f.token);
  o.Str(f.scenario);
  for (double v : {f.time_s, f.vx, f.vy, f.ax, f.ay}) o.Pod(v);
  o.Pod<int32_t>(f.command);
  o.Pod<uint8_t>(f.synthetic ? 1 : 0);
  o.Pod<uint32_t>(static_cast<uint32_t>(f.future.size()));
  for (const core::Pose2& p : f.future)
    for (double v : {p.x, p.y, p.heading}) o.Pod(v);
  for (const DatasetFrameView& v : f.views) {
    if (v.labels.size() != static_cast<size_t>(candidates) * kNumLabels)
      throw core::ProgrammerError("frame " + f.token +
                                  ": labels for the wrong number of candidates");
    o.Pod(v.rotation_deg);
    o.Blob(v.front_png);
    o.Blob(v.back_png);
    o.Blob(v.bev_png);
    o.Bytes(v.labels.data(), v.labels.size() * sizeof(uint16_t));
  }
}

DatasetFrame DecodeFrame(In& in, uint32_t candidates, uint32_t views, int version) {
  DatasetFrame f;
  f.token = in.Str();
  f.scenario = in.Str();
  for (double* v : {&f.time_s, &f.vx, &f.vy, &f.ax, &f.ay}) *v = in.Pod<double>();
  f.command = in.Pod<int32_t>();
  if (version >= 2) {
    const uint8_t flags = in.Pod<uint8_t>();
    if (flags > 1) throw core::InputError(f.token, "unknown frame flags " + std::to_string(flags));
    f.synthetic = flags & 1;
  }
  const uint32_t poses = in.Pod<uint32_t>();
  in.Need(poses, 3 * sizeof(double));
  f.future.resize(poses);
  for (core::Pose2& p : f.future)
    for (double* v : {&p.x, &p.y, &p.heading}) *v = in.Pod<double>();
  // A view is at least its rotation, three blob lengths and its labels.
  const uint64_t label_bytes = static_cast<uint64_t>(candidates) * kNumLabels * sizeof(uint16_t);
  in.Need(views, sizeof(double) + 3 * sizeof(uint32_t) + label_bytes);
  f.views.resize(views);
  for (DatasetFrameView& v : f.views) {
    v.rotation_deg = in.Pod<double>();
    v.front_png = in.Blob();
    v.back_png = in.Blob();
    v.bev_png = in.Blob();
    in.Need(label_bytes, 1);
    v.labels.resize(static_cast<size_t>(candidates) * kNumLabels);
    in.Bytes(v.labels.data(), v.labels.size() * sizeof(uint16_t));
  }
  return f;
}

struct ShardHeader {
  int version = 2;
  uint32_t frames = 0, candidates = 0, views = 0;
};

ShardHeader ReadHeader(In& in, const std::string& path) {
  char magic[8];
  in.Bytes(magic, 8);
  ShardHeader h;
  if (std::memcmp(magic, kMagicV1, 8) == 0)
    h.version = 1;
  else
    core::Require(std::memcmp(magic, kMagic, 8) == 0, path, "not a gtrs-dataset shard (bad magic)");
  h.frames = in.Pod<uint32_t>();
  h.candidates = in.Pod<uint32_t>();
  h.views = in.Pod<uint32_t>();
  return h;
}

}  // namespace

uint16_t ToHalf(float value) { return Eigen::numext::bit_cast<uint16_t>(Eigen::half(value)); }
float FromHalf(uint16_t bits) {
  return static_cast<float>(Eigen::numext::bit_cast<Eigen::half>(bits));
}

float DatasetFrame::Label(size_t view, size_t candidate, int metric) const {
  return FromHalf(views.at(view).labels.at(candidate * kNumLabels + metric));
}
core::Image DatasetFrame::Front(size_t view) const {
  return core::DecodePng(views.at(view).front_png, token + ": front");
}
core::Image DatasetFrame::Back(size_t view) const {
  return core::DecodePng(views.at(view).back_png, token + ": back");
}
core::LabelImage DatasetFrame::Bev(size_t view) const {
  return core::DecodeLabelPng(views.at(view).bev_png, 0.0, token + ": bev");
}

void WriteDatasetShard(const std::string& path, const std::vector<DatasetFrame>& frames,
                       uint32_t candidates) {
  Out o;
  o.Bytes(kMagic, 8);
  const uint32_t views = frames.empty() ? 0 : static_cast<uint32_t>(frames[0].views.size());
  o.Pod<uint32_t>(static_cast<uint32_t>(frames.size()));
  o.Pod(candidates);
  o.Pod(views);
  for (const DatasetFrame& f : frames) {
    if (f.views.size() != views)
      throw core::ProgrammerError("frames of one shard need the same views");
    Out rec;
    EncodeFrame(rec, f, candidates);
    o.Pod<uint64_t>(rec.buf().size());
    o.Bytes(rec.buf().data(), rec.buf().size());
  }
  o.Bytes(kEnd, 8);
  core::WriteFileAtomic(path, o.buf());
}

std::vector<DatasetFrame> ReadDatasetShard(const std::string& path) {
  const std::string bytes = core::ReadFileBytes(path);
  In in(bytes.data(), bytes.size(), path);
  const ShardHeader h = ReadHeader(in, path);
  std::vector<DatasetFrame> frames;
  for (uint32_t i = 0; i < h.frames; ++i) {
    const uint64_t n = in.Pod<uint64_t>();
    in.Need(n, 1);
    std::string rec(n, '\0');
    in.Bytes(rec.data(), n);
    In r(rec.data(), rec.size(), path + ": frame " + std::to_string(i));
    frames.push_back(DecodeFrame(r, h.candidates, h.views, h.version));
    core::Require(r.done(), path, "frame " + std::to_string(i) + " has trailing bytes");
  }
  char end[8];
  in.Bytes(end, 8);
  core::Require(std::memcmp(end, kEnd, 8) == 0 && in.done(), path, "truncated or over-long shard");
  return frames;
}

void WriteDatasetManifest(const std::string& dir, const DatasetManifest& m) {
  nlohmann::ordered_json j;
  j["format"] = m.format;
  j["suite"] = {{"name", m.suite_name}, {"hash", m.suite_hash}};
  j["vocabulary"] = {{"file", m.vocab_file}, {"hash", m.vocab_hash}, {"candidates", m.candidates}};
  j["revision"] = m.revision;
  j["labels"] = kLabelNames;
  j["options"] = {{"frame_interval_s", m.frame_interval_s},
                  {"rotations_deg", m.rotations_deg},
                  {"view_size", {m.view_width, m.view_height}},
                  {"back_view", m.back_view},
                  {"metric", m.metric},
                  {"followups", m.followups}};
  nlohmann::ordered_json shards = nlohmann::ordered_json::array();
  for (const DatasetShardEntry& s : m.shards)
    shards.push_back({{"scenario", s.scenario},
                      {"file", s.file},
                      {"frames", s.frames},
                      {"bytes", s.bytes},
                      {"sha256", s.sha256}});
  j["shards"] = shards;
  if (m.shard_count > 1)
    j["shard"] = {
        {"index", m.shard_index}, {"count", m.shard_count}, {"scenarios", m.shard_scenarios}};
  core::WriteFileAtomic((fs::path(dir) / "dataset.json").string(), j.dump(1) + "\n");
}

DatasetManifest ReadDatasetManifest(const std::string& dir) {
  const std::string path = (fs::path(dir) / "dataset.json").string();
  const nlohmann::json j = core::ReadJsonFile(path, "dataset manifest");
  try {
    DatasetManifest m;
    m.format = j.at("format");
    core::Require(m.format == kDatasetFormat, path,
                  "format " + m.format + ", expected " + kDatasetFormat);
    m.suite_name = j.at("suite").at("name");
    m.suite_hash = j.at("suite").at("hash");
    m.vocab_file = j.at("vocabulary").at("file");
    m.vocab_hash = j.at("vocabulary").at("hash");
    m.candidates = j.at("vocabulary").at("candidates");
    m.revision = j.at("revision");
    const auto& o = j.at("options");
    m.frame_interval_s = o.at("frame_interval_s");
    m.rotations_deg = o.at("rotations_deg").get<std::vector<double>>();
    m.view_width = o.at("view_size").at(0);
    m.view_height = o.at("view_size").at(1);
    m.back_view = o.at("back_view");
    m.metric = o.value("metric", "navsim-v2-epdms");  // datasets from before metric versions
    m.followups = o.value("followups", 0);            // and from before follow-up frames
    for (const auto& s : j.at("shards"))
      m.shards.push_back(
          {s.at("scenario"), s.at("file"), s.at("frames"), s.at("bytes"), s.at("sha256")});
    if (j.contains("shard")) {
      const auto& sh = j.at("shard");
      m.shard_index = sh.at("index");
      m.shard_count = sh.at("count");
      m.shard_scenarios = sh.at("scenarios").get<std::vector<std::string>>();
      core::Require(m.shard_count > 1 && m.shard_index >= 0 && m.shard_index < m.shard_count, path,
                    "shard: index " + std::to_string(m.shard_index) + " of " +
                        std::to_string(m.shard_count) + " is no shard");
    }
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(path, std::string("missing or mistyped field: ") + e.what());
  }
}

DatasetReader DatasetReader::Open(const std::string& dir, const DatasetExpectation& expected) {
  const std::string& expected_vocab_hash = expected.vocab_hash;
  const bool verify = expected.verify;
  DatasetReader r;
  r.dir_ = dir;
  r.manifest_ = ReadDatasetManifest(dir);
  const std::string manifest_path = (fs::path(dir) / "dataset.json").string();
  if (!expected_vocab_hash.empty())
    core::Require(r.manifest_.vocab_hash == expected_vocab_hash, manifest_path,
                  "labelled with vocabulary " + r.manifest_.vocab_hash.substr(0, 12) + "... (" +
                      r.manifest_.vocab_file + "), not the given one " +
                      expected_vocab_hash.substr(0, 12) + "...");
  if (!expected.suite_hash.empty())
    core::Require(r.manifest_.suite_hash == expected.suite_hash, manifest_path,
                  "collected from suite " + r.manifest_.suite_name + " with hash " +
                      r.manifest_.suite_hash.substr(0, 12) + "..., not the given suite " +
                      expected.suite_hash.substr(0, 12) + "...");
  for (size_t s = 0; s < r.manifest_.shards.size(); ++s) {
    const DatasetShardEntry& e = r.manifest_.shards[s];
    const std::string path = (fs::path(dir) / e.file).string();
    std::error_code ec;
    const uintmax_t size = fs::file_size(path, ec);
    core::Require(!ec, path, "shard missing");
    core::Require(size == e.bytes, path,
                  "has " + std::to_string(size) + " bytes, the manifest says " +
                      std::to_string(e.bytes) + " (truncated or rewritten)");
    if (verify)
      core::Require(core::Sha256Hex(core::ReadFileBytes(path)) == e.sha256, path,
                    "SHA-256 differs from the manifest's");
    // The index needs the header and each record's length only: seek past the records.
    std::ifstream file(path, std::ios::binary);
    char head[8 + 3 * sizeof(uint32_t)];
    file.read(head, sizeof head);
    core::Require(static_cast<bool>(file), path, "truncated: no header");
    In hin(head, sizeof head, path);
    const ShardHeader h = ReadHeader(hin, path);
    core::Require(h.frames == e.frames && h.candidates == r.manifest_.candidates &&
                      h.views == r.manifest_.rotations_deg.size() + 1,
                  path, "header (frames, candidates, views) does not match the manifest");
    uint64_t offset = sizeof head;
    for (uint32_t i = 0; i < h.frames; ++i) {
      uint64_t n = 0;
      file.read(reinterpret_cast<char*>(&n), sizeof n);
      core::Require(static_cast<bool>(file) && offset + sizeof n + n <= size, path,
                    "truncated: a record ends early");
      r.index_.push_back({s, offset + sizeof n, n, h.version});
      offset += sizeof n + n;
      file.seekg(static_cast<std::streamoff>(offset));
    }
    char end[8];
    file.read(end, 8);
    core::Require(static_cast<bool>(file) && std::memcmp(end, kEnd, 8) == 0 && offset + 8 == size,
                  path, "truncated or over-long shard");
  }
  return r;
}

DatasetFrame DatasetReader::Get(size_t i) const {
  const Where& w = index_.at(i);
  const DatasetShardEntry& e = manifest_.shards[w.shard];
  const std::string path = (fs::path(dir_) / e.file).string();
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(w.offset));
  std::string rec(w.bytes, '\0');
  in.read(rec.data(), static_cast<std::streamsize>(w.bytes));
  core::Require(static_cast<bool>(in), path,
                "truncated: frame " + std::to_string(i) + " cannot be read");
  In r(rec.data(), rec.size(), path);
  return DecodeFrame(r, manifest_.candidates,
                     static_cast<uint32_t>(manifest_.rotations_deg.size() + 1), w.version);
}

}  // namespace gtrs::planner

#include "bench/score_command.h"

#include <CLI/CLI.hpp>
#include <charconv>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "bench/command_list.h"
#include "core/error.h"
#include "core/files.h"
#include "core/scene_io.h"

namespace gtrs::bench {

std::string FormatNumber(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

namespace {

// The scores as nlohmann's dump(1) prints them, written straight into one
// string: a DOM of 8192 candidates took more page faults to build than
// scoring them took. Numbers and strings go through nlohmann one at a time,
// so they print exactly as before; integral scores as integers (1, 0), as in
// NAVSIM's tables.
class JsonText {
 public:
  explicit JsonText(std::string* out) : out_(*out) {}

  void Indent(int depth) { out_.append(static_cast<size_t>(depth), ' '); }
  void Key(int depth, const std::string& key) {
    Indent(depth);
    String(key);
    out_ += ": ";
  }
  void String(const std::string& s) { out_ += nlohmann::ordered_json(s).dump(); }
  void Number(double v) {
    if (v == static_cast<double>(static_cast<int64_t>(v)) && std::abs(v) < 1e15)
      out_ += std::to_string(static_cast<int64_t>(v));
    else
      out_ += nlohmann::ordered_json(v).dump();
  }
  void Raw(const char* s) { out_ += s; }
  void Raw(const std::string& s) { out_ += s; }

 private:
  std::string& out_;
};

// One version's scores as an object whose braces sit at `depth`.
void AppendVersion(const metrics::SceneScores& s, metrics::MetricVersion version, int depth,
                   std::string* out) {
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(version);
  JsonText j(out);
  out->reserve(out->size() + 64 * (s.candidates.size() + 1) * (info.num_columns + 3));
  j.Raw("{\n");
  j.Key(depth + 1, "token");
  j.String(s.token);
  j.Raw(",\n");
  j.Key(depth + 1, "metric");
  j.String(info.name);
  j.Raw(",\n");
  j.Key(depth + 1, "human_filter");
  j.Raw(s.human_filter ? "true" : "false");
  j.Raw(",\n");
  j.Key(depth + 1, "candidates");
  if (s.candidates.empty()) {
    j.Raw("[]");
  } else {
    // Each candidate's keys, indented and quoted once.
    std::vector<std::string> keys;
    for (int k = -1; k < info.num_columns; ++k) {
      std::string key;
      JsonText(&key).Key(depth + 3, k < 0 ? "index" : info.columns[static_cast<size_t>(k)].key);
      keys.push_back(std::move(key));
    }
    j.Raw("[\n");
    for (size_t i = 0; i < s.candidates.size(); ++i) {
      j.Indent(depth + 2);
      j.Raw("{\n");
      j.Raw(keys[0]);
      j.Number(static_cast<double>(i));
      for (int k = 0; k < info.num_columns; ++k) {
        const metrics::VersionColumn& col = info.columns[static_cast<size_t>(k)];
        j.Raw(",\n");
        j.Raw(keys[static_cast<size_t>(k) + 1]);
        const std::optional<double> v = metrics::Get(s.candidates[i], col.slot);
        if (v)
          j.Number(*v);
        else
          j.Raw("null");
      }
      j.Raw("\n");
      j.Indent(depth + 2);
      j.Raw(i + 1 < s.candidates.size() ? "},\n" : "}\n");
    }
    j.Indent(depth + 1);
    j.Raw("]");
  }
  j.Raw("\n");
  j.Indent(depth);
  j.Raw("}");
}

}  // namespace

std::string ScoresToJson(const metrics::SceneScores& s, metrics::MetricVersion version) {
  std::string out;
  AppendVersion(s, version, 0, &out);
  out += '\n';
  return out;
}

std::string ScoresToJson(const std::vector<metrics::SceneScores>& scores,
                         const std::vector<metrics::MetricVersion>& versions) {
  core::Check(!scores.empty() && scores.size() == versions.size(),
              "ScoresToJson: one score list per version");
  if (scores.size() == 1) return ScoresToJson(scores.front(), versions.front());
  std::string out;
  JsonText j(&out);
  j.Raw("{\n");
  j.Key(1, "token");
  j.String(scores.front().token);
  j.Raw(",\n");
  j.Key(1, "versions");
  j.Raw("[\n");
  for (size_t k = 0; k < scores.size(); ++k) {
    j.Indent(2);
    AppendVersion(scores[k], versions[k], 2, &out);
    j.Raw(k + 1 < scores.size() ? ",\n" : "\n");
  }
  j.Indent(1);
  j.Raw("]\n}\n");
  return out;
}

std::string ScoresToCsv(const metrics::SceneScores& s, metrics::MetricVersion version) {
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(version);
  std::ostringstream os;
  os << "index";
  for (int k = 0; k < info.num_columns; ++k) os << ',' << info.columns[static_cast<size_t>(k)].key;
  os << '\n';
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    os << i;
    for (int k = 0; k < info.num_columns; ++k) {
      const std::optional<double> v =
          metrics::Get(s.candidates[i], info.columns[static_cast<size_t>(k)].slot);
      os << ',' << (v ? FormatNumber(*v) : "");
    }
    os << '\n';
  }
  return os.str();
}

void RunScore(const ScoreArgs& args, std::ostream& out) {
  if (args.format != "json" && args.format != "csv")
    throw core::InputError("--format",
                           "unknown format '" + args.format + "' (expected json or csv)");
  if (args.threads < 1)
    throw core::InputError("--threads", "must be at least 1, got " + std::to_string(args.threads));
  const std::vector<metrics::MetricVersion> versions =
      metrics::ParseMetricVersions(args.metric, "--metric");
  if (versions.size() > 1 && args.format == "csv")
    throw core::InputError("--format",
                           "csv holds one metric version's columns; give one --metric "
                           "or use json");
  if (!args.prev_path.empty())
    for (metrics::MetricVersion v : versions)
      if (!metrics::VersionInfo(v).extended_comfort)
        throw core::InputError("--prev", std::string(metrics::VersionInfo(v).name) +
                                             " has no extended comfort: a previous frame "
                                             "does not apply");

  const core::Scene scene = core::ReadScene(args.scene_path);
  metrics::ScoreOptions options;
  options.threads = args.threads;
  options.human_filter = args.human_filter && metrics::AnyHumanFilter(versions);
  metrics::RequireScorable(scene, options, args.scene_path);

  std::optional<core::Scene> prev;
  if (!args.prev_path.empty()) {
    prev = core::ReadScene(args.prev_path);
    if (prev->candidates.size() != scene.candidates.size())
      throw core::InputError(args.prev_path + ": candidates",
                             "has " + std::to_string(prev->candidates.size()) + " candidates but " +
                                 args.scene_path + " has " +
                                 std::to_string(scene.candidates.size()) +
                                 " (EC pairs candidate i with candidate i)");
  }

  const std::vector<metrics::SceneScores> scores =
      metrics::ScoreSceneVersions(scene, options, versions, prev ? &*prev : nullptr);
  const std::string text = args.format == "json" ? ScoresToJson(scores, versions)
                                                 : ScoresToCsv(scores.front(), versions.front());
  if (args.out_path.empty()) {
    out << text;
    return;
  }
  core::WriteFileAtomic(args.out_path, text);
}

void AddScoreCommand(CLI::App& app) {
  auto score = std::make_shared<ScoreArgs>();
  CLI::App* score_cmd = app.add_subcommand("score", Describe("score"));
  score_cmd->add_option("scene", score->scene_path, "Scene file (epdms-scene/1 JSON)")->required();
  score_cmd->add_option("--prev", score->prev_path,
                        "The scene 0.5 s earlier with the same candidates, for EC");
  score_cmd->add_option("--threads", score->threads, "Scoring threads")->capture_default_str();
  score_cmd->add_option("--format", score->format, "Output format: json or csv")
      ->capture_default_str();
  score_cmd->add_option("--out", score->out_path, "Output file (default: standard output)");
  score_cmd
      ->add_option("--metric", score->metric,
                   "Metric version(s), comma-separated: " + metrics::MetricVersionNames() +
                       " (docs/epdms.md)")
      ->capture_default_str();
  score_cmd->add_flag("!--no-human-filter", score->human_filter,
                      "Do not apply NAVSIM's human filter to original scenes");
  score_cmd->callback([score] { RunScore(*score, std::cout); });
}

}  // namespace gtrs::bench

#include "bench/score_command.h"

#include <CLI/CLI.hpp>
#include <charconv>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "core/error.h"
#include "core/scene_io.h"

namespace gtrs::bench {

std::string FormatNumber(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

namespace {

nlohmann::ordered_json Number(double v) {
  // Integral scores print as integers (1, 0), as in NAVSIM's tables.
  if (v == static_cast<double>(static_cast<int64_t>(v)) && std::abs(v) < 1e15)
    return static_cast<int64_t>(v);
  return v;
}

}  // namespace

std::string ScoresToJson(const metrics::SceneScores& s) {
  nlohmann::ordered_json j;
  j["token"] = s.token;
  j["human_filter"] = s.human_filter;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    const metrics::MetricScores& m = s.candidates[i];
    nlohmann::ordered_json c;
    c["index"] = i;
    for (const metrics::MetricInfo& info : metrics::kMetrics) {
      const std::optional<double> v = metrics::Get(m, info.metric);
      c[info.key] = v ? Number(*v) : nlohmann::ordered_json(nullptr);
    }
    list.push_back(std::move(c));
  }
  j["candidates"] = std::move(list);
  return j.dump(1) + "\n";
}

std::string ScoresToCsv(const metrics::SceneScores& s) {
  std::ostringstream os;
  os << "index";
  for (const metrics::MetricInfo& info : metrics::kMetrics) os << ',' << info.key;
  os << '\n';
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    os << i;
    for (const metrics::MetricInfo& info : metrics::kMetrics) {
      const std::optional<double> v = metrics::Get(s.candidates[i], info.metric);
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

  const core::Scene scene = core::ReadScene(args.scene_path);
  metrics::ScoreOptions options;
  options.threads = args.threads;
  options.human_filter = args.human_filter;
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

  const metrics::SceneScores scores = metrics::ScoreScene(scene, options, prev ? &*prev : nullptr);
  const std::string text = args.format == "json" ? ScoresToJson(scores) : ScoresToCsv(scores);
  if (args.out_path.empty()) {
    out << text;
    return;
  }
  std::ofstream file(args.out_path, std::ios::binary);
  if (!file) throw core::InputError(args.out_path, "cannot open file for writing");
  file << text;
  if (!file) throw core::InputError(args.out_path, "cannot write file");
}

void AddScoreCommand(CLI::App& app) {
  auto score = std::make_shared<ScoreArgs>();
  CLI::App* score_cmd =
      app.add_subcommand("score", "Score a scene's candidate trajectories with EPDMS");
  score_cmd->add_option("scene", score->scene_path, "Scene file (epdms-scene/1 JSON)")->required();
  score_cmd->add_option("--prev", score->prev_path,
                        "The scene 0.5 s earlier with the same candidates, for EC");
  score_cmd->add_option("--threads", score->threads, "Scoring threads")->capture_default_str();
  score_cmd->add_option("--format", score->format, "Output format: json or csv")
      ->capture_default_str();
  score_cmd->add_option("--out", score->out_path, "Output file (default: standard output)");
  score_cmd->add_flag("!--no-human-filter", score->human_filter,
                      "Do not apply NAVSIM's human filter to original scenes");
  score_cmd->callback([score] { RunScore(*score, std::cout); });
}

}  // namespace gtrs::bench

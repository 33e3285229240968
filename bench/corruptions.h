#pragma once

// A corruption benchmark (`gtrs-bench sweep --degrade-suite NAME`): named
// families of view degradations at graded severities, defined once in a
// versioned file (scenarios/corruptions/*.json, format gtrs-corruptions/1),
// and the summary that ImageNet-C (Hendrycks and Dietterich, 2019) and
// Bench2Drive-Robust report: per family the mean and worst score over its
// severities, the drop from the clean views, and against a reference
// planner's sweep the corruption error and the relative corruption error.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gtrs::bench {

struct CorruptionFamily {
  std::string name, description;
  std::vector<std::string> severities;  // canonical degradation specs, the file's seed included
};

struct CorruptionSet {
  std::string name;
  int version = 1;
  uint64_t seed = 0;
  std::string file;  // as resolved
  std::string hash;  // SHA-256 of the file's bytes
  std::vector<CorruptionFamily> families;
};

// NAME (letters, digits, - and _) is NAME.json in scenarios/corruptions,
// looked for beside the suite's folder (SUITE_DIR/../corruptions) and then
// under the working directory; anything else is a path.
std::string ResolveCorruptionFile(const std::string& name_or_path, const std::string& suite_file);

// Reads and checks the file; every problem is reported at once
// (core::InputError naming the file and the field).
CorruptionSet LoadCorruptions(const std::string& path);

// One planner's scores on a corruption sweep.
struct CorruptionScores {
  double clean = 0.0;
  std::vector<std::vector<double>> families;  // [family][severity], the set's order
};

struct FamilySummary {
  std::string family;
  double mean = 0.0, worst = 0.0;  // over the severities
  double drop = 0.0;               // clean - mean
  double relative_drop = 0.0;      // drop / clean (0 when clean is 0)
  // Against a reference (null without one, or where the reference's own
  // error sum is 0): CE = sum(1 - s) / sum(1 - s_ref), relative CE =
  // sum(clean - s) / sum(clean_ref - s_ref).
  std::optional<double> ce, relative_ce;
};

struct CorruptionSummary {
  double clean = 0.0;
  double mean = 0.0, worst = 0.0;  // over every family and severity
  std::vector<FamilySummary> families;
  std::optional<double> mce, relative_mce;  // means over the families that have one
};

// Throws core::ProgrammerError when the shapes of scores and reference
// differ from the set's.
CorruptionSummary SummarizeCorruptions(const CorruptionSet& set, const CorruptionScores& scores,
                                       const CorruptionScores* reference);

}  // namespace gtrs::bench

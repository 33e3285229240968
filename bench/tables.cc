#include "bench/tables.h"

#include <iomanip>
#include <sstream>

namespace gtrs::bench {

namespace {
constexpr int kNameWidth = 12, kColumnWidth = 7;
}

std::string TableHeader(const std::string& name) {
  std::ostringstream os;
  os << std::left << std::setw(kNameWidth) << name;
  for (const metrics::MetricInfo& m : metrics::kMetrics)
    os << std::right << std::setw(kColumnWidth) << m.header;
  os << "\n";
  return os.str();
}

std::string TableLine(const std::string& name, const metrics::MetricRow& row, bool with_score) {
  std::ostringstream os;
  os << std::left << std::setw(kNameWidth) << name << std::fixed << std::setprecision(3);
  for (const metrics::MetricInfo& m : metrics::kMetrics)
    if (with_score || m.role != metrics::MetricRole::kScore)
      os << std::right << std::setw(kColumnWidth) << row[m.metric];
  os << "\n";
  return os.str();
}

std::string TableScoreLine(const std::string& name, double score) {
  std::ostringstream os;
  os << std::left << std::setw(kNameWidth) << name
     << std::string((metrics::kNumMetrics - 1) * kColumnWidth, ' ') << std::right
     << std::setw(kColumnWidth) << std::fixed << std::setprecision(3) << score << "\n";
  return os.str();
}

}  // namespace gtrs::bench

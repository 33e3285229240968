#include "bench/tables.h"

#include <iomanip>
#include <sstream>

namespace gtrs::bench {

namespace {
constexpr int kNameWidth = 12, kColumnWidth = 7;
}

std::string TableHeader(const std::string& name, metrics::MetricVersion version) {
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(version);
  std::ostringstream os;
  os << std::left << std::setw(kNameWidth) << name;
  for (int k = 0; k < info.num_columns; ++k)
    os << std::right << std::setw(kColumnWidth) << info.columns[static_cast<size_t>(k)].header;
  os << "\n";
  return os.str();
}

std::string TableLine(const std::string& name, const metrics::MetricRow& row, bool with_score,
                      metrics::MetricVersion version) {
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(version);
  std::ostringstream os;
  os << std::left << std::setw(kNameWidth) << name << std::fixed << std::setprecision(3);
  for (int k = 0; k < info.num_columns; ++k) {
    const metrics::VersionColumn& c = info.columns[static_cast<size_t>(k)];
    if (with_score || c.role != metrics::MetricRole::kScore)
      os << std::right << std::setw(kColumnWidth) << row[c.slot];
  }
  os << "\n";
  return os.str();
}

std::string TableScoreLine(const std::string& name, double score, metrics::MetricVersion version) {
  const int columns = metrics::VersionInfo(version).num_columns;
  std::ostringstream os;
  os << std::left << std::setw(kNameWidth) << name
     << std::string(static_cast<size_t>(columns - 1) * kColumnWidth, ' ') << std::right
     << std::setw(kColumnWidth) << std::fixed << std::setprecision(3) << score << "\n";
  return os.str();
}

}  // namespace gtrs::bench

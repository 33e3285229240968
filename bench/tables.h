#pragma once

// The printed result tables (run's two-stage and closed-loop tables), one
// column per row of metrics::kMetrics, in the shape of the GTRS paper's
// Table 2. Used by every command that prints scores.

#include <string>

#include "metrics/metric_version.h"
#include "metrics/two_stage.h"

namespace gtrs::bench {

// Columns are the metric version's (the default: every row of kMetrics).
// "<name>  NC  DAC ... EPDMS\n", the name left in 12 columns.
std::string TableHeader(const std::string& name,
                        metrics::MetricVersion version = metrics::MetricVersion::kEpdms);
// One row of values (3 decimals, 7 columns each); without the score column
// unless `with_score`.
std::string TableLine(const std::string& name, const metrics::MetricRow& row, bool with_score,
                      metrics::MetricVersion version = metrics::MetricVersion::kEpdms);
// A row with only the score, under the score column.
std::string TableScoreLine(const std::string& name, double score,
                           metrics::MetricVersion version = metrics::MetricVersion::kEpdms);

}  // namespace gtrs::bench

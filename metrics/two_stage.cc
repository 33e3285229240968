#include "metrics/two_stage.h"

#include <cmath>

#include "core/error.h"
#include "metrics/metric_version.h"

namespace gtrs::metrics {

std::vector<double> EndpointWeights(core::Vec2 e, const std::vector<core::Vec2>& starts,
                                    double sigma_sq) {
  std::vector<double> w(starts.size());
  double sum = 0.0;
  for (size_t i = 0; i < starts.size(); ++i) {
    const double dx = e.x - starts[i].x, dy = e.y - starts[i].y;
    w[i] = std::exp(-(dx * dx + dy * dy) / (2.0 * sigma_sq));
    sum += w[i];
  }
  if (std::isnan(sum) || std::abs(sum) <= 1e-8) {
    for (double& x : w) x = 1.0 / static_cast<double>(w.size());
  } else {
    for (double& x : w) x /= sum;
  }
  return w;
}

MetricRow ToRow(const MetricScores& s) {
  MetricRow r;
  for (const MetricInfo& m : kMetrics) r[m.metric] = Get(s, m.metric).value_or(NAN);
  return r;
}

namespace {

MetricRow CheckedRow(const MetricScores& s, const std::string& where) {
  if (!s.ec) throw core::InputError(where, "no EC: every two-stage scene needs its paired frame");
  return ToRow(s);
}

MetricRow WeightedAverage(const std::vector<StageTwoScene>& scenes, const std::vector<double>& w) {
  MetricRow out;
  double total = 0.0;
  for (size_t i = 0; i < scenes.size(); ++i) {
    const MetricRow r = CheckedRow(scenes[i].scores, scenes[i].token);
    for (int k = 0; k < MetricRow::kSize; ++k) out[k] += w[i] * r[k];
    total += w[i];
  }
  for (int k = 0; k < MetricRow::kSize; ++k) out[k] /= total;
  return out;
}

std::vector<core::Vec2> Starts(const std::vector<StageTwoScene>& scenes) {
  std::vector<core::Vec2> s;
  for (const StageTwoScene& x : scenes) s.push_back(x.start_position);
  return s;
}

}  // namespace

MetricRow AggregateStageOne(const std::vector<TwoStageGroup>& groups, MetricVersion version) {
  if (groups.empty()) throw core::InputError("one-stage", "no groups to aggregate");
  const bool with_ec = VersionInfo(version).extended_comfort;
  const auto row = [&](MetricScores s, const std::string& where) {
    if (!with_ec) s.ec = 0.0;  // not the version's column
    return CheckedRow(s, where);
  };
  MetricRow sum;
  for (const TwoStageGroup& g : groups) {
    const MetricRow a = row(g.now, g.token);
    const MetricRow b = row(g.previous, g.token + " (previous frame)");
    for (int k = 0; k < MetricRow::kSize; ++k) sum[k] += a[k] + b[k];
  }
  for (int k = 0; k < MetricRow::kSize; ++k) sum[k] /= 2.0 * static_cast<double>(groups.size());
  return sum;
}

TwoStageResult AggregateTwoStage(const std::vector<TwoStageGroup>& groups, double sigma_sq) {
  if (groups.empty()) throw core::InputError("two-stage", "no groups to aggregate");
  TwoStageResult out;
  MetricRow sum_one, sum_two, sum_all;
  for (const TwoStageGroup& g : groups) {
    if (g.followups_now.empty())
      throw core::InputError(g.token, "group has no stage-2 follow-up scenes");
    if (g.followups_now.size() != g.followups_previous.size())
      throw core::InputError(
          g.token, "group has " + std::to_string(g.followups_now.size()) + " follow-ups but " +
                       std::to_string(g.followups_previous.size()) + " predecessors");
    GroupResult r;
    r.token = g.token;
    const auto weights = [&](const std::vector<double>& recorded, core::Vec2 endpoint,
                             const std::vector<StageTwoScene>& followups, const char* which) {
      if (recorded.empty()) return EndpointWeights(endpoint, Starts(followups), sigma_sq);
      if (recorded.size() != followups.size())
        throw core::InputError(g.token, std::to_string(recorded.size()) + " recorded weights for " +
                                            std::to_string(followups.size()) + " follow-ups " +
                                            which);
      return recorded;
    };
    r.weights_now = weights(g.recorded_weights_now, g.now_endpoint, g.followups_now, "of now");
    r.weights_previous = weights(g.recorded_weights_previous, g.previous_endpoint,
                                 g.followups_previous, "of the previous frame");
    r.stage_two_now = WeightedAverage(g.followups_now, r.weights_now);
    r.stage_two_previous = WeightedAverage(g.followups_previous, r.weights_previous);
    const MetricRow a = CheckedRow(g.now, g.token);
    const MetricRow b = CheckedRow(g.previous, g.token + " (previous frame)");
    for (int k = 0; k < MetricRow::kSize; ++k) {
      r.combined[k] = 0.5 * (a[k] * r.stage_two_now[k] + b[k] * r.stage_two_previous[k]);
      sum_one[k] += a[k] + b[k];
      sum_two[k] += r.stage_two_now[k] + r.stage_two_previous[k];
      sum_all[k] += r.combined[k];
    }
    out.groups.push_back(std::move(r));
  }
  const double n = static_cast<double>(groups.size());
  for (int k = 0; k < MetricRow::kSize; ++k) {
    out.stage_one[k] = sum_one[k] / (2.0 * n);
    out.stage_two[k] = sum_two[k] / (2.0 * n);
    out.combined[k] = sum_all[k] / n;
  }
  return out;
}

}  // namespace gtrs::metrics

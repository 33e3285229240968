#include "bench/results/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/base64.h"

namespace gtrs::bench::results {

namespace {

std::string Esc(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Num(double v, int digits = 4, bool sign = false) {
  char buf[64];
  std::snprintf(buf, sizeof buf, sign ? "%+.*f" : "%.*f", digits, v == 0.0 ? 0.0 : v);
  return buf;
}

// A table cell whose number is field `key` of the JSON output.
std::string Cell(const std::string& key, double v, bool sign = false) {
  return "<td data-key=\"" + Esc(key) + "\">" + Num(v, 4, sign) + "</td>";
}

const char* kStyle =
    "body{font-family:sans-serif;margin:2em;max-width:70em;color:#222}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:.25em .6em;"
    "text-align:right}th{background:#f3f3f3}td.l,th.l{text-align:left}"
    ".better{color:#1a7f37}.worse{color:#b42318}.verdict{font-size:1.2em;font-weight:bold}"
    "svg{background:#fafafa;border:1px solid #ddd}";

std::string Page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + Esc(title) +
         "</title><style>" + kStyle + "</style></head>\n<body>\n<h1>" + Esc(title) + "</h1>\n" +
         body + "</body></html>\n";
}

struct Bar {
  std::string label;
  double value, low, high;
};

// Horizontal bars from 0 (or from `origin`) with CI whiskers, one per row.
std::string BarChart(const std::vector<Bar>& bars, const std::string& what) {
  if (bars.empty()) return "";
  double lo = 0.0, hi = 0.0;
  for (const Bar& b : bars)
    lo = std::min({lo, b.low, b.value}), hi = std::max({hi, b.high, b.value});
  if (hi - lo < 1e-9) hi = lo + 1.0;
  const double pad = 0.05 * (hi - lo);
  lo -= pad, hi += pad;
  const int left = 170, width = 460, row = 22, h = row * static_cast<int>(bars.size()) + 30;
  const auto x = [&](double v) { return left + (v - lo) / (hi - lo) * width; };
  std::ostringstream os;
  os << "<svg width=\"" << left + width + 20 << "\" height=\"" << h
     << "\" role=\"img\" aria-label=\"" << Esc(what) << "\">";
  os << "<line x1=\"" << x(0) << "\" y1=\"5\" x2=\"" << x(0) << "\" y2=\"" << h - 20
     << "\" stroke=\"#888\"/>";
  for (size_t i = 0; i < bars.size(); ++i) {
    const Bar& b = bars[i];
    const int y = 8 + row * static_cast<int>(i);
    const double x0 = std::min(x(0), x(b.value)), x1 = std::max(x(0), x(b.value));
    os << "<text x=\"" << left - 6 << "\" y=\"" << y + 13
       << "\" text-anchor=\"end\" font-size=\"12\">" << Esc(b.label) << "</text>";
    os << "<rect x=\"" << x0 << "\" y=\"" << y + 2 << "\" width=\"" << std::max(1.0, x1 - x0)
       << "\" height=\"" << row - 8 << "\" fill=\"" << (b.value < 0 ? "#e8a09a" : "#9fd3ad")
       << "\"/>";
    os << "<line x1=\"" << x(b.low) << "\" y1=\"" << y + row / 2 - 1 << "\" x2=\"" << x(b.high)
       << "\" y2=\"" << y + row / 2 - 1 << "\" stroke=\"#333\" stroke-width=\"1.5\"/>";
    for (double v : {b.low, b.high})
      os << "<line x1=\"" << x(v) << "\" y1=\"" << y + 4 << "\" x2=\"" << x(v) << "\" y2=\""
         << y + row - 6 << "\" stroke=\"#333\"/>";
  }
  os << "<text x=\"" << x(lo + pad) << "\" y=\"" << h - 5 << "\" font-size=\"11\">"
     << Num(lo + pad, 3) << "</text><text x=\"" << x(hi - pad) << "\" y=\"" << h - 5
     << "\" font-size=\"11\" text-anchor=\"end\">" << Num(hi - pad, 3) << "</text></svg>\n";
  return os.str();
}

// A histogram of `values` in `bins` equal bins.
std::string Histogram(const std::vector<double>& values, const std::string& what, int bins = 20) {
  if (values.empty()) return "";
  const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
  double lo = *mn, hi = *mx;
  if (hi - lo < 1e-9) lo -= 0.5, hi += 0.5;
  std::vector<int> count(static_cast<size_t>(bins), 0);
  for (double v : values)
    ++count[static_cast<size_t>(std::min(bins - 1, static_cast<int>((v - lo) / (hi - lo) * bins)))];
  const int top = *std::max_element(count.begin(), count.end());
  const int w = 600, h = 180, base = h - 25, bw = w / bins;
  std::ostringstream os;
  os << "<svg width=\"" << w + 20 << "\" height=\"" << h << "\" role=\"img\" aria-label=\""
     << Esc(what) << "\">";
  for (int i = 0; i < bins; ++i) {
    const double bh = top ? (base - 10.0) * count[static_cast<size_t>(i)] / top : 0.0;
    os << "<rect x=\"" << 10 + i * bw << "\" y=\"" << base - bh << "\" width=\"" << bw - 2
       << "\" height=\"" << bh << "\" fill=\"#7aa6d6\" data-count=\""
       << count[static_cast<size_t>(i)] << "\"/>";
  }
  os << "<line x1=\"10\" y1=\"" << base << "\" x2=\"" << 10 + w << "\" y2=\"" << base
     << "\" stroke=\"#888\"/>";
  os << "<text x=\"10\" y=\"" << h - 6 << "\" font-size=\"11\">" << Num(lo, 3) << "</text>";
  os << "<text x=\"" << 10 + w << "\" y=\"" << h - 6 << "\" font-size=\"11\" text-anchor=\"end\">"
     << Num(hi, 3) << "</text>";
  if (lo < 0 && hi > 0) {
    const double x0 = 10 + (0 - lo) / (hi - lo) * w;
    os << "<line x1=\"" << x0 << "\" y1=\"5\" x2=\"" << x0 << "\" y2=\"" << base
       << "\" stroke=\"#b42318\" "
       << "stroke-dasharray=\"4 3\"/>";
  }
  os << "</svg>\n";
  return os.str();
}

std::string Ci(const std::string& key, const PairedDelta& d) {
  return "<td data-key=\"" + key + ".ci_low\">" + Num(d.ci_low, 4, true) + "</td><td data-key=\"" +
         key + ".ci_high\">" + Num(d.ci_high, 4, true) + "</td>";
}

}  // namespace

std::string ComparisonHtml(const Comparison& c, const std::vector<ScenePicture>& pictures) {
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(c.version);
  const std::string score = info.columns[static_cast<size_t>(info.num_columns - 1)].header;
  std::ostringstream b;
  const std::string cls = c.verdict == "better" ? "better" : c.verdict == "worse" ? "worse" : "";
  b << "<p class=\"verdict " << cls << "\" data-key=\"verdict\">" << Esc(c.verdict) << "</p>\n";
  b << "<p>BASE <b>" << Esc(c.base_name) << "</b> (" << Esc(c.base_planner) << ") against NEW <b>"
    << Esc(c.new_name) << "</b> (" << Esc(c.new_planner) << "); " << info.name << ", "
    << Esc(c.mode) << ", "
    << "<span data-key=\"scenarios\">" << c.scenarios << "</span> scenarios and <span "
    << "data-key=\"paired_scenes\">" << c.paired_scenes << "</span> scenes paired; "
    << c.resample.resamples << " scenario resamples, seed " << c.resample.seed << ", "
    << c.resample.level * 100 << " % intervals.</p>\n";
  for (const std::string& d : c.option_differences)
    b << "<p>option differs: " << Esc(d) << "</p>\n";
  for (const std::string& e : c.excluded) b << "<p>excluded: " << Esc(e) << "</p>\n";
  b << "<table><tr><th class=\"l\"></th><th>BASE</th><th>NEW</th><th>delta</th><th>CI low</th>"
    << "<th>CI high</th><th>p</th></tr>\n<tr><td class=\"l\">" << Esc(score) << "</td>"
    << Cell("score.base", c.score.base) << Cell("score.new", c.score.next)
    << Cell("score.delta", c.score.delta, true) << Ci("score", c.score)
    << Cell("score.p_value", c.score.p_value) << "</tr></table>\n";

  b << "<h2>Sub-metric deltas</h2>\n<table><tr><th class=\"l\">sub-metric</th>";
  std::vector<Section> sections;
  for (const MetricDelta& m : c.metrics)
    if (std::find(sections.begin(), sections.end(), m.section) == sections.end())
      sections.push_back(m.section);
  for (Section s : sections) b << "<th colspan=\"3\">" << SectionTitle(s, c.mode) << "</th>";
  b << "</tr>\n";
  for (int k = 0; k < info.num_columns; ++k) {
    const metrics::VersionColumn& col = info.columns[static_cast<size_t>(k)];
    b << "<tr><td class=\"l\">" << col.header << "</td>";
    for (Section s : sections)
      for (const MetricDelta& m : c.metrics)
        if (m.section == s && m.key == col.key) {
          const std::string key = std::string("metrics.") + SectionKey(s) + "." + col.key;
          b << Cell(key + ".delta", m.delta.delta, true) << Ci(key, m.delta);
        }
    b << "</tr>\n";
  }
  b << "</table>\n";

  if (!c.tags.empty()) {
    b << "<h2>Per tag</h2>\n";
    std::vector<Bar> bars;
    b << "<table><tr><th "
         "class=\"l\">tag</th><th>scenarios</th><th>BASE</th><th>NEW</th><th>delta</th>"
      << "<th>CI low</th><th>CI high</th></tr>\n";
    for (const TagDelta& t : c.tags) {
      const std::string key = "tags." + t.tag;
      b << "<tr><td class=\"l\">" << Esc(t.tag) << "</td><td>" << t.scenarios << "</td>"
        << Cell(key + ".base", t.delta.base) << Cell(key + ".new", t.delta.next)
        << Cell(key + ".delta", t.delta.delta, true) << Ci(key, t.delta) << "</tr>\n";
      bars.push_back({t.tag + " (" + std::to_string(t.scenarios) + ")", t.delta.delta,
                      t.delta.ci_low, t.delta.ci_high});
    }
    b << "</table>\n" << BarChart(bars, score + " delta per tag with CI whiskers");
  }

  b << "<h2>Per-scenario deltas</h2>\n";
  std::vector<double> deltas;
  for (const ScenarioDelta& d : c.per_scenario) deltas.push_back(d.delta);
  b << Histogram(deltas, "histogram of the per-scenario " + score + " deltas");
  const auto list = [&](const char* title, const char* key, const std::vector<ScenarioDelta>& v) {
    b << "<h3>" << title << "</h3>\n";
    if (v.empty()) {
      b << "<p>(none)</p>\n";
      return;
    }
    b << "<table><tr><th class=\"l\">scenario</th><th>BASE</th><th>NEW</th><th>delta</th></tr>\n";
    for (size_t i = 0; i < v.size(); ++i) {
      const std::string k = std::string(key) + "." + std::to_string(i);
      b << "<tr><td class=\"l\">" << Esc(v[i].scenario) << "</td>" << Cell(k + ".base", v[i].base)
        << Cell(k + ".new", v[i].next) << Cell(k + ".delta", v[i].delta, true) << "</tr>\n";
    }
    b << "</table>\n";
  };
  list("Top regressions", "regressions", c.regressions);
  list("Top improvements", "improvements", c.improvements);

  b << "<h2>Flips of multiplicative sub-metrics</h2>\n<p><span data-key=\"flips.count\">"
    << c.flips.size() << "</span> scenes, by their weight in the score.</p>\n";
  if (!c.flips.empty()) {
    b << "<table><tr><th class=\"l\">scene</th><th>stage</th><th>weight</th><th "
         "class=\"l\">flipped</th>";
    for (int k = 0; k < info.num_columns; ++k)
      b << "<th>" << info.columns[static_cast<size_t>(k)].header << " BASE / NEW</th>";
    b << "</tr>\n";
    for (size_t i = 0; i < std::min<size_t>(c.flips.size(), 50); ++i) {
      const SceneFlip& f = c.flips[i];
      std::string flipped;
      for (const std::string& m : f.metrics) flipped += (flipped.empty() ? "" : ", ") + m;
      b << "<tr><td class=\"l\">" << Esc(f.token) << "</td><td>" << f.stage << "</td><td>"
        << Num(f.weight, 3) << "</td><td class=\"l " << (f.regression ? "worse" : "better") << "\">"
        << (f.regression ? "fails " : "passes ") << Esc(flipped) << "</td>";
      for (int k = 0; k < info.num_columns; ++k) {
        const metrics::Metric slot = info.columns[static_cast<size_t>(k)].slot;
        const auto x = metrics::Get(f.base, slot), y = metrics::Get(f.next, slot);
        b << "<td>" << (x ? Num(*x, 3) : "-") << " / " << (y ? Num(*y, 3) : "-") << "</td>";
      }
      b << "</tr>\n";
    }
    b << "</table>\n";
  }
  if (!pictures.empty()) {
    b << "<h2>Flipped scenes</h2>\n<p>Each scene's front view (and back view) and its BEV: the "
         "route "
      << "centerline in white, BASE's plan in magenta, NEW's in orange.</p>\n";
    for (const ScenePicture& p : pictures)
      b << "<figure><img alt=\"" << Esc(p.token) << " views\" src=\"data:image/png;base64,"
        << core::Base64(p.views_png) << "\"> <img alt=\"" << Esc(p.token)
        << " BEV\" src=\"data:image/png;base64," << core::Base64(p.bev_png) << "\"><figcaption>"
        << Esc(p.token) << "</figcaption></figure>\n";
  }
  return Page("gtrs-bench compare: " + c.new_name + " vs " + c.base_name, b.str());
}

std::string RunHtml(const RunFolder& run, const RunReport& r) {
  const RunScores& s = r.scores;
  const metrics::MetricVersionInfo& info = metrics::VersionInfo(s.version);
  const std::string score = info.columns[static_cast<size_t>(info.num_columns - 1)].header;
  const int fs = static_cast<int>(s.final_section);
  const int final_col = metrics::Index(metrics::Metric::kEpdms);
  std::vector<int> all;
  std::vector<double> sum, count;
  for (size_t i = 0; i < s.scenarios.size(); ++i) {
    all.push_back(static_cast<int>(i));
    sum.push_back(s.scenarios[i].sum[fs][final_col]);
    count.push_back(s.scenarios[i].count[fs]);
  }
  const PairedResampler resampler(static_cast<int>(s.scenarios.size()), r.resample);
  const PairedDelta ci = ScoreInterval(resampler, sum, count);
  std::ostringstream b;
  b << "<p>Planner <b>" << Esc(r.planner) << "</b> on suite <b>" << Esc(r.suite) << "</b>; "
    << info.name << ", " << Esc(s.mode) << ", " << s.scenarios.size() << " scenarios, "
    << run.scenes.size() << " scene rows; revision "
    << Esc(run.manifest.value("harness_revision", "unknown")) << ".</p>\n";
  b << "<table><tr><th class=\"l\"></th><th>score</th><th>CI low</th><th>CI high</th></tr><tr><td "
       "class=\"l\">"
    << Esc(score) << "</td><td data-key=\"score\">" << Num(s.score)
    << "</td><td data-key=\"score.ci_low\">" << Num(ci.ci_low)
    << "</td><td data-key=\"score.ci_high\">" << Num(ci.ci_high) << "</td></tr></table>\n";
  b << "<p>Interval: " << r.resample.level * 100 << " % scenario bootstrap, "
    << r.resample.resamples << " resamples, seed " << r.resample.seed << ".</p>\n";

  b << "<h2>Sub-metrics</h2>\n<table><tr><th class=\"l\"></th>";
  for (int k = 0; k < info.num_columns; ++k)
    b << "<th>" << info.columns[static_cast<size_t>(k)].header << "</th>";
  b << "</tr>\n";
  const std::vector<Section> sections =
      s.two_stage ? std::vector<Section>{Section::kStageOne, Section::kStageTwo, Section::kCombined}
                  : std::vector<Section>{Section::kStageOne};
  for (Section sec : sections) {
    b << "<tr><td class=\"l\">" << SectionTitle(sec, s.mode) << "</td>";
    for (int k = 0; k < info.num_columns; ++k) {
      const metrics::VersionColumn& col = info.columns[static_cast<size_t>(k)];
      b << Cell(std::string(SectionKey(sec)) + "." + col.key,
                s.aggregate[static_cast<size_t>(sec)][col.slot]);
    }
    b << "</tr>\n";
  }
  b << "</table>\n";

  std::map<std::string, std::vector<int>> tagged;
  for (size_t i = 0; i < s.scenarios.size(); ++i)
    for (const std::string& t : s.scenarios[i].tags) tagged[t].push_back(static_cast<int>(i));
  if (!tagged.empty()) {
    b << "<h2>Per tag</h2>\n<table><tr><th class=\"l\">tag</th><th>scenarios</th><th>" << Esc(score)
      << "</th><th>CI low</th><th>CI high</th></tr>\n";
    std::vector<Bar> bars;
    for (const auto& [tag, idx] : tagged) {
      std::vector<double> ts, tc;
      for (int i : idx)
        ts.push_back(sum[static_cast<size_t>(i)]), tc.push_back(count[static_cast<size_t>(i)]);
      const PairedDelta d =
          ScoreInterval(PairedResampler(static_cast<int>(idx.size()), r.resample), ts, tc);
      const std::string key = "tags." + tag;
      b << "<tr><td class=\"l\">" << Esc(tag) << "</td><td>" << idx.size() << "</td>"
        << Cell(key, d.next) << Cell(key + ".ci_low", d.ci_low) << Cell(key + ".ci_high", d.ci_high)
        << "</tr>\n";
      bars.push_back({tag + " (" + std::to_string(idx.size()) + ")", d.next, d.ci_low, d.ci_high});
    }
    b << "</table>\n" << BarChart(bars, score + " per tag with CI whiskers");
  }

  b << "<h2>Per scenario</h2>\n";
  std::vector<std::pair<double, std::string>> per;
  std::vector<double> values;
  for (size_t i = 0; i < s.scenarios.size(); ++i) {
    per.push_back({sum[i] / count[i], s.scenarios[i].scenario});
    values.push_back(sum[i] / count[i]);
  }
  b << Histogram(values, "histogram of the per-scenario " + score);
  std::stable_sort(per.begin(), per.end());
  b << "<h3>Weakest scenarios</h3>\n<table><tr><th class=\"l\">scenario</th><th>" << Esc(score)
    << "</th></tr>\n";
  for (size_t i = 0; i < std::min<size_t>(per.size(), 10); ++i)
    b << "<tr><td class=\"l\">" << Esc(per[i].second) << "</td>"
      << Cell("weakest." + std::to_string(i), per[i].first) << "</tr>\n";
  b << "</table>\n";
  return Page("gtrs-bench report: " + r.planner + " on " + r.suite + " (" + r.name + ")", b.str());
}

std::string SweepHtml(const nlohmann::json& sweep,
                      const std::vector<std::pair<std::string, std::string>>& charts) {
  std::ostringstream b;
  const std::string axis = sweep.value("axis", "");
  b << "<p>Suite <b>" << Esc(sweep["suite"].value("name", "")) << "</b>, mode "
    << Esc(sweep.value("mode", "")) << ", the clean setting <b>" << Esc(sweep.value("clean", ""))
    << "</b>; deltas against it with " << sweep.value("resamples", 0)
    << "-draw paired scenario-bootstrap intervals (seed " << sweep.value("seed", 0) << ").</p>\n";
  b << "<table><tr><th class=\"l\">setting</th><th class=\"l\">planner</th><th>score</th>"
       "<th>delta</th><th>CI low</th><th>CI high</th><th>flip rate</th><th>mean shift, m</th>"
       "</tr>\n";
  const nlohmann::json& rows = sweep["results"];
  for (size_t i = 0; i < rows.size(); ++i) {
    const nlohmann::json& r = rows[i];
    const std::string k = "results." + std::to_string(i) + ".";
    const double delta = r.value("delta", 0.0);
    const bool sure = r.value("ci_low", 0.0) > 0.0 || r.value("ci_high", 0.0) < 0.0;
    b << "<tr><td class=\"l\">" << Esc(r.value("setting", "")) << "</td><td class=\"l\">"
      << Esc(r.value("planner", "")) << "</td>" << Cell(k + "score", r.value("score", 0.0))
      << "<td data-key=\"" << k << "delta\""
      << (sure ? (delta < 0 ? " class=\"worse\"" : " class=\"better\"") : "") << ">"
      << Num(delta, 4, true) << "</td>" << Cell(k + "ci_low", r.value("ci_low", 0.0), true)
      << Cell(k + "ci_high", r.value("ci_high", 0.0), true);
    const nlohmann::json& d = r["decisions"];
    if (d.is_object())
      b << Cell(k + "decisions.flip_rate", d.value("flip_rate", 0.0))
        << Cell(k + "decisions.mean_displacement_m", d.value("mean_displacement_m", 0.0));
    else
      b << "<td></td><td></td>";
    b << "</tr>\n";
  }
  b << "</table>\n";
  if (sweep.contains("corruptions")) {
    const nlohmann::json& c = sweep["corruptions"];
    b << "<h2>Corruptions: " << Esc(c.value("name", "")) << " v" << c.value("version", 0)
      << "</h2>\n";
    const nlohmann::json& planners = c["planners"];
    for (size_t p = 0; p < planners.size(); ++p) {
      const nlohmann::json& s = planners[p]["summary"];
      b << "<h3>" << Esc(planners[p].value("planner", "")) << " (clean " << Num(s["clean"])
        << ")</h3>\n<table><tr><th class=\"l\">family</th><th>mean</th><th>worst</th>"
           "<th>drop</th><th>relative drop</th><th>CE</th><th>relative CE</th></tr>\n";
      const auto opt = [](const nlohmann::json& v) {
        return v.is_number() ? Num(v.get<double>(), 3) : std::string("-");
      };
      for (const nlohmann::json& f : s["families"]) {
        const std::string k =
            "corruptions." + std::to_string(p) + "." + f.value("family", "") + ".";
        b << "<tr><td class=\"l\">" << Esc(f.value("family", "")) << "</td>"
          << Cell(k + "mean", f["mean"]) << Cell(k + "worst", f["worst"])
          << Cell(k + "drop", f["drop"]) << Cell(k + "relative_drop", f["relative_drop"]) << "<td>"
          << opt(f["ce"]) << "</td><td>" << opt(f["relative_ce"]) << "</td></tr>\n";
      }
      b << "<tr><td class=\"l\"><b>all</b></td>"
        << Cell("corruptions." + std::to_string(p) + ".mean", s["mean"])
        << Cell("corruptions." + std::to_string(p) + ".worst", s["worst"]) << "<td></td><td></td>"
        << "<td>" << opt(s["mce"]) << "</td><td>" << opt(s["relative_mce"])
        << "</td></tr>\n</table>\n";
    }
  }
  for (const auto& [title, svg] : charts) b << "<h2>" << Esc(title) << "</h2>\n" << svg << "\n";
  return Page("gtrs-bench sweep: " + axis + " on " + sweep["suite"].value("name", ""), b.str());
}

std::string LineChartSvg(const std::string& title, const std::vector<std::string>& x_labels,
                         const std::vector<ChartSeries>& series) {
  static const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                   "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  double lo = INFINITY, hi = -INFINITY;
  for (const ChartSeries& s : series) {
    for (double v : s.y) lo = std::min(lo, v), hi = std::max(hi, v);
    for (double v : s.low) lo = std::min(lo, v);
    for (double v : s.high) hi = std::max(hi, v);
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  if (hi - lo < 1e-6) lo -= 0.05, hi += 0.05;
  const double pad = 0.08 * (hi - lo);
  lo -= pad, hi += pad;
  const int left = 60, top = 30, w = 480, h = 220, n = static_cast<int>(x_labels.size());
  const auto X = [&](int i) { return left + (n > 1 ? w * i / (n - 1.0) : w / 2.0); };
  const auto Y = [&](double v) { return top + h * (hi - v) / (hi - lo); };
  std::ostringstream os;
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << left + w + 150 << "\" height=\""
     << top + h + 50 << "\" font-family=\"sans-serif\" font-size=\"11\">";
  os << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>";
  os << "<text x=\"" << left << "\" y=\"18\" font-size=\"13\">" << Esc(title) << "</text>";
  os << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << w << "\" height=\"" << h
     << "\" fill=\"none\" stroke=\"#999\"/>";
  for (int t = 0; t <= 4; ++t) {
    const double v = lo + (hi - lo) * t / 4.0;
    os << "<text x=\"" << left - 6 << "\" y=\"" << Y(v) + 4 << "\" text-anchor=\"end\">"
       << Num(v, 3) << "</text>";
  }
  for (int i = 0; i < n; ++i)
    os << "<text x=\"" << X(i) << "\" y=\"" << top + h + 16 << "\" text-anchor=\"middle\">"
       << Esc(x_labels[static_cast<size_t>(i)]) << "</text>";
  for (size_t k = 0; k < series.size(); ++k) {
    const ChartSeries& s = series[k];
    const char* colour = kColours[k % 8];
    if (s.low.size() == s.y.size() && s.high.size() == s.y.size() && !s.y.empty()) {
      os << "<polygon fill=\"" << colour << "\" fill-opacity=\"0.18\" stroke=\"none\" points=\"";
      for (size_t i = 0; i < s.y.size(); ++i)
        os << X(static_cast<int>(i)) << "," << Y(s.high[i]) << " ";
      for (size_t i = s.y.size(); i-- > 0;)
        os << X(static_cast<int>(i)) << "," << Y(s.low[i]) << " ";
      os << "\"/>";
    }
    os << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"";
    for (size_t i = 0; i < s.y.size(); ++i) os << X(static_cast<int>(i)) << "," << Y(s.y[i]) << " ";
    os << "\"/>";
    for (size_t i = 0; i < s.y.size(); ++i)
      os << "<circle cx=\"" << X(static_cast<int>(i)) << "\" cy=\"" << Y(s.y[i])
         << "\" r=\"3\" fill=\"" << colour << "\"/>";
    os << "<text x=\"" << left + w + 10 << "\" y=\"" << top + 14 + 16 * static_cast<int>(k)
       << "\" fill=\"" << colour << "\">" << Esc(s.name) << "</text>";
  }
  os << "</svg>\n";
  return os.str();
}

}  // namespace gtrs::bench::results

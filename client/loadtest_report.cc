#include "client/loadtest_report.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace kplan::client {
namespace {

constexpr double kMiB = 1024.0 * 1024.0;

double Rate(int64_t n, double seconds) { return seconds > 0 ? n / seconds : 0; }

}  // namespace

int64_t KindStats::errors_total() const {
  int64_t n = 0;
  for (const auto& [code, count] : errors) n += count;
  return n;
}

void KindStats::Merge(const KindStats& other) {
  latencies_ms.insert(latencies_ms.end(), other.latencies_ms.begin(),
                      other.latencies_ms.end());
  for (const auto& [code, count] : other.errors) errors[code] += count;
}

int64_t LoadReport::errors_total() const {
  int64_t n = 0;
  for (const auto& [kind, stats] : kinds) n += stats.errors_total();
  return n;
}

double Percentile(std::vector<double>& values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const size_t rank = static_cast<size_t>(std::ceil(p / 100.0 * values.size()));
  return values[std::clamp<size_t>(rank, 1, values.size()) - 1];
}

RssVerdict JudgeRss(const std::vector<double>& samples) {
  RssVerdict v;
  const size_t n = samples.size();
  if (n < 6) return v;
  v.valid = true;
  v.start_bytes = samples.front();
  v.end_bytes = samples.back();
  v.peak_bytes = *std::max_element(samples.begin(), samples.end());
  const size_t first = n / 2;
  std::vector<double> half(samples.begin(), samples.begin() + first);
  v.first_half_bytes = Percentile(half, 50);
  half.assign(samples.begin() + first, samples.end());
  v.second_half_bytes = Percentile(half, 50);
  // Least squares over the second half.
  const double m = static_cast<double>(n - first);
  double mean_x = (m - 1) / 2, mean_y = 0;
  for (size_t i = first; i < n; ++i) mean_y += samples[i] / m;
  double sxx = 0, sxy = 0;
  for (size_t i = first; i < n; ++i) {
    const double dx = static_cast<double>(i - first) - mean_x;
    sxx += dx * dx;
    sxy += dx * (samples[i] - mean_y);
  }
  const double slope = sxy / sxx;
  double residuals = 0;
  for (size_t i = first; i < n; ++i) {
    const double r =
        samples[i] - mean_y - slope * (static_cast<double>(i - first) - mean_x);
    residuals += r * r;
  }
  const double se = m > 2 ? std::sqrt(residuals / (m - 2) / sxx) : 0;
  v.slope_t = se > 0 ? slope / se : (slope > 0 ? INFINITY : 0);
  v.growth_last_half_bytes = slope * (m - 1);
  v.growing = v.growth_last_half_bytes > 4 * kMiB &&
              v.growth_last_half_bytes > 0.02 * v.second_half_bytes &&
              v.slope_t > 3;
  return v;
}

std::string RenderText(LoadReport r) {
  std::string out = absl::StrFormat(
      "kplan loadtest: %d COPS streams, %.0f unary/s, %.1f s (%s)\n", r.streams,
      r.unary_rate, r.duration_seconds, r.request);
  absl::StrAppendFormat(
      &out,
      "throughput: %.1f streams/s, %.0f results/s, %.1f unary/s "
      "(%d unary sent, %d late, %d skipped) over %.1f s\n",
      Rate(r.streams_completed, r.elapsed_seconds),
      Rate(r.results, r.elapsed_seconds), Rate(r.unary_sent, r.elapsed_seconds),
      r.unary_sent, r.unary_late, r.unary_skipped, r.elapsed_seconds);
  absl::StrAppendFormat(&out, "%-18s %9s %9s %9s %9s  %s\n", "latency (ms)",
                        "ok", "p50", "p99", "max", "errors");
  for (auto& [kind, stats] : r.kinds) {
    std::vector<std::string> errors;
    for (const auto& [code, count] : stats.errors) {
      errors.push_back(absl::StrCat(code, "=", count));
    }
    const size_t ok = stats.latencies_ms.size();
    const double p50 = Percentile(stats.latencies_ms, 50);
    const double p99 = Percentile(stats.latencies_ms, 99);
    const double max = Percentile(stats.latencies_ms, 100);
    absl::StrAppendFormat(&out, "%-18s %9d %9.3f %9.3f %9.3f  %s\n", kind, ok,
                          p50, p99, max,
                          errors.empty() ? "0" : absl::StrJoin(errors, " "));
  }
  absl::StrAppendFormat(&out, "errors: %d\n", r.errors_total());
  if (r.rss_source.empty()) return out;
  std::vector<std::string> mib;
  for (double b : r.rss_bytes) {
    mib.push_back(absl::StrFormat("%.0f", b / kMiB));
  }
  absl::StrAppendFormat(&out, "server RSS (MiB, 1/s, %s): %s\n", r.rss_source,
                        absl::StrJoin(mib, " "));
  if (!r.rss_error.empty()) {
    absl::StrAppendFormat(&out, "RSS sampling stopped: %s\n", r.rss_error);
  }
  if (r.rss_idle_bytes > 0) {
    absl::StrAppendFormat(&out, "server RSS idle after the run: %.1f MiB\n",
                          r.rss_idle_bytes / kMiB);
  }
  const RssVerdict v = JudgeRss(r.rss_bytes);
  if (!v.valid) {
    absl::StrAppend(&out, "RSS verdict: too few samples\n");
  } else {
    absl::StrAppendFormat(
        &out,
        "RSS verdict: %s (start %.1f, end %.1f, peak %.1f MiB; medians "
        "%.1f / %.1f MiB in the first / second half; growth over the last "
        "half %+.1f MiB, t = %.1f)\n",
        v.growing ? "GROWING" : "flat", v.start_bytes / kMiB,
        v.end_bytes / kMiB, v.peak_bytes / kMiB, v.first_half_bytes / kMiB,
        v.second_half_bytes / kMiB, v.growth_last_half_bytes / kMiB, v.slope_t);
  }
  return out;
}

v1::LoadtestReport ReportMessage(LoadReport r) {
  v1::LoadtestReport out;
  out.set_streams(r.streams);
  out.set_unary_rate(r.unary_rate);
  out.set_duration_seconds(r.duration_seconds);
  out.set_request(r.request);
  out.set_elapsed_seconds(r.elapsed_seconds);
  out.set_streams_completed(r.streams_completed);
  out.set_results(r.results);
  out.set_unary_sent(r.unary_sent);
  out.set_unary_late(r.unary_late);
  out.set_unary_skipped(r.unary_skipped);
  out.set_streams_per_second(Rate(r.streams_completed, r.elapsed_seconds));
  out.set_results_per_second(Rate(r.results, r.elapsed_seconds));
  out.set_unary_per_second(Rate(r.unary_sent, r.elapsed_seconds));
  out.set_errors(r.errors_total());
  for (auto& [kind, stats] : r.kinds) {
    v1::LoadtestKindStats& k = (*out.mutable_kinds())[kind];
    k.set_ok(static_cast<int64_t>(stats.latencies_ms.size()));
    k.set_p50_ms(Percentile(stats.latencies_ms, 50));
    k.set_p99_ms(Percentile(stats.latencies_ms, 99));
    k.set_max_ms(Percentile(stats.latencies_ms, 100));
    for (const auto& [code, count] : stats.errors) {
      (*k.mutable_errors())[code] = count;
    }
  }
  if (!r.rss_source.empty()) {
    v1::LoadtestRss* rss = out.mutable_rss();
    rss->set_source(r.rss_source);
    for (double b : r.rss_bytes) rss->add_bytes(b);
    rss->set_error(r.rss_error);
    const RssVerdict v = JudgeRss(r.rss_bytes);
    rss->set_verdict(!v.valid    ? v1::LOADTEST_RSS_VERDICT_UNKNOWN
                     : v.growing ? v1::LOADTEST_RSS_VERDICT_GROWING
                                 : v1::LOADTEST_RSS_VERDICT_FLAT);
    rss->set_start_bytes(v.start_bytes);
    rss->set_end_bytes(v.end_bytes);
    rss->set_peak_bytes(v.peak_bytes);
    rss->set_median_first_half_bytes(v.first_half_bytes);
    rss->set_median_second_half_bytes(v.second_half_bytes);
    rss->set_growth_last_half_bytes(v.growth_last_half_bytes);
    rss->set_slope_t(v.slope_t);
    rss->set_idle_bytes(r.rss_idle_bytes);
  }
  return out;
}

}  // namespace kplan::client

// What `kplan loadtest` measures and how it is reported: latencies and
// status codes per request kind, throughput, and the server's RSS series
// with a verdict on growth over the last half of the run.
#ifndef KPLAN_CLIENT_LOADTEST_REPORT_H_
#define KPLAN_CLIENT_LOADTEST_REPORT_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "kplan/v1/cli.pb.h"

namespace kplan::client {

// One kind of request ("cops", "estimate", ...).
struct KindStats {
  // Milliseconds, of successful requests.
  std::vector<double> latencies_ms;
  // Failed requests by canonical code name.
  std::map<std::string, int64_t> errors;

  int64_t errors_total() const;
  void Merge(const KindStats& other);
};

struct LoadReport {
  // Settings.
  int streams = 0;
  double unary_rate = 0;
  double duration_seconds = 0;
  std::string request;  // one-line description of the COPS request
  // Wall time from start until every request had finished.
  double elapsed_seconds = 0;
  int64_t streams_completed = 0;
  int64_t results = 0;
  int64_t unary_sent = 0;
  // Unary requests sent more than 5 ms after their slot (the client fell
  // behind the rate), and slots skipped because too many were in flight.
  int64_t unary_late = 0;
  int64_t unary_skipped = 0;
  std::map<std::string, KindStats> kinds;
  // One RSS sample per second (bytes); empty without a probe.
  std::string rss_source;
  std::vector<double> rss_bytes;
  std::string rss_error;  // why sampling stopped, if it did
  // Once every request has finished: what the server keeps when idle.
  double rss_idle_bytes = 0;

  int64_t errors_total() const;
};

// Growth of RSS over the second half of the series: the least-squares slope
// over that half times its length. "Growing" if above both 4 MiB and 2% of
// the median level, and the slope is significant (t > 3): under load RSS
// swings with the searches in flight, and a leak shows as a steady rise.
struct RssVerdict {
  bool valid = false;  // fewer than 6 samples: no verdict
  double start_bytes = 0, end_bytes = 0, peak_bytes = 0;
  // Medians of the first and second halves.
  double first_half_bytes = 0, second_half_bytes = 0;
  double growth_last_half_bytes = 0;
  double slope_t = 0;  // slope / its standard error
  bool growing = false;
};
RssVerdict JudgeRss(const std::vector<double>& samples);

// Nearest-rank percentile of `values` (sorted in place); 0 if empty.
double Percentile(std::vector<double>& values, double p);

std::string RenderText(LoadReport report);
// The report as printed by --format jsonl: settings, throughput, latency
// percentiles and errors per kind, and (with a probe) the RSS series and
// its verdict.
v1::LoadtestReport ReportMessage(LoadReport report);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_LOADTEST_REPORT_H_

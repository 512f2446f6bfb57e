// RssProbe: reads a kplan-server's resident set size, either from
// /proc/PID/status (a local server) or from its Prometheus endpoint's
// kplan_process_resident_memory_bytes gauge (works remotely).
#ifndef KPLAN_CLIENT_RSS_PROBE_H_
#define KPLAN_CLIENT_RSS_PROBE_H_

#include <string>

#include "absl/status/statusor.h"

namespace kplan::client {

class RssProbe {
 public:
  // From /proc/`pid`/status (VmRSS).
  static RssProbe ForPid(int pid);
  // From "http://HOST:PORT/PATH", "HOST:PORT/PATH" or "HOST:PORT" (path
  // /metrics). INVALID_ARGUMENT for a malformed URL.
  static absl::StatusOr<RssProbe> ForMetricsUrl(const std::string& url);

  // Bytes, or UNAVAILABLE / NOT_FOUND naming what failed.
  absl::StatusOr<double> Read() const;
  // "pid 1234" or "http://host:port/metrics", for reports.
  std::string Source() const;

 private:
  int pid_ = 0;
  std::string host_;
  int port_ = 0;
  std::string path_;
};

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_RSS_PROBE_H_

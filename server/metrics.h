// Metrics: the server's Prometheus metrics, served over HTTP by
// prometheus-cpp's exposer (GET /metrics).
//
//   kplan_requests_total{method,code}        RPCs finished
//   kplan_request_duration_seconds{method}   latency histogram
//   kplan_nodes_expanded_total{method}       search node expansions
//   kplan_cache_requests_total{cache,result} cache hits and misses
//   kplan_active_searches                    Cops, Plan, Scap in flight
//   kplan_process_resident_memory_bytes      the server's RSS, read on scrape
//   kplan_arena_pool_bytes                   search chunks kept for reuse,
//                                            read on scrape
//
// Thread-safe: every method may be called from any thread. A Metrics
// without an exposer (port < 0) still counts, for tests and benchmarks.
#ifndef KPLAN_SERVER_METRICS_H_
#define KPLAN_SERVER_METRICS_H_

#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/statusor.h"
#include "prometheus/counter.h"
#include "prometheus/exposer.h"
#include "prometheus/family.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"

namespace kplan::server {

class Metrics {
 public:
  Metrics();
  // Stops the exposer promptly (see WakeListener in metrics.cc).
  ~Metrics();
  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

  // Serves /metrics on host:port (0: a free port). Call once.
  absl::Status Serve(const std::string& host, int port);
  // The bound port, or 0 if not serving.
  int port() const;

  void RecordRequest(const std::string& method, const std::string& code,
                     double seconds);
  void AddNodes(const std::string& method, double nodes);
  void RecordCache(const std::string& cache, bool hit);
  prometheus::Gauge& active_searches() { return *active_searches_; }
  // What kplan_arena_pool_bytes reports at each scrape (unset: 0).
  void SetArenaPoolSource(std::function<double()> retained_bytes);

 private:
  // Refreshes the RSS gauge on every scrape, then collects the registry.
  class ScrapeHook;

  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Family<prometheus::Counter>& requests_;
  prometheus::Family<prometheus::Histogram>& latency_;
  prometheus::Family<prometheus::Counter>& nodes_;
  prometheus::Family<prometheus::Counter>& cache_;
  prometheus::Gauge* active_searches_;
  prometheus::Gauge* resident_memory_;
  prometheus::Gauge* arena_pool_;
  std::mutex pool_mu_;
  std::function<double()> pool_source_;  // guarded by pool_mu_
  std::shared_ptr<ScrapeHook> hook_;
  std::string host_;  // what Serve() listens on
  std::unique_ptr<prometheus::Exposer> exposer_;
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_METRICS_H_

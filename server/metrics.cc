#include "server/metrics.h"

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace kplan::server {
namespace {

// Latency buckets from 100 us to 10 min: unary calls take microseconds,
// searches up to minutes.
prometheus::Histogram::BucketBoundaries LatencyBuckets() {
  return {1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3,
          1,    3,    10,   30,   60,   120,  300, 600};
}

// Resident set size of this process from /proc/self/statm (pages), or 0
// where /proc is unavailable.
double ResidentBytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  long size = 0, resident = 0;
  const int n = std::fscanf(f, "%ld %ld", &size, &resident);
  std::fclose(f);
  return n == 2 ? static_cast<double>(resident) * sysconf(_SC_PAGESIZE) : 0;
}

// Connects to host:port and hangs up at once (failures are ignored).
void Knock(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) !=
      0) {
    return;
  }
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    const bool connected = connect(fd, a->ai_addr, a->ai_addrlen) == 0;
    close(fd);
    if (connected) break;
  }
  freeaddrinfo(found);
}

}  // namespace

// Exposed instead of the registry, so the gauge is fresh when read remotely
// (a load test watches it for growth) without a sampling thread.
class Metrics::ScrapeHook : public prometheus::Collectable {
 public:
  explicit ScrapeHook(Metrics* metrics) : metrics_(metrics) {}
  std::vector<prometheus::MetricFamily> Collect() const override {
    metrics_->resident_memory_->Set(ResidentBytes());
    {
      std::lock_guard lock(metrics_->pool_mu_);
      if (metrics_->pool_source_) {
        metrics_->arena_pool_->Set(metrics_->pool_source_());
      }
    }
    return metrics_->registry_->Collect();
  }

 private:
  Metrics* const metrics_;  // owns the hook's exposer, so outlives it
};

Metrics::Metrics()
    : registry_(std::make_shared<prometheus::Registry>()),
      requests_(prometheus::BuildCounter()
                    .Name("kplan_requests_total")
                    .Help("RPCs finished, by method and status code")
                    .Register(*registry_)),
      latency_(prometheus::BuildHistogram()
                   .Name("kplan_request_duration_seconds")
                   .Help("RPC latency, by method")
                   .Register(*registry_)),
      nodes_(prometheus::BuildCounter()
                 .Name("kplan_nodes_expanded_total")
                 .Help("Search node expansions, by method")
                 .Register(*registry_)),
      cache_(prometheus::BuildCounter()
                 .Name("kplan_cache_requests_total")
                 .Help("Shared cache lookups, by cache and hit/miss")
                 .Register(*registry_)),
      active_searches_(&prometheus::BuildGauge()
                            .Name("kplan_active_searches")
                            .Help("Cops, Plan and Scap calls in flight")
                            .Register(*registry_)
                            .Add({})),
      resident_memory_(&prometheus::BuildGauge()
                            .Name("kplan_process_resident_memory_bytes")
                            .Help("Resident set size of the server process")
                            .Register(*registry_)
                            .Add({})),
      arena_pool_(&prometheus::BuildGauge()
                       .Name("kplan_arena_pool_bytes")
                       .Help("Freed search-tree chunks kept for the next "
                             "searches (--arena_pool_bytes)")
                       .Register(*registry_)
                       .Add({})),
      hook_(std::make_shared<ScrapeHook>(this)) {}

void Metrics::SetArenaPoolSource(std::function<double()> retained_bytes) {
  std::lock_guard lock(pool_mu_);
  pool_source_ = std::move(retained_bytes);
}

// civetweb's listener waits for connections in 2-second polls and sees
// that it should stop only when one ends, so destroying the exposer took up
// to 2 s after the server had stopped (every shutdown, every test server).
// Knocking on the port until it is gone ends the wait at once.
Metrics::~Metrics() {
  if (exposer_ == nullptr) return;
  const int bound = port();
  // A wildcard address is reached through loopback; getaddrinfo takes
  // IPv6 addresses without brackets.
  std::string host = host_;
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  if (host.empty() || host == "0.0.0.0") host = "127.0.0.1";
  if (host == "::") host = "::1";
  std::atomic<bool> stopped{false};
  std::thread knocker([&] {
    // Bounded: at worst the listener ends its poll by itself.
    for (int i = 0; i < 400 && !stopped.load(); ++i) {
      Knock(host, bound);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  exposer_.reset();
  stopped.store(true);
  knocker.join();
}

absl::Status Metrics::Serve(const std::string& host, int port) {
  host_ = host;
  try {
    // prometheus-cpp (civetweb) reports bind failures by throwing.
    exposer_ =
        std::make_unique<prometheus::Exposer>(absl::StrCat(host, ":", port));
  } catch (const std::exception& e) {
    return absl::UnavailableError(absl::StrCat("cannot serve metrics on ", host,
                                               ":", port, ": ", e.what()));
  }
  exposer_->RegisterCollectable(hook_);
  return absl::OkStatus();
}

int Metrics::port() const {
  if (exposer_ == nullptr) return 0;
  const std::vector<int> ports = exposer_->GetListeningPorts();
  return ports.empty() ? 0 : ports[0];
}

void Metrics::RecordRequest(const std::string& method, const std::string& code,
                            double seconds) {
  requests_.Add({{"method", method}, {"code", code}}).Increment();
  latency_.Add({{"method", method}}, LatencyBuckets()).Observe(seconds);
}

void Metrics::AddNodes(const std::string& method, double nodes) {
  nodes_.Add({{"method", method}}).Increment(nodes);
}

void Metrics::RecordCache(const std::string& cache, bool hit) {
  cache_.Add({{"cache", cache}, {"result", hit ? "hit" : "miss"}}).Increment();
}

}  // namespace kplan::server

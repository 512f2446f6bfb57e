// kplan-server: serves kplan.v1.Planner, grpc.health.v1 and server
// reflection. CTM tables are loaded once at start and shared read-only by all
// requests. SIGTERM/SIGINT: health turns NOT_SERVING, in-flight RPCs get
// --drain_seconds to finish, then the server exits 0.
#include <malloc.h>
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/complexity/ctm_table_set.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/health_check_service_interface.h"
#include "server/metrics.h"
#include "server/planner_service.h"
#include "server/server_limits.h"
#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"

ABSL_FLAG(std::string, host, "0.0.0.0", "Address to listen on");
ABSL_FLAG(int, port, 50051, "Port to listen on (0: pick a free port)");
ABSL_FLAG(std::string, ctm_dir, KPLAN_CTM_DIR,
          "Directory of CTM tables (*.kctm, *.tsv) to load; empty for none");
ABSL_FLAG(std::vector<std::string>, ctm_tables, {},
          "Extra CTM table files to load (comma-separated)");
ABSL_FLAG(int, max_batch_sequences, 10000,
          "Most sequences in one EstimateComplexity request");
ABSL_FLAG(int, max_sequence_length, 100000, "Longest sequence, in symbols");
ABSL_FLAG(int, max_message_bytes, 16 << 20, "Largest request message");
ABSL_FLAG(int64_t, max_automaton_size, int64_t{1} << 26,
          "Largest |S| * |A| * (T + 1) of a request's automaton");
ABSL_FLAG(int64_t, max_results, 100000, "Cap on sequences per search");
ABSL_FLAG(int64_t, max_nodes, int64_t{1} << 30,
          "Cap on node expansions per search");
ABSL_FLAG(int64_t, max_memory_bytes, int64_t{4} << 30,
          "Cap on search memory per request, in bytes");
ABSL_FLAG(int, max_concurrent_searches, 8,
          "Searches (Cops, Plan, Scap) running at once; more are refused "
          "with RESOURCE_EXHAUSTED");
ABSL_FLAG(int64_t, dp_cache_bytes, int64_t{256} << 20,
          "Bytes of dynamic-programming results kept between requests");
ABSL_FLAG(int64_t, complexity_cache_bytes, int64_t{512} << 20,
          "Bytes of stage classes, admissible sets and bounds kept between "
          "requests");
ABSL_FLAG(int64_t, arena_pool_bytes, int64_t{256} << 20,
          "Bytes of freed search-tree memory kept for the next searches, which "
          "then skip page faults (0: none)");
ABSL_FLAG(double, arena_pool_release_seconds, 10.0,
          "Kept search-tree memory that no search used for this long goes back "
          "to the system");
ABSL_FLAG(double, drain_seconds, 5.0,
          "On SIGTERM, time in-flight requests get to finish");
ABSL_FLAG(int, metrics_port, 9464,
          "Port of the Prometheus /metrics endpoint (0: a free port, -1: off)");
ABSL_FLAG(int, mmap_threshold_bytes, 128 << 10,
          "Blocks at least this large get their own mapping, returned to the "
          "OS when freed (glibc M_MMAP_THRESHOLD; 0: glibc's adaptive "
          "default)");
ABSL_FLAG(std::string, log_level, "info",
          "trace, debug, info, warn, error or off");

namespace {

absl::Status LoadTables(kplan::CtmTableSet& tables) {
  const std::string dir = absl::GetFlag(FLAGS_ctm_dir);
  if (!dir.empty()) {
    if (absl::Status s = tables.AddDirectory(dir); !s.ok()) {
      if (!absl::IsNotFound(s)) return s;
      spdlog::warn("CTM directory {} not found; no tables from it", dir);
    }
  }
  for (const std::string& path : absl::GetFlag(FLAGS_ctm_tables)) {
    if (absl::Status s = tables.AddFile(path); !s.ok()) return s;
  }
  return absl::OkStatus();
}

// Sizes that become size_t must not be negative (they would wrap to "no
// limit"); the release period must be a finite, positive time.
absl::Status CheckMemoryFlags() {
  for (const auto& [name, value] :
       {std::pair<const char*, int64_t>{"dp_cache_bytes",
                                        absl::GetFlag(FLAGS_dp_cache_bytes)},
        {"complexity_cache_bytes", absl::GetFlag(FLAGS_complexity_cache_bytes)},
        {"arena_pool_bytes", absl::GetFlag(FLAGS_arena_pool_bytes)}}) {
    if (value < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("--", name, " must be >= 0, got ", value));
    }
  }
  const double release = absl::GetFlag(FLAGS_arena_pool_release_seconds);
  if (!(release > 0 && release <= 86400)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--arena_pool_release_seconds must be in (0, 86400], got ", release));
  }
  return absl::OkStatus();
}

int Run() {
  if (absl::Status s = CheckMemoryFlags(); !s.ok()) {
    spdlog::critical("{}", std::string(s.message()));
    return 2;
  }
  kplan::CtmTableSet tables;
  const absl::Time load_start = absl::Now();
  if (absl::Status s = LoadTables(tables); !s.ok()) {
    spdlog::critical("loading CTM tables failed: {}", s.ToString());
    return 1;
  }
  for (const auto& t : tables.List()) {
    spdlog::info("table {}: alphabet {}, lengths 1..{}, {} rows ({})",
                 t->name(), t->alphabet(), t->max_length(), t->rows(),
                 t->provenance().method);
  }
  if (tables.empty()) {
    spdlog::warn(
        "no CTM tables loaded: BDM requests will fail; pass "
        "--ctm_dir or --ctm_tables");
  }
  spdlog::info("loaded {} tables in {:.1f} ms", tables.size(),
               absl::ToDoubleMilliseconds(absl::Now() - load_start));

  kplan::server::ServerLimits limits;
  limits.max_batch_sequences = absl::GetFlag(FLAGS_max_batch_sequences);
  limits.max_sequence_length = absl::GetFlag(FLAGS_max_sequence_length);
  limits.max_message_bytes = absl::GetFlag(FLAGS_max_message_bytes);
  limits.max_automaton_size = absl::GetFlag(FLAGS_max_automaton_size);
  limits.max_results = absl::GetFlag(FLAGS_max_results);
  limits.max_nodes = absl::GetFlag(FLAGS_max_nodes);
  limits.max_memory_bytes = absl::GetFlag(FLAGS_max_memory_bytes);
  limits.max_concurrent_searches = absl::GetFlag(FLAGS_max_concurrent_searches);
  kplan::server::CacheSizes caches;
  caches.dp_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_dp_cache_bytes));
  caches.complexity_bytes =
      static_cast<size_t>(absl::GetFlag(FLAGS_complexity_cache_bytes));
  caches.arena_pool_bytes =
      static_cast<size_t>(absl::GetFlag(FLAGS_arena_pool_bytes));
  caches.arena_pool_release = std::chrono::milliseconds(static_cast<int64_t>(
      1000 * absl::GetFlag(FLAGS_arena_pool_release_seconds)));
  kplan::server::Metrics metrics;
  if (const int port = absl::GetFlag(FLAGS_metrics_port); port >= 0) {
    if (absl::Status s = metrics.Serve(absl::GetFlag(FLAGS_host), port);
        !s.ok()) {
      spdlog::critical("{}", s.ToString());
      return 1;
    }
    // Printed before the "listening" line, which tells that all is ready.
    std::printf("kplan-server metrics on %s:%d\n",
                absl::GetFlag(FLAGS_host).c_str(), metrics.port());
    spdlog::info("metrics on http://{}:{}/metrics", absl::GetFlag(FLAGS_host),
                 metrics.port());
  }
  kplan::server::PlannerService service(&tables, limits, caches, &metrics);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  const std::string address =
      absl::StrCat(absl::GetFlag(FLAGS_host), ":", absl::GetFlag(FLAGS_port));
  int bound_port = 0;
  builder.AddListeningPort(address, grpc::InsecureServerCredentials(),
                           &bound_port);
  builder.SetMaxReceiveMessageSize(limits.max_message_bytes);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || bound_port == 0) {
    spdlog::critical("cannot listen on {}", address);
    return 1;
  }
  server->GetHealthCheckService()->SetServingStatus(true);
  // Tests and scripts read this line to learn the port (with --port=0).
  std::printf("kplan-server listening on %s:%d\n",
              absl::GetFlag(FLAGS_host).c_str(), bound_port);
  std::fflush(stdout);
  spdlog::info("kplan-server {} listening on {}:{}", KPLAN_VERSION,
               absl::GetFlag(FLAGS_host), bound_port);

  // Signals are blocked in every thread (see main), so only this one sees
  // them, outside of signal-handler context.
  std::thread shutdown([&server] {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    int sig = 0;
    sigwait(&set, &sig);
    const double drain = absl::GetFlag(FLAGS_drain_seconds);
    spdlog::info("signal {}: draining for up to {:.1f} s", sig, drain);
    server->GetHealthCheckService()->SetServingStatus(false);
    server->Shutdown(
        std::chrono::system_clock::now() +
        std::chrono::milliseconds(static_cast<int64_t>(drain * 1000)));
  });
  server->Wait();
  shutdown.join();
  spdlog::info("kplan-server stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Serves kplan.v1.Planner.\n  kplan-server [--port=50051] "
      "[--ctm_dir=DIR] [--ctm_tables=FILE,...]");
  absl::ParseCommandLine(argc, argv);
  // Logs go to stderr; stdout carries only the "listening on" line.
  spdlog::set_default_logger(spdlog::stderr_color_mt("kplan"));
  const auto level = spdlog::level::from_str(absl::GetFlag(FLAGS_log_level));
  spdlog::set_level(level);
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  // A search's arena is made of 2 MiB chunks. glibc's adaptive threshold
  // soon keeps such blocks in its per-thread heaps after they are freed, so
  // an idle server would hold its peak memory; a fixed threshold returns a
  // finished search's memory at once and keeps RSS equal to live memory.
  if (const int threshold = absl::GetFlag(FLAGS_mmap_threshold_bytes);
      threshold > 0) {
    mallopt(M_MMAP_THRESHOLD, threshold);
  }
  // Block the shutdown signals before gRPC starts threads, so they inherit
  // the mask and the signal goes to the waiting thread.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return Run();
}

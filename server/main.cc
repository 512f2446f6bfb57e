// kplan-server: serves kplan.v1.Planner, grpc.health.v1 and server
// reflection, over TLS when given a certificate (mutual TLS with a client
// CA), else plaintext. CTM tables are loaded once at start and shared
// read-only by all requests. SIGTERM/SIGINT: health turns NOT_SERVING,
// in-flight RPCs get --drain_seconds to finish, then those still running are
// cancelled and the server exits 0; a watchdog ends the process if it has
// not exited --drain_seconds + 2 s after the signal (exit 1 if a call was
// still running).
#include <malloc.h>
#include <netdb.h>
#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/reflection.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/complexity/ctm_table_set.h"
#include "core/util/pem_file.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/health_check_service_interface.h"
#include "server/metrics.h"
#include "server/planner_service.h"
#include "server/server_state.h"
#include "server/table_dirs.h"
#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"

namespace {

// --ctm_dir: a folder ("" for none), or unset (then kplan-server looks for
// its tables next to its executable, see server/table_dirs.h).
struct CtmDirFlag {
  std::optional<std::string> dir;
};
bool AbslParseFlag(absl::string_view text, CtmDirFlag* flag, std::string*) {
  flag->dir = std::string(text);
  return true;
}
std::string AbslUnparseFlag(const CtmDirFlag& flag) {
  return flag.dir.value_or("");
}

// The flags' defaults (server_state.h).
constexpr kplan::server::ServerLimits kDefaults = kplan::server::kDefaultLimits;
constexpr kplan::server::CacheSizes kCaches{};

}  // namespace

ABSL_FLAG(std::string, host, "0.0.0.0", "Address to listen on");
ABSL_FLAG(int, port, 50051, "Port to listen on (0: pick a free port)");
ABSL_FLAG(CtmDirFlag, ctm_dir, CtmDirFlag(),
          "Folder of CTM tables (*.kctm, *.tsv) to load; --ctm_dir= for "
          "none. Unset: the first folder holding a table of "
          "<bin>/" KPLAN_INSTALLED_CTM_RELDIR
          " (an installed tree) and <bin>/" KPLAN_CHECKOUT_CTM_RELDIR
          " (the checkout's data/ctm, for a binary in its build tree), "
          "where <bin> is the folder of this executable");
ABSL_FLAG(std::vector<std::string>, ctm_tables, {},
          "Extra CTM table files to load (comma-separated)");
ABSL_FLAG(bool, allow_no_tables, false,
          "Start even when no CTM table is found (BDM requests then fail); "
          "without it the server refuses to start");
ABSL_FLAG(int, max_batch_sequences, kDefaults.max_batch_sequences,
          "Most sequences in one EstimateComplexity request");
ABSL_FLAG(int, max_sequence_length, kDefaults.max_sequence_length,
          "Longest sequence, in symbols");
ABSL_FLAG(int, max_message_bytes, kDefaults.max_message_bytes,
          "Largest request message");
ABSL_FLAG(int64_t, max_automaton_size, kDefaults.max_automaton_size,
          "Largest automaton a request may give: |S| * |A| * layers, one "
          "layer for a stationary automaton (every grid world), T + 1 "
          "otherwise");
ABSL_FLAG(int64_t, max_results, kDefaults.max_results,
          "Cap on sequences per search");
ABSL_FLAG(int64_t, max_nodes, kDefaults.max_nodes,
          "Cap on node expansions per search");
ABSL_FLAG(int64_t, max_memory_bytes, kDefaults.max_memory_bytes,
          "Cap on search memory per request, in bytes (0: what is left of "
          "--max_server_memory_bytes after the caches and pool, shared by "
          "--max_concurrent_searches, at most 4 GiB)");
ABSL_FLAG(int64_t, max_server_memory_bytes, kDefaults.max_server_memory_bytes,
          "Bound on the whole server: running requests' memory budgets plus "
          "the caches and the chunk pool; a request that does not fit is "
          "refused (0: 3/4 of the cgroup limit or of the machine's memory)");
ABSL_FLAG(int64_t, max_response_bytes, kDefaults.max_response_bytes,
          "Largest response message; a request whose response would be "
          "larger is refused before work starts");
ABSL_FLAG(int, max_concurrent_searches, kDefaults.max_concurrent_searches,
          "Searches (Cops, Plan, Scap) running at once; more are refused "
          "with RESOURCE_EXHAUSTED");
ABSL_FLAG(int64_t, dp_cache_bytes, static_cast<int64_t>(kCaches.dp_bytes),
          "Bytes of dynamic-programming results kept between requests");
ABSL_FLAG(int64_t, complexity_cache_bytes,
          static_cast<int64_t>(kCaches.complexity_bytes),
          "Bytes of stage classes, admissible sets and bounds kept between "
          "requests");
ABSL_FLAG(int64_t, arena_pool_bytes,
          static_cast<int64_t>(kCaches.arena_pool_bytes),
          "Bytes of freed search-tree memory kept for the next searches, which "
          "then skip page faults (0: none)");
ABSL_FLAG(int64_t, arena_prefault_bytes,
          static_cast<int64_t>(kCaches.arena_pool_bytes),
          "Bytes of search-tree memory mapped and faulted in at start-up and "
          "kept in the pool (at most --arena_pool_bytes; default: all of the "
          "default pool), so that the first searches do not pay the page "
          "faults (0: none)");
ABSL_FLAG(double, arena_pool_release_seconds,
          std::chrono::duration<double>(kCaches.arena_pool_release).count(),
          "Kept search-tree memory that no search used for this long goes back "
          "to the system");
ABSL_FLAG(double, drain_seconds, 5.0,
          "On SIGTERM, time in-flight requests get to finish (0..3600); those "
          "still running then are cancelled, and the process exits at the "
          "latest 2 s later");
ABSL_FLAG(bool, reuse_port, false,
          "Let other processes listen on the same port (SO_REUSEPORT: the "
          "kernel splits connections between them); without it a port in use "
          "is an error");
ABSL_FLAG(std::string, tls_cert_file, "",
          "PEM certificate chain of the server; with --tls_key_file, serve "
          "TLS instead of plaintext");
ABSL_FLAG(std::string, tls_key_file, "",
          "PEM private key of --tls_cert_file (unencrypted)");
ABSL_FLAG(std::string, tls_client_ca_file, "",
          "PEM CA certificates: clients must present a certificate signed by "
          "one of them (mutual TLS); needs --tls_cert_file");
ABSL_FLAG(int, metrics_port, 9464,
          "Port of the Prometheus /metrics endpoint (0: a free port, -1: off)");
ABSL_FLAG(int, mmap_threshold_bytes, 128 << 10,
          "Blocks at least this large get their own mapping, returned to the "
          "OS when freed (glibc M_MMAP_THRESHOLD; 0: glibc's adaptive "
          "default)");
ABSL_FLAG(std::string, log_level, "info",
          "trace, debug, info, warn, error or off");

namespace {

// Loads --ctm_dir (unset: the first default folder that holds a table) and
// --ctm_tables. Sets `where` to what the folder search found or why it
// found nothing, for the messages when no table is loaded.
absl::Status LoadTables(kplan::CtmTableSet& tables, std::string& where) {
  std::string dir;
  if (const std::optional<std::string> flag = absl::GetFlag(FLAGS_ctm_dir).dir;
      flag.has_value()) {
    dir = *flag;
    where = dir.empty() ? "--ctm_dir is empty"
                        : absl::StrCat("--ctm_dir=", dir,
                                       " holds no *.kctm or *.tsv file");
  } else if (absl::StatusOr<std::filesystem::path> exe =
                 kplan::server::ExecutablePath();
             !exe.ok()) {
    where = std::string(exe.status().message());
  } else {
    const kplan::server::TableDirLayout layout = {
        .installed = KPLAN_INSTALLED_CTM_RELDIR,
        .checkout = KPLAN_CHECKOUT_CTM_RELDIR};
    absl::StatusOr<std::filesystem::path> found = kplan::server::FirstTableDir(
        kplan::server::TableDirCandidates(*exe, layout));
    if (found.ok()) {
      dir = found->string();
      where = absl::StrCat(dir, " holds no table");
      spdlog::info("CTM tables from {} (found next to {})", dir, exe->string());
    } else {
      where = absl::StrCat("no --ctm_dir given and no default folder found: ",
                           found.status().message());
    }
  }
  if (!dir.empty()) {
    if (absl::Status s = tables.AddDirectory(dir); !s.ok()) {
      if (!absl::IsNotFound(s)) return s;
      where = absl::StrCat("--ctm_dir=", dir, ": ", s.message());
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
        {"arena_pool_bytes", absl::GetFlag(FLAGS_arena_pool_bytes)},
        {"arena_prefault_bytes", absl::GetFlag(FLAGS_arena_prefault_bytes)}}) {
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
  const double drain = absl::GetFlag(FLAGS_drain_seconds);
  if (!(drain >= 0 && drain <= 3600)) {  // also refuses NaN and infinity
    return absl::InvalidArgumentError(
        absl::StrCat("--drain_seconds must be in [0, 3600], got ", drain));
  }
  return absl::OkStatus();
}

// Cert and key go together; a client CA needs them.
absl::Status CheckTlsFlags() {
  const bool cert = !absl::GetFlag(FLAGS_tls_cert_file).empty();
  const bool key = !absl::GetFlag(FLAGS_tls_key_file).empty();
  if (cert != key) {
    return absl::InvalidArgumentError(
        cert ? "--tls_cert_file needs --tls_key_file (both or neither)"
             : "--tls_key_file needs --tls_cert_file (both or neither)");
  }
  if (!cert && !absl::GetFlag(FLAGS_tls_client_ca_file).empty()) {
    return absl::InvalidArgumentError(
        "--tls_client_ca_file needs --tls_cert_file and --tls_key_file");
  }
  return absl::OkStatus();
}

// Plaintext without --tls_cert_file; TLS with it, requiring and verifying
// client certificates when --tls_client_ca_file is set.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentials() {
  const std::string cert_file = absl::GetFlag(FLAGS_tls_cert_file);
  const std::string key_file = absl::GetFlag(FLAGS_tls_key_file);
  const std::string client_ca_file = absl::GetFlag(FLAGS_tls_client_ca_file);
  if (cert_file.empty()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions options;
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  absl::StatusOr<std::string> cert =
      kplan::ReadPemFile(cert_file, "CERTIFICATE", "--tls_cert_file");
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key =
      kplan::ReadPemFile(key_file, "PRIVATE KEY", "--tls_key_file");
  if (!key.ok()) return key.status();
  pair.cert_chain = *std::move(cert);
  pair.private_key = *std::move(key);
  options.pem_key_cert_pairs.push_back(std::move(pair));
  if (!client_ca_file.empty()) {
    absl::StatusOr<std::string> ca = kplan::ReadPemFile(
        client_ca_file, "CERTIFICATE", "--tls_client_ca_file");
    if (!ca.ok()) return ca.status();
    options.pem_root_certs = *std::move(ca);
    options.client_certificate_request =
        GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(options);
}

// True if another socket holds `host`:`port` (tried after gRPC could not
// listen, to tell why: gRPC only logs it).
bool PortInUse(const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (getaddrinfo(host.empty() ? nullptr : host.c_str(), service.c_str(),
                  &hints, &found) != 0) {
    return false;
  }
  bool in_use = false;
  for (addrinfo* a = found; a != nullptr && !in_use; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    const int one = 1;  // as gRPC: a port in TIME_WAIT is not in use
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    in_use = bind(fd, a->ai_addr, a->ai_addrlen) != 0 && errno == EADDRINUSE;
    close(fd);
  }
  freeaddrinfo(found);
  return in_use;
}

// Ends the process if it has not exited by a deadline set at the shutdown
// signal: a request that ignores cancellation must not keep a stopping
// server alive past its drain time. Exit status 1 if the gRPC server had not
// stopped by then; 0 if it had and only the teardown was still running (the
// metrics endpoint's HTTP server takes up to 2 s to stop).
class Watchdog {
 public:
  ~Watchdog() { Disarm(); }

  // From the thread that took the signal.
  void Arm(absl::Duration timeout) {
    thread_ = std::thread([this, timeout] {
      {
        std::unique_lock lock(mu_);
        if (done_cv_.wait_for(lock, absl::ToChronoNanoseconds(timeout),
                              [this] { return done_; })) {
          return;
        }
      }
      if (server_stopped_.load()) {
        spdlog::warn(
            "the server stopped, its teardown is still running {:.1f} s "
            "after the shutdown signal; exiting now",
            absl::ToDoubleSeconds(timeout));
      } else {
        spdlog::critical(
            "still running {:.1f} s after the shutdown signal (a request did "
            "not stop when cancelled); exiting now",
            absl::ToDoubleSeconds(timeout));
      }
      spdlog::default_logger()->flush();
      std::fflush(stdout);
      std::_Exit(server_stopped_.load() ? 0 : 1);
    });
  }
  // Every call has ended and the gRPC server is down.
  void ServerStopped() { server_stopped_.store(true); }
  // The process is about to exit on its own.
  void Disarm() {
    {
      std::lock_guard lock(mu_);
      done_ = true;
    }
    done_cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  // std types, not absl::Notification: ThreadSanitizer sees only these (the
  // system abseil is not instrumented).
  std::mutex mu_;
  std::condition_variable done_cv_;
  bool done_ = false;  // guarded by mu_
  std::atomic<bool> server_stopped_{false};
  std::thread thread_;
};

int Run(Watchdog& watchdog) {
  for (absl::Status s : {CheckMemoryFlags(), CheckTlsFlags()}) {
    if (!s.ok()) {
      spdlog::critical("{}", std::string(s.message()));
      return 2;
    }
  }
  // Read before the tables load, to fail fast.
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      ServerCredentials();
  if (!credentials.ok()) {
    spdlog::critical("{}", std::string(credentials.status().message()));
    return 1;
  }
  const bool tls = !absl::GetFlag(FLAGS_tls_cert_file).empty();
  const bool mutual_tls = !absl::GetFlag(FLAGS_tls_client_ca_file).empty();
  kplan::CtmTableSet tables;
  const absl::Time load_start = absl::Now();
  std::string where;
  if (absl::Status s = LoadTables(tables, where); !s.ok()) {
    spdlog::critical("loading CTM tables failed: {}", s.ToString());
    return 1;
  }
  if (tables.empty() && !absl::GetFlag(FLAGS_allow_no_tables)) {
    spdlog::critical(
        "no CTM tables ({}); pass --ctm_dir=DIR or --ctm_tables=FILE,..., or "
        "--allow_no_tables to serve without tables",
        where);
    return 1;
  }
  for (const auto& t : tables.List()) {
    spdlog::info("table {}: alphabet {}, lengths 1..{}, {} rows ({})",
                 t->name(), t->alphabet(), t->max_length(), t->rows(),
                 t->provenance().method);
  }
  if (tables.empty()) {
    spdlog::warn(
        "no CTM tables loaded ({}): BDM requests will fail (--allow_no_tables)",
        where);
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
  limits.max_server_memory_bytes = absl::GetFlag(FLAGS_max_server_memory_bytes);
  limits.max_response_bytes = absl::GetFlag(FLAGS_max_response_bytes);
  kplan::server::CacheSizes caches;
  caches.dp_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_dp_cache_bytes));
  caches.complexity_bytes =
      static_cast<size_t>(absl::GetFlag(FLAGS_complexity_cache_bytes));
  caches.arena_pool_bytes =
      static_cast<size_t>(absl::GetFlag(FLAGS_arena_pool_bytes));
  caches.arena_prefault_bytes =
      std::min(static_cast<size_t>(absl::GetFlag(FLAGS_arena_prefault_bytes)),
               caches.arena_pool_bytes);
  caches.arena_pool_release = std::chrono::milliseconds(static_cast<int64_t>(
      1000 * absl::GetFlag(FLAGS_arena_pool_release_seconds)));
  if (absl::Status s = kplan::server::ResolveMemoryCaps(limits, caches);
      !s.ok()) {
    spdlog::critical("{}", std::string(s.message()));
    return 2;
  }
  spdlog::info(
      "memory: {} bytes in all (--max_server_memory_bytes), {} per search "
      "(--max_memory_bytes), {} searches at once",
      limits.max_server_memory_bytes, limits.max_memory_bytes,
      limits.max_concurrent_searches);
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
  const absl::Time prefault_start = absl::Now();
  kplan::server::PlannerService service(&tables, limits, caches, &metrics);
  if (caches.arena_prefault_bytes > 0) {
    spdlog::info(
        "search memory: {} bytes mapped and faulted in in {} ms "
        "(--arena_prefault_bytes)",
        caches.arena_prefault_bytes,
        absl::ToInt64Milliseconds(absl::Now() - prefault_start));
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  const std::string address =
      absl::StrCat(absl::GetFlag(FLAGS_host), ":", absl::GetFlag(FLAGS_port));
  int bound_port = 0;
  builder.AddListeningPort(address, *credentials, &bound_port);
  // gRPC sets SO_REUSEPORT by default: a second server on a taken port
  // would start and silently take part of the traffic.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT,
                             absl::GetFlag(FLAGS_reuse_port) ? 1 : 0);
  builder.SetMaxReceiveMessageSize(limits.max_message_bytes);
  builder.SetMaxSendMessageSize(static_cast<int>(
      std::min<int64_t>(limits.max_response_bytes, INT32_MAX)));
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || bound_port == 0) {
    const int port = absl::GetFlag(FLAGS_port);
    if (port != 0 && PortInUse(absl::GetFlag(FLAGS_host), port)) {
      spdlog::critical(
          "cannot listen on {}: port {} is in use (pass --reuse_port to "
          "share it)",
          address, port);
    } else if (tls) {
      spdlog::critical(
          "cannot listen on {} with TLS: check that --tls_cert_file={} and "
          "--tls_key_file={} hold a valid certificate and its key",
          address, absl::GetFlag(FLAGS_tls_cert_file),
          absl::GetFlag(FLAGS_tls_key_file));
    } else {
      spdlog::critical("cannot listen on {}", address);
    }
    return 1;
  }
  server->GetHealthCheckService()->SetServingStatus(true);
  // Tests and scripts read this line to learn the port (with --port=0).
  std::printf("kplan-server listening on %s:%d\n",
              absl::GetFlag(FLAGS_host).c_str(), bound_port);
  std::fflush(stdout);
  spdlog::info("kplan-server {} listening on {}:{} ({})", KPLAN_VERSION,
               absl::GetFlag(FLAGS_host), bound_port,
               mutual_tls ? "mutual TLS"
               : tls      ? "TLS"
                          : "plaintext");

  // Signals are blocked in every thread (see main), so only this one sees
  // them, outside of signal-handler context.
  std::thread shutdown([&server, &watchdog] {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    int sig = 0;
    sigwait(&set, &sig);
    const double drain = absl::GetFlag(FLAGS_drain_seconds);
    watchdog.Arm(absl::Seconds(drain + 2));
    spdlog::info("signal {}: draining for up to {:.1f} s", sig, drain);
    server->GetHealthCheckService()->SetServingStatus(false);
    // New calls are refused from now on; calls still running at the
    // deadline are cancelled (handlers poll their context) and Shutdown
    // returns when their handlers have returned.
    server->Shutdown(
        std::chrono::system_clock::now() +
        std::chrono::milliseconds(static_cast<int64_t>(drain * 1000)));
  });
  server->Wait();
  shutdown.join();
  watchdog.ServerStopped();
  spdlog::info("kplan-server stopped");
  return 0;
}

// The flags' source files as shown in help: from the source root
// ("server/main.cc", "absl/flags/parse.cc"), never a build machine's path.
std::string SourcePath(absl::string_view file) {
  for (absl::string_view root : {"absl/", "server/", "core/"}) {
    if (absl::StartsWith(file, root)) return std::string(file);
    const size_t at = file.rfind(absl::StrCat("/", root));
    if (at != absl::string_view::npos) return std::string(file.substr(at + 1));
  }
  const size_t slash = file.rfind('/');
  return std::string(slash == absl::string_view::npos ? file
                                                      : file.substr(slash + 1));
}

// --help (the server's flags) and --helpfull (also Abseil's), on stdout with
// exit status 0: Abseil's own --help exits 1.
void PrintFlags(bool all) {
  std::map<std::string, std::vector<const absl::CommandLineFlag*>> by_file;
  for (const auto& [name, flag] : absl::GetAllFlags()) {
    const std::string file = flag->Filename();  // normalized: SourcePath
    if (all || absl::StartsWith(file, "server/")) by_file[file].push_back(flag);
  }
  std::printf("kplan-server: %s\n",
              std::string(absl::ProgramUsageMessage()).c_str());
  for (auto& [file, flags] : by_file) {
    std::sort(flags.begin(), flags.end(), [](const auto* a, const auto* b) {
      return a->Name() < b->Name();
    });
    std::printf("\n  Flags from %s:\n", file.c_str());
    for (const absl::CommandLineFlag* flag : flags) {
      std::printf("    --%s (%s); default: %s;\n",
                  std::string(flag->Name()).c_str(), flag->Help().c_str(),
                  flag->DefaultValue().c_str());
    }
  }
  if (!all) std::printf("\n--helpfull also lists Abseil's flags.\n");
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Serves kplan.v1.Planner.\n  kplan-server [--port=50051] "
      "[--ctm_dir=DIR] [--ctm_tables=FILE,...] [--allow_no_tables]");
  absl::FlagsUsageConfig usage;
  usage.contains_help_flags = [](absl::string_view file) {
    return absl::StartsWith(file, "server/");
  };
  usage.contains_helpshort_flags = usage.contains_help_flags;
  usage.normalize_filename = SourcePath;
  usage.version_string = [] { return "kplan-server " KPLAN_VERSION "\n"; };
  absl::SetFlagsUsageConfig(usage);
  for (int i = 1; i < argc && absl::string_view(argv[i]) != "--"; ++i) {
    const absl::string_view arg = argv[i];
    if (arg == "--help" || arg == "-help" || arg == "--helpfull" ||
        arg == "-helpfull") {
      PrintFlags(/*all=*/absl::EndsWith(arg, "full"));
      return 0;
    }
  }
  absl::ParseCommandLine(argc, argv);
  // Logs go to stderr; stdout carries only the "listening on" line.
  spdlog::set_default_logger(spdlog::stderr_color_mt("kplan"));
  const auto level = spdlog::level::from_str(absl::GetFlag(FLAGS_log_level));
  spdlog::set_level(level);
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  // A search's arena, BDM chain and open list are 2 MiB chunks the
  // ChunkPool maps itself (and unmaps when idle). The other large blocks of
  // a request (automaton tables, DP values, sorted classes, response
  // buffers) come from malloc, and glibc's adaptive threshold soon rises
  // past them and keeps them in its per-thread heaps after they are freed,
  // so an idle server would hold its peak; a fixed threshold gives each its
  // own mapping, returned when freed, and keeps RSS close to live memory.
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
  Watchdog watchdog;
  const int exit_code = Run(watchdog);
  watchdog.Disarm();
  return exit_code;
}

// kplan loadtest: a bounded load generator. --streams threads each run COPS
// requests back to back; a pacer fires --unary_rate unary requests per second
// (EstimateComplexity and SolveOptimal alternately) at absolute times through
// the callback API, so a slow reply never delays the next request; a sampler
// reads the server's RSS once a second. After --duration nothing new starts;
// the report follows once every request in flight has finished.
//
// Exit 0 iff no request failed and the server's RSS did not grow over the
// second half of the run.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "client/channel.h"
#include "client/commands.h"
#include "client/loadtest_report.h"
#include "client/output.h"
#include "client/request_flags.h"
#include "client/rss_probe.h"
#include "kplan/v1/planner.grpc.pb.h"

namespace kplan::client {
namespace {

using Clock = std::chrono::steady_clock;

struct LoadtestFlags {
  AutomatonFlags automaton;
  EstimatorFlags estimator;
  BudgetFlags budget;
  std::string mode;
  int streams = 8;
  double unary_rate = 0;
  absl::Duration duration = absl::Seconds(10);
  std::optional<int> server_pid;
  std::string metrics_url;
};

std::string CodeName(grpc::StatusCode code) {
  return absl::StatusCodeToString(static_cast<absl::StatusCode>(code));
}

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start)
      .count();
}

// The COPS request every stream repeats: --spec and the planning flags, with
// the default eval1(10), four moves, table kplan-b4-d12, k = 30.
absl::StatusOr<v1::CopsRequest> BuildCops(const LoadtestFlags& flags) {
  v1::CopsRequest request;
  if (absl::Status s = LoadSpec(flags.automaton, &request); !s.ok()) return s;
  if (absl::Status s =
          ApplyGridFlags(flags.automaton, request.mutable_automaton());
      !s.ok()) {
    return s;
  }
  if (request.automaton().kind_case() == v1::Automaton::KIND_NOT_SET) {
    v1::GridWorld* grid = request.mutable_automaton()->mutable_grid();
    grid->set_preset(v1::GRID_PRESET_EVAL1);
    grid->set_size(10);
    grid->set_actions(v1::GRID_ACTION_SET_FOUR);
  }
  ApplyEstimatorFlags(flags.estimator, request.mutable_estimator());
  if (request.estimator().table().empty()) {
    request.mutable_estimator()->set_table("kplan-b4-d12");
  }
  ApplyBudgetFlags(flags.budget, request.mutable_budget());
  if (!request.budget().has_max_results()) {
    request.mutable_budget()->set_max_results(30);
  }
  ApplyCopsModeFlag(flags.mode, &request);
  return request;
}

std::string Describe(const v1::CopsRequest& r) {
  std::string automaton = "inline automaton";
  if (r.automaton().has_grid()) {
    const v1::GridWorld& g = r.automaton().grid();
    automaton =
        absl::StrCat(g.preset() == v1::GRID_PRESET_UNSPECIFIED
                         ? std::string("grid")
                         : absl::AsciiStrToLower(
                               v1::GridPreset_Name(g.preset())
                                   .substr(std::string("GRID_PRESET_").size())),
                     "(", g.has_size() ? g.size() : g.width(), ")");
  }
  return absl::StrCat("cops ", automaton, " ", r.estimator().table(), " ",
                      r.mode() == v1::COPS_MODE_EXACT ? "exact" : "paper",
                      " k=", r.budget().max_results());
}

// What the unary pacer sends: a pool of EstimateComplexity batches (random
// digit strings over the table's alphabet) and the COPS automaton's DP.
struct UnaryRequests {
  std::vector<v1::EstimateComplexityRequest> estimates;
  v1::SolveOptimalRequest solve;
};

UnaryRequests MakeUnary(const v1::CopsRequest& cops, int alphabet) {
  UnaryRequests out;
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> digit(0, std::max(alphabet, 2) - 1);
  for (int i = 0; i < 64; ++i) {
    v1::EstimateComplexityRequest r;
    *r.mutable_estimator() = cops.estimator();
    for (int j = 0; j < 8; ++j) {
      std::string s(24, '0');
      for (char& c : s) c = static_cast<char>('0' + digit(rng));
      r.add_sequences(s);
    }
    out.estimates.push_back(std::move(r));
  }
  *out.solve.mutable_automaton() = cops.automaton();
  return out;
}

// Shared by the pacer and gRPC's callback threads.
class UnaryTracker {
 public:
  explicit UnaryTracker(int64_t max_in_flight) : max_(max_in_flight) {}

  bool TryStart() {
    std::lock_guard<std::mutex> lock(mu_);
    if (in_flight_ >= max_) return false;
    ++in_flight_;
    return true;
  }
  void Done(const std::string& kind, const grpc::Status& status, double ms) {
    std::lock_guard<std::mutex> lock(mu_);
    KindStats& k = kinds_[kind];
    if (status.ok()) {
      k.latencies_ms.push_back(ms);
    } else {
      ++k.errors[CodeName(status.error_code())];
    }
    if (--in_flight_ == 0) idle_.notify_all();
  }
  // Waits until nothing is in flight (callbacks always come: every call has
  // a deadline).
  std::map<std::string, KindStats> Wait() {
    std::unique_lock<std::mutex> lock(mu_);
    idle_.wait(lock, [&] { return in_flight_ == 0; });
    return kinds_;
  }

 private:
  const int64_t max_;
  std::mutex mu_;
  std::condition_variable idle_;
  int64_t in_flight_ = 0;
  std::map<std::string, KindStats> kinds_;
};

// One unary call's state, alive until its callback.
template <typename Request, typename Response>
struct UnaryCall {
  grpc::ClientContext context;
  const Request* request;
  Response response;
  Clock::time_point start;
};

template <typename Request, typename Response, typename Method>
void FireUnary(const CommonFlags& common, UnaryTracker& tracker,
               const char* kind, const Request& request, Method method) {
  auto* call = new UnaryCall<Request, Response>();
  call->request = &request;
  SetDeadline(common, call->context);
  call->start = Clock::now();
  method(&call->context, call->request, &call->response,
         [call, kind, &tracker](grpc::Status status) {
           tracker.Done(kind, status, MsSince(call->start));
           delete call;
         });
}

struct StreamTotals {
  KindStats cops, first;
  int64_t completed = 0;
  int64_t results = 0;
};

// Runs COPS back to back until `stop`. After a failure waits 10 ms, so a
// refused stream (RESOURCE_EXHAUSTED) does not spin.
void StreamLoop(const CommonFlags& common, v1::Planner::Stub& stub,
                const v1::CopsRequest& request, Clock::time_point stop,
                StreamTotals& totals) {
  while (Clock::now() < stop) {
    grpc::ClientContext context;
    SetDeadline(common, context);
    const Clock::time_point start = Clock::now();
    auto reader = stub.Cops(&context, request);
    v1::CopsResponse event;
    std::optional<double> first_ms;
    int64_t results = 0;
    while (reader->Read(&event)) {
      if (!event.has_solution()) continue;
      if (!first_ms) first_ms = MsSince(start);
      ++results;
    }
    const grpc::Status status = reader->Finish();
    totals.results += results;
    if (status.ok()) {
      totals.cops.latencies_ms.push_back(MsSince(start));
      if (first_ms) totals.first.latencies_ms.push_back(*first_ms);
      ++totals.completed;
    } else {
      ++totals.cops.errors[CodeName(status.error_code())];
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

int RunLoadtest(const LoadtestFlags& flags, const CommonFlags& common,
                const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("loadtest takes no arguments");
  const int streams = flags.streams;
  const double rate = flags.unary_rate;
  const absl::Duration duration = flags.duration;
  if (flags.server_pid.has_value() && !flags.metrics_url.empty()) {
    return UsageError("give --server_pid or --metrics_url, not both");
  }
  std::optional<RssProbe> probe;
  if (flags.server_pid.has_value()) {
    probe = RssProbe::ForPid(*flags.server_pid);
  } else if (!flags.metrics_url.empty()) {
    absl::StatusOr<RssProbe> p = RssProbe::ForMetricsUrl(flags.metrics_url);
    if (!p.ok()) return UsageError(std::string(p.status().message()));
    probe = *p;
  }
  absl::StatusOr<v1::CopsRequest> cops = BuildCops(flags);
  if (!cops.ok()) return UsageError(std::string(cops.status().message()));

  auto stub = v1::Planner::NewStub(MakeChannel(common));
  v1::GetServerInfoResponse info;
  {
    grpc::ClientContext context;
    SetDeadline(common, context);
    grpc::Status s =
        stub->GetServerInfo(&context, v1::GetServerInfoRequest(), &info);
    if (!s.ok()) return ReportError(s);
  }
  if (streams > info.limits().max_concurrent_searches()) {
    Note(absl::StrCat("--streams ", streams,
                      " exceeds the server's --max_concurrent_searches ",
                      info.limits().max_concurrent_searches(),
                      ": the excess streams are refused with "
                      "RESOURCE_EXHAUSTED (counted as errors)"));
  }
  int alphabet = 2;
  for (const v1::TableInfo& t : info.tables()) {
    if (t.name() == cops->estimator().table()) alphabet = t.alphabet();
  }
  const UnaryRequests unary = MakeUnary(*cops, alphabet);

  LoadReport report;
  report.streams = streams;
  report.unary_rate = rate;
  report.duration_seconds = absl::ToDoubleSeconds(duration);
  report.request = Describe(*cops);
  const Clock::time_point start = Clock::now();
  const Clock::time_point stop = start + absl::ToChronoNanoseconds(duration);

  std::vector<StreamTotals> totals(streams);
  std::vector<std::thread> threads;
  for (int i = 0; i < streams; ++i) {
    threads.emplace_back(
        [&, i] { StreamLoop(common, *stub, *cops, stop, totals[i]); });
  }

  // Bounds the client's memory if the server stalls: at most ~10 s of
  // requests in flight.
  UnaryTracker tracker(std::max<int64_t>(64, static_cast<int64_t>(rate * 10)));
  std::thread pacer([&] {
    if (rate <= 0) return;
    const auto period = std::chrono::duration<double>(1.0 / rate);
    for (int64_t i = 0;; ++i) {
      const Clock::time_point slot =
          start + std::chrono::duration_cast<Clock::duration>(period * i);
      if (slot >= stop) break;
      std::this_thread::sleep_until(slot);
      if (Clock::now() > slot + std::chrono::milliseconds(5)) {
        ++report.unary_late;
      }
      if (!tracker.TryStart()) {
        ++report.unary_skipped;
        continue;
      }
      ++report.unary_sent;
      if (i % 2 == 0) {
        FireUnary<v1::EstimateComplexityRequest,
                  v1::EstimateComplexityResponse>(
            common, tracker, "estimate", unary.estimates[(i / 2) % 64],
            [&](auto... a) { stub->async()->EstimateComplexity(a...); });
      } else {
        FireUnary<v1::SolveOptimalRequest, v1::SolveOptimalResponse>(
            common, tracker, "solve", unary.solve,
            [&](auto... a) { stub->async()->SolveOptimal(a...); });
      }
    }
  });

  std::thread sampler([&] {
    if (!probe) return;
    report.rss_source = probe->Source();
    for (int i = 0;; ++i) {
      const Clock::time_point at = start + std::chrono::seconds(i);
      if (at > stop) break;
      std::this_thread::sleep_until(at);
      absl::StatusOr<double> rss = probe->Read();
      if (!rss.ok()) {
        report.rss_error = std::string(rss.status().message());
        break;
      }
      report.rss_bytes.push_back(*rss);
    }
  });

  for (std::thread& t : threads) t.join();
  pacer.join();
  report.kinds = tracker.Wait();
  report.elapsed_seconds = MsSince(start) / 1000;
  sampler.join();
  if (probe && report.rss_error.empty()) {
    if (absl::StatusOr<double> rss = probe->Read(); rss.ok()) {
      report.rss_idle_bytes = *rss;
    }
  }
  for (const StreamTotals& t : totals) {
    report.kinds["cops"].Merge(t.cops);
    report.kinds["cops_first_result"].Merge(t.first);
    report.streams_completed += t.completed;
    report.results += t.results;
  }
  const bool growing = JudgeRss(report.rss_bytes).growing;
  const bool failed = report.errors_total() > 0;
  if (Jsonl()) {
    if (!PrintJsonLine(ReportMessage(report))) return kExitFailure;
  } else {
    std::fputs(RenderText(report).c_str(), stdout);
  }
  return failed || growing ? kExitFailure : kExitOk;
}

}  // namespace

void AddLoadtestCommand(CommandLine& line) {
  Command& command = line.Add(
      "loadtest",
      "Load a server for --duration: --streams COPS streams, --unary_rate "
      "requests/s; reports throughput, latency, errors, the server's RSS "
      "(--server_pid or --metrics_url)");
  LoadtestFlags* flags = command.Runs(RunLoadtest);
  AddAutomatonFlags(command, &flags->automaton);
  AddEstimatorFlags(command, &flags->estimator);
  AddBudgetFlags(command, &flags->budget, /*with_k=*/true);
  command.Group("Load");
  AddCopsModeFlag(command, &flags->mode);
  command.Integer("streams", &flags->streams, 0,
                  "Concurrent COPS streams (default 8)");
  command.Number("unary_rate", &flags->unary_rate, 0.0,
                 "Unary requests per second (default 0)");
  command.Duration("duration", &flags->duration,
                   "How long new requests are started, e.g. 60s (default "
                   "10s)");
  command.Integer("server_pid", &flags->server_pid, 1,
                  "Sample this local process's RSS (/proc/PID/status)");
  command.Text("metrics_url", &flags->metrics_url,
               "Sample RSS from the server's Prometheus endpoint, "
               "HOST:PORT[/metrics]");
}

}  // namespace kplan::client

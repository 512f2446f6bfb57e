// Fuzzes the kplan.v1.Planner service at its RPC boundary: the first byte
// picks the RPC, the rest is parsed as that RPC's request message (inputs
// that do not parse are skipped) and sent through gRPC, in process, to the
// real PlannerService with small caps and small synthetic CTM tables. Each
// call has a 500 ms deadline, streams are read to the end, and the input
// finishes only once the handler has returned, so a handler that ignores
// its deadline shows up as a libFuzzer timeout.
//
// Besides crashes, leaks and UB it checks what the API promises: the status
// is one of the codes the API documents for a request (OK,
// INVALID_ARGUMENT, RESOURCE_EXHAUSTED, DEADLINE_EXCEEDED), never an
// escaped exception (UNKNOWN) or an internal error, and not OK only with a
// message of at most kMaxStatusMessageBytes; a stream that ends OK ends
// with exactly one Summary (Cops, Plan) or ScapResult; results respect the
// caps and their order (ranks count up, COPS exact in non-decreasing
// complexity, Plan in non-increasing objective); no response is above the
// response cap.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/complexity/ctm_table_set.h"
#include "fuzz/fuzz_input.h"
#include "google/protobuf/stubs/logging.h"
#include "grpcpp/grpcpp.h"
#include "kplan/v1/planner.grpc.pb.h"
#include "server/metrics.h"
#include "server/planner_service.h"
#include "server/request_log.h"
#include "server/server_state.h"
#include "spdlog/spdlog.h"
#include "support/test_tables.h"

namespace kplan::fuzz {
namespace {

constexpr auto kDeadline = std::chrono::milliseconds(500);

// KPLAN_FUZZ_VERBOSE=1: print every call's status and solutions (to check
// seeds and read findings).
bool Verbose() {
  static const bool verbose = std::getenv("KPLAN_FUZZ_VERBOSE") != nullptr;
  return verbose;
}

// Small caps: every search, DP and admissible-set build stays cheap, so a
// slow or large input points at a missing check rather than honest work.
constexpr server::ServerLimits kFuzzLimits{
    .max_batch_sequences = 64,
    .max_sequence_length = 256,
    .max_message_bytes = 1 << 20,
    .max_automaton_size = int64_t{1} << 14,
    .max_results = 50,
    .max_nodes = 20000,
    .max_memory_bytes = int64_t{64} << 20,
    .max_concurrent_searches = 2,
    .max_server_memory_bytes = int64_t{512} << 20,
    .max_response_bytes = int64_t{1} << 20,
};

server::CacheSizes FuzzCaches() {
  server::CacheSizes caches;
  caches.dp_bytes = size_t{4} << 20;
  caches.complexity_bytes = size_t{8} << 20;
  caches.arena_pool_bytes = size_t{8} << 20;
  caches.arena_pool_release = std::chrono::milliseconds(1000);
  return caches;
}

// Forwards every RPC to the PlannerService and counts the handlers still
// running, so an input can wait for its handler even after the client's
// deadline gave up on it. An exception escaping a handler is a finding
// (gRPC would turn it into UNKNOWN).
class TrackingService final : public v1::Planner::Service {
 public:
  explicit TrackingService(server::PlannerService* inner) : inner_(inner) {}

  grpc::Status EstimateComplexity(
      grpc::ServerContext* context,
      const v1::EstimateComplexityRequest* request,
      v1::EstimateComplexityResponse* response) override {
    return Track(
        [&] { return inner_->EstimateComplexity(context, request, response); });
  }
  grpc::Status ListTables(grpc::ServerContext* context,
                          const v1::ListTablesRequest* request,
                          v1::ListTablesResponse* response) override {
    return Track(
        [&] { return inner_->ListTables(context, request, response); });
  }
  grpc::Status GetServerInfo(grpc::ServerContext* context,
                             const v1::GetServerInfoRequest* request,
                             v1::GetServerInfoResponse* response) override {
    return Track(
        [&] { return inner_->GetServerInfo(context, request, response); });
  }
  grpc::Status SolveOptimal(grpc::ServerContext* context,
                            const v1::SolveOptimalRequest* request,
                            v1::SolveOptimalResponse* response) override {
    return Track(
        [&] { return inner_->SolveOptimal(context, request, response); });
  }
  grpc::Status Cops(grpc::ServerContext* context,
                    const v1::CopsRequest* request,
                    grpc::ServerWriter<v1::CopsResponse>* writer) override {
    return Track([&] { return inner_->Cops(context, request, writer); });
  }
  grpc::Status Scap(grpc::ServerContext* context,
                    const v1::ScapRequest* request,
                    grpc::ServerWriter<v1::ScapResponse>* writer) override {
    return Track([&] { return inner_->Scap(context, request, writer); });
  }
  grpc::Status Plan(grpc::ServerContext* context,
                    const v1::PlanRequest* request,
                    grpc::ServerWriter<v1::PlanResponse>* writer) override {
    return Track([&] { return inner_->Plan(context, request, writer); });
  }

  // Blocks until no handler runs.
  void WaitIdle() {
    std::unique_lock<std::mutex> lock(mu_);
    idle_.wait(lock, [this] { return running_ == 0; });
  }

 private:
  template <typename Handler>
  grpc::Status Track(Handler handler) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++running_;
    }
    grpc::Status status;
    try {
      status = handler();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "exception escaped a handler: %s\n", e.what());
      std::abort();
    } catch (...) {
      std::fprintf(stderr, "non-standard exception escaped a handler\n");
      std::abort();
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      --running_;
    }
    idle_.notify_all();
    return status;
  }

  server::PlannerService* inner_;
  std::mutex mu_;
  std::condition_variable idle_;
  int running_ = 0;  // guarded by mu_
};

// The service, its in-process gRPC server and a stub, built on first use
// and never destroyed (gRPC's threads run until the process exits).
struct Fixture {
  Fixture() : limits(kFuzzLimits) {
    spdlog::set_level(spdlog::level::off);  // one log line per request
    // Parsing mutated bytes logs every string that is not UTF-8.
    google::protobuf::SetLogHandler(nullptr);
    FUZZ_CHECK_OK(tables.Add(testing::MakeTestTable(2, 10, 21, 0, "syn-b2")));
    FUZZ_CHECK_OK(tables.Add(testing::MakeTestTable(4, 8, 22, 9, "syn-b4")));
    // Covers the 5-, 8- and 9-action grids.
    FUZZ_CHECK_OK(tables.Add(testing::MakeTestTable(9, 6, 23, 7, "syn-b9")));
    service = std::make_unique<server::PlannerService>(&tables, limits,
                                                       FuzzCaches(), &metrics);
    tracking = std::make_unique<TrackingService>(service.get());
    grpc::ServerBuilder builder;
    builder.SetMaxReceiveMessageSize(limits.max_message_bytes);
    builder.RegisterService(tracking.get());
    server = builder.BuildAndStart();
    FUZZ_CHECK(server != nullptr);
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(-1);  // the server's cap is under test
    stub = v1::Planner::NewStub(server->InProcessChannel(args));
  }

  const server::ServerLimits limits;
  CtmTableSet tables;
  server::Metrics metrics;
  std::unique_ptr<server::PlannerService> service;
  std::unique_ptr<TrackingService> tracking;
  std::unique_ptr<grpc::Server> server;
  std::unique_ptr<v1::Planner::Stub> stub;
};

Fixture& GetFixture() {
  static Fixture* fixture = new Fixture();
  return *fixture;
}

void SetDeadline(grpc::ClientContext& context) {
  context.set_deadline(std::chrono::system_clock::now() + kDeadline);
}

void CheckStatus(const grpc::Status& status) {
  switch (status.error_code()) {
    case grpc::StatusCode::OK:
      return;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      if (status.error_message().empty() ||
          status.error_message().size() > server::kMaxStatusMessageBytes) {
        std::fprintf(stderr, "status %d with a message of %zu bytes\n",
                     static_cast<int>(status.error_code()),
                     status.error_message().size());
        std::abort();
      }
      return;
    default:
      std::fprintf(stderr, "unexpected status %d: %s\n",
                   static_cast<int>(status.error_code()),
                   status.error_message().c_str());
      std::abort();
  }
}

void CheckSize(const google::protobuf::Message& response,
               const server::ServerLimits& limits) {
  if (static_cast<int64_t>(response.ByteSizeLong()) >
      limits.max_response_bytes) {
    std::fprintf(stderr, "response of %zu bytes above the %lld-byte cap\n",
                 response.ByteSizeLong(),
                 static_cast<long long>(limits.max_response_bytes));
    std::abort();
  }
}

// The size of the reward sums a search computes: the largest |reward| of
// an inline automaton (1 for grids) times the T + 1 steps. Objectives are
// exact only to rounding at that scale: with rewards of 1e224 and 1 in one
// automaton the small ones vanish from every sum, so the order check allows
// for it (as the automaton_spec target skips its numeric checks then).
double RewardScale(const v1::Automaton& automaton) {
  double largest = 1;
  int64_t steps = 1;
  if (automaton.has_inline_()) {
    const v1::InlineAutomaton& m = automaton.inline_();
    for (const v1::RewardLayer& layer : m.reward()) {
      for (double r : layer.values()) largest = std::max(largest, std::fabs(r));
    }
    steps = int64_t{m.horizon()} + 1;
  } else if (automaton.grid().has_horizon()) {
    steps = int64_t{automaton.grid().horizon()} + 1;
  }
  return largest * static_cast<double>(std::max<int64_t>(steps, 1));
}

// Events of a Cops or Plan stream: solutions ranked 1, 2, ... in the
// promised order, at most the k asked for, then one Summary, last.
// `reward_scale` > 0 checks Plan's non-increasing objective, to 1e-9 of it.
template <typename Response>
void CheckSearchStream(const std::vector<Response>& events,
                       const grpc::Status& status, int64_t max_results,
                       bool increasing_complexity, double reward_scale) {
  int64_t solutions = 0;
  int summaries = 0;
  const v1::Solution* previous = nullptr;
  for (const Response& event : events) {
    FUZZ_CHECK(summaries == 0);  // nothing after the Summary
    if (event.has_summary()) {
      ++summaries;
    } else if (event.has_solution()) {
      const v1::Solution& s = event.solution();
      if (Verbose()) {
        std::fprintf(stderr,
                     "solution %lld: %s reward %.17g complexity %.17g "
                     "objective %.17g\n",
                     static_cast<long long>(s.rank()), s.digits().c_str(),
                     s.reward(), s.complexity(), s.objective());
      }
      FUZZ_CHECK(s.rank() == ++solutions);
      FUZZ_CHECK(s.digits().size() == static_cast<size_t>(s.actions_size()));
      FUZZ_CHECK(s.states_size() == s.actions_size() + 1);
      if (previous != nullptr && increasing_complexity) {
        FUZZ_CHECK(s.complexity() >= previous->complexity() ||
                   Near(s.complexity(), previous->complexity()));
      }
      if (previous != nullptr && reward_scale > 0) {
        FUZZ_CHECK(s.objective() <= previous->objective() ||
                   s.objective() - previous->objective() <=
                       1e-9 * std::max(reward_scale,
                                       std::fabs(previous->objective())));
      }
      previous = &s;
    }
  }
  FUZZ_CHECK(solutions <= max_results);
  if (status.ok()) FUZZ_CHECK(summaries == 1);
}

template <typename Reader, typename Response>
grpc::Status Drain(Reader& reader, std::vector<Response>& events,
                   const server::ServerLimits& limits) {
  Response event;
  while (reader->Read(&event)) {
    CheckSize(event, limits);
    events.push_back(std::move(event));
    event.Clear();
  }
  return reader->Finish();
}

int64_t MaxResults(const v1::SearchBudget& budget,
                   const server::ServerLimits& limits) {
  return budget.has_max_results() ? budget.max_results() : limits.max_results;
}

template <typename Request>
bool Parse(absl::string_view bytes, Request& request) {
  return request.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()));
}

void CallRpc(FuzzInput& in) {
  Fixture& f = GetFixture();
  const uint8_t rpc = in.Byte();
  const absl::string_view bytes = in.Rest();
  grpc::ClientContext context;
  SetDeadline(context);
  grpc::Status status;
  switch (rpc % 7) {
    case 0: {
      v1::EstimateComplexityRequest request;
      if (!Parse(bytes, request)) return;
      v1::EstimateComplexityResponse response;
      status = f.stub->EstimateComplexity(&context, request, &response);
      if (status.ok()) {
        FUZZ_CHECK(response.results_size() == request.sequences_size());
        CheckSize(response, f.limits);
      }
      break;
    }
    case 1: {
      v1::ListTablesRequest request;
      if (!Parse(bytes, request)) return;
      v1::ListTablesResponse response;
      status = f.stub->ListTables(&context, request, &response);
      if (status.ok()) {
        FUZZ_CHECK(response.tables_size() == static_cast<int>(f.tables.size()));
      }
      break;
    }
    case 2: {
      v1::GetServerInfoRequest request;
      if (!Parse(bytes, request)) return;
      v1::GetServerInfoResponse response;
      status = f.stub->GetServerInfo(&context, request, &response);
      if (status.ok()) {
        FUZZ_CHECK(response.limits().max_automaton_size() ==
                   f.limits.max_automaton_size);
        FUZZ_CHECK(response.limits().max_nodes() == f.limits.max_nodes);
      }
      break;
    }
    case 3: {
      v1::SolveOptimalRequest request;
      if (!Parse(bytes, request)) return;
      v1::SolveOptimalResponse response;
      status = f.stub->SolveOptimal(&context, request, &response);
      if (status.ok()) CheckSize(response, f.limits);
      break;
    }
    case 4: {
      v1::CopsRequest request;
      if (!Parse(bytes, request)) return;
      std::vector<v1::CopsResponse> events;
      auto reader = f.stub->Cops(&context, request);
      status = Drain(reader, events, f.limits);
      CheckSearchStream(events, status, MaxResults(request.budget(), f.limits),
                        request.mode() == v1::COPS_MODE_EXACT, 0);
      break;
    }
    case 5: {
      v1::ScapRequest request;
      if (!Parse(bytes, request)) return;
      std::vector<v1::ScapResponse> events;
      auto reader = f.stub->Scap(&context, request);
      status = Drain(reader, events, f.limits);
      int results = 0;
      for (const v1::ScapResponse& event : events) {
        FUZZ_CHECK(results == 0);  // nothing after the result
        if (event.has_result()) ++results;
      }
      if (status.ok()) FUZZ_CHECK(results == 1);
      break;
    }
    case 6: {
      v1::PlanRequest request;
      if (!Parse(bytes, request)) return;
      std::vector<v1::PlanResponse> events;
      auto reader = f.stub->Plan(&context, request);
      status = Drain(reader, events, f.limits);
      CheckSearchStream(events, status, MaxResults(request.budget(), f.limits),
                        false, RewardScale(request.automaton()));
      break;
    }
  }
  if (Verbose()) {
    std::fprintf(stderr, "rpc %d: status %d %s\n", rpc % 7,
                 static_cast<int>(status.error_code()),
                 status.error_message().c_str());
  }
  CheckStatus(status);
  f.tracking->WaitIdle();
}

}  // namespace
}  // namespace kplan::fuzz

KPLAN_FUZZ_ENTRY_POINT(CallRpc)

// The findings of "a service you can share", each reproduced against a real
// kplan-server: Scap stops at its deadline and on cancellation and frees its
// slot; Scap caches tell limits one ulp apart; beta * K cannot overflow;
// responses are bounded before work starts; fixed properties of a request
// are INVALID_ARGUMENT before any work and even while every slot is busy;
// unknown enum values are refused; the memory caps fit the server's bound,
// a request whose budget does not fit is refused naming the flag, and so is
// one whose automaton would not fit, before it is built.
#include <signal.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "client/metrics_scrape.h"
#include "core/complexity/bdm.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/rooms.h"
#include "support/sanitized.h"
#include "test_server.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;
using testing::Room;

constexpr double kInf = std::numeric_limits<double>::infinity();

v1::Automaton Corner() {
  v1::Automaton a;
  a.mutable_grid()->set_preset(v1::GRID_PRESET_EVAL2_CORNER);
  a.mutable_grid()->set_actions(v1::GRID_ACTION_SET_FOUR);
  return a;
}

v1::Estimator B4() {
  v1::Estimator e;
  e.set_table("syn-b4");
  return e;
}

double Metric(testing::TestServer& server, const std::string& series) {
  auto body =
      client::HttpGet("127.0.0.1", server.process().metrics_port(), "/metrics");
  if (!body.ok()) return -1;
  return client::FindSample(*body, series).value_or(-1);
}

// Waits (polling the server's own gauge, at most `limit`) until no search
// runs; returns how long that took after `since`.
absl::Duration UntilIdle(testing::TestServer& server, absl::Time since,
                         absl::Duration limit = absl::Seconds(10)) {
  while (Metric(server, "kplan_active_searches") != 0 &&
         absl::Now() - since < limit) {
    std::this_thread::yield();
  }
  return absl::Now() - since;
}

// The server process's peak resident memory (VmHWM), in bytes.
int64_t PeakRss(testing::TestServer& server) {
  std::ifstream in(absl::StrCat("/proc/", server.process().pid(), "/status"));
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      int64_t kib = 0;
      in >> kib;
      return kib * 1024;
    }
  }
  return -1;
}

// Waits (polling the gauge, at most 10 s) until one search runs.
bool UntilActive(testing::TestServer& server) {
  const absl::Time start = absl::Now();
  while (Metric(server, "kplan_active_searches") != 1 &&
         absl::Now() - start < absl::Seconds(10)) {
    std::this_thread::yield();
  }
  return Metric(server, "kplan_active_searches") == 1;
}

struct ScapRun {
  grpc::Status status;
  v1::ScapResult result;
  int progress = 0;
};

ScapRun RunScap(testing::TestServer& server, const v1::ScapRequest& request,
                int timeout_ms = 60000) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(timeout_ms));
  auto reader = server.stub().Scap(&context, request);
  ScapRun run;
  v1::ScapResponse event;
  while (reader->Read(&event)) {
    if (event.has_result()) run.result = event.result();
    if (event.has_progress()) ++run.progress;
  }
  run.status = reader->Finish();
  return run;
}

// Finding 1: the appendix's search over all of A^12 (margin +inf) used to
// run past its deadline to 7 GB; now the deadline stops it and frees its
// slot, and client cancellation does too.
v1::ScapRequest Runaway() {
  v1::ScapRequest request;
  *request.mutable_automaton() = Corner();
  *request.mutable_estimator() = B4();
  request.set_stage_length(12);
  request.mutable_hard()->add_limits(30);
  request.mutable_hard()->set_method(v1::ADMISSIBLE_METHOD_SEARCH);
  request.mutable_hard()->set_margin(kInf);
  return request;
}

TEST(BoundedRequestTest, ScapStopsAtItsDeadline) {
  testing::TestServer server(
      {"--max_concurrent_searches=1", "--max_memory_bytes=268435456"});
  ASSERT_TRUE(server.ok());
  const absl::Time start = absl::Now();
  ScapRun run = RunScap(server, Runaway(), /*timeout_ms=*/500);
  EXPECT_EQ(run.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED)
      << run.status.error_message();
  // Generous: the work stops within a poll interval of the deadline; before,
  // it ran on for tens of seconds.
  EXPECT_LT(UntilIdle(server, start), absl::Seconds(3));
  // Its memory stayed within its budget (256 MiB) over the server's
  // baseline (tables, gRPC); before, it grew past 7 GB. Sanitizers' shadow
  // memory and quarantine make RSS meaningless there.
  if (!testing::kSanitized) {
    EXPECT_LT(PeakRss(server), int64_t{640} << 20);
  }
  // The one slot is free again: the same kind of request is admitted.
  v1::ScapRequest small;
  *small.mutable_automaton() = Room(6);
  *small.mutable_estimator() = B4();
  small.set_stage_length(4);
  small.mutable_hard()->add_limits(kInf);
  EXPECT_TRUE(RunScap(server, small).status.ok());
}

TEST(BoundedRequestTest, ScapStopsWhenTheClientCancels) {
  testing::TestServer server({"--max_concurrent_searches=1"});
  ASSERT_TRUE(server.ok());
  grpc::ClientContext context;
  auto reader = server.stub().Scap(&context, Runaway());
  // Wait until the server runs it (the gauge), then cancel.
  ASSERT_TRUE(UntilActive(server));
  const absl::Time cancelled = absl::Now();
  context.TryCancel();
  v1::ScapResponse event;
  while (reader->Read(&event)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_LT(UntilIdle(server, cancelled), absl::Seconds(3));
}

// SIGTERM used to leave such a Scap running 20 s later; now the drain's end
// cancels it and the server exits on its own (status 0, not the watchdog).
TEST(BoundedRequestTest, ScapEndsWithTheServersDrain) {
  testing::TestServer server({"--drain_seconds=0.5"});
  ASSERT_TRUE(server.ok());
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::seconds(120));
  auto reader = server.stub().Scap(&context, Runaway());
  ASSERT_TRUE(UntilActive(server));
  const absl::Time signalled = absl::Now();
  EXPECT_EQ(server.process().Stop(SIGTERM), 0) << server.process().Log();
  // drain + the watchdog's 2 s + signal delivery and teardown.
  EXPECT_LT(absl::Now() - signalled, absl::Seconds(0.5 + 3));
  v1::ScapResponse event;
  while (reader->Read(&event)) {
  }
  EXPECT_FALSE(reader->Finish().ok());
}

// Finding 2: cache keys formatted limits with six significant digits, so a
// limit one ulp below a class's complexity got the answer cached for it.
TEST(BoundedRequestTest, ScapLimitsOneUlpApartGetTheirOwnAnswers) {
  testing::TestServer server;
  ASSERT_TRUE(server.ok());
  // K of the constant stage under the server's default configuration for
  // syn-b4 (recursive, block = the table's 8, min length 2).
  auto estimator = BdmEstimator::Create(
      server.b4(), BdmConfig{Partition::kRecursive, 8, 2, 1});
  ASSERT_TRUE(estimator.ok());
  const std::vector<Symbol> zeros(8, 0);
  const double v = estimator->EstimateUnchecked(zeros);
  auto admitted = [&](double limit) {
    v1::ScapRequest request;
    *request.mutable_automaton() = Room(6);
    *request.mutable_estimator() = B4();
    request.set_stage_length(8);
    request.mutable_hard()->add_limits(limit);
    ScapRun run = RunScap(server, request);
    EXPECT_TRUE(run.status.ok()) << run.status.error_message();
    return run.result.admissible_sequences_size() > 0
               ? run.result.admissible_sequences(0)
               : -1;
  };
  const int64_t at = admitted(v);
  const int64_t below = admitted(std::nextafter(v, 0.0));
  EXPECT_GE(at, 4) << "the 4 constant stages have K = V";
  EXPECT_LT(below, at) << "a limit one ulp below V must not admit them";
  EXPECT_EQ(admitted(v), at) << "and the first answer is still right";
}

// Finding 3: beta * K overflowed to -inf objectives (Plan) and to
// "infeasible" (soft Scap).
TEST(BoundedRequestTest, OverflowingBetaIsInvalid) {
  testing::TestServer server;
  ASSERT_TRUE(server.ok());
  v1::PlanRequest plan;
  *plan.mutable_automaton() = Room(5);
  *plan.mutable_estimator() = B4();
  plan.set_beta(1e308);
  grpc::ClientContext context;
  auto reader = server.stub().Plan(&context, plan);
  v1::PlanResponse event;
  int events = 0;
  while (reader->Read(&event)) ++events;
  grpc::Status status = reader->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("beta"));
  EXPECT_EQ(events, 0);

  v1::ScapRequest soft;
  *soft.mutable_automaton() = Room(6);
  *soft.mutable_estimator() = B4();
  soft.set_stage_length(5);
  soft.mutable_soft()->add_betas(1e306);
  ScapRun refused = RunScap(server, soft);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.status.error_message(), HasSubstr("soft.betas[0]"));
  // A large beta that fits still has a plan: soft problems always do.
  soft.mutable_soft()->set_betas(0, 1e200);
  ScapRun big = RunScap(server, soft);
  ASSERT_TRUE(big.status.ok()) << big.status.error_message();
  ASSERT_EQ(big.result.plans_size(), 1);
  EXPECT_TRUE(big.result.plans(0).feasible());
  EXPECT_TRUE(std::isfinite(big.result.plans(0).objective()));
}

// Finding 4: 20,000 start states made a 60 KB request a 42 MB response.
TEST(BoundedRequestTest, ResponsesAreBoundedBeforeWork) {
  testing::TestServer server({"--max_response_bytes=1000000"});
  ASSERT_TRUE(server.ok());
  v1::ScapRequest request;
  *request.mutable_automaton() = Corner();
  *request.mutable_estimator() = B4();
  request.set_stage_length(6);
  request.mutable_hard()->add_limits(kInf);
  for (int i = 0; i < 20000; ++i) request.add_start_states(i % 3600);
  ScapRun run = RunScap(server, request);
  EXPECT_EQ(run.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(run.status.error_message(), HasSubstr("start_states"));
  EXPECT_THAT(run.status.error_message(), HasSubstr("--max_response_bytes"));
  EXPECT_EQ(run.progress, 0) << "refused before the first stage";
  // Names come once, in the result, unless asked for in every plan.
  request.clear_start_states();
  request.add_start_states(0);
  ScapRun one = RunScap(server, request);
  ASSERT_TRUE(one.status.ok()) << one.status.error_message();
  EXPECT_EQ(one.result.action_names_size(), 4);
  EXPECT_EQ(one.result.plans(0).action_names_size(), 0);
  request.set_include_action_names(true);
  ScapRun named = RunScap(server, request);
  ASSERT_TRUE(named.status.ok());
  EXPECT_EQ(named.result.plans(0).action_names_size(),
            named.result.plans(0).actions_size());
}

TEST(BoundedRequestTest, ComplexityBlocksAreBoundedBeforeWork) {
  testing::TestServer server({"--max_response_bytes=4096"});
  ASSERT_TRUE(server.ok());
  v1::EstimateComplexityRequest request;
  *request.mutable_estimator() = B4();
  request.add_sequences(std::string(2000, '1'));
  request.set_include_blocks(true);
  v1::EstimateComplexityResponse response;
  grpc::ClientContext context;
  grpc::Status status =
      server.stub().EstimateComplexity(&context, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("include_blocks"));
  request.set_include_blocks(false);
  grpc::ClientContext plain;
  EXPECT_TRUE(
      server.stub().EstimateComplexity(&plain, request, &response).ok());
}

// Finding 5: stage_length 14..16 passed the 1..16 check and cost seconds and
// hundreds of MB before failing; and a busy server answered invalid
// requests with "busy".
TEST(BoundedRequestTest, FixedPropertiesAreInvalidBeforeAnyWork) {
  testing::TestServer server({"--max_concurrent_searches=1"});
  ASSERT_TRUE(server.ok());
  v1::ScapRequest request;
  *request.mutable_automaton() = Corner();
  *request.mutable_estimator() = B4();
  request.set_stage_length(16);
  request.mutable_hard()->add_limits(40);
  ScapRun run = RunScap(server, request);
  EXPECT_EQ(run.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(run.status.error_message(), HasSubstr("stage_length 16"));
  EXPECT_EQ(run.progress, 0);

  // Hold the only slot with a long search, then send invalid requests.
  grpc::ClientContext busy;
  v1::CopsRequest cops;
  *cops.mutable_automaton() = Room(60);
  *cops.mutable_estimator() = B4();
  // Paper mode streams solutions fast: once the unread stream fills the
  // flow-control window the search waits in Write, holding its slot.
  cops.set_mode(v1::COPS_MODE_PAPER);
  cops.mutable_budget()->set_max_results(100000);
  cops.set_progress_interval_ms(10);
  auto reader = server.stub().Cops(&busy, cops);
  v1::CopsResponse event;
  ASSERT_TRUE(reader->Read(&event));  // it runs
  ScapRun invalid = RunScap(server, request);
  EXPECT_EQ(invalid.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
      << invalid.status.error_message();
  request.set_stage_length(4);
  ScapRun refused = RunScap(server, request);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(refused.status.error_message(),
              HasSubstr("--max_concurrent_searches"));
  busy.TryCancel();
  while (reader->Read(&event)) {
  }
  reader->Finish();
}

// Finding 7: ScapHard.method = 99 played as enumerate.
TEST(BoundedRequestTest, UnknownScapMethodIsInvalid) {
  testing::TestServer server;
  ASSERT_TRUE(server.ok());
  v1::ScapRequest request;
  *request.mutable_automaton() = Room(6);
  *request.mutable_estimator() = B4();
  request.set_stage_length(4);
  request.mutable_hard()->add_limits(20);
  request.mutable_hard()->set_method(static_cast<v1::AdmissibleMethod>(99));
  ScapRun run = RunScap(server, request);
  EXPECT_EQ(run.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(run.status.error_message(), HasSubstr("hard.method"));
  EXPECT_THAT(run.status.error_message(), HasSubstr("99"));
}

// Finding 9: 8 searches x 4 GiB did not fit a 24 GiB machine. The defaults
// now derive from the server's bound; a budget that does not fit beside
// the running ones is refused naming the flag.
TEST(BoundedRequestTest, DefaultCapsFitTheServerBound) {
  testing::TestServer server;
  ASSERT_TRUE(server.ok());
  grpc::ClientContext context;
  v1::GetServerInfoResponse info;
  ASSERT_TRUE(server.stub()
                  .GetServerInfo(&context, v1::GetServerInfoRequest(), &info)
                  .ok());
  const v1::ServerLimits& l = info.limits();
  ASSERT_GT(l.max_server_memory_bytes(), 0);
  // Caches and pool: 256 MiB + 512 MiB + 256 MiB by default.
  EXPECT_LE(
      l.max_concurrent_searches() * l.max_memory_bytes() + (int64_t{1} << 30),
      l.max_server_memory_bytes());
}

// 1 GiB of caches and pool + 300 MB for requests, 200 MB per request.
std::vector<std::string> ThreeHundredMegabytesForRequests() {
  const int64_t bound = (int64_t{1} << 30) + 300'000'000;
  return {absl::StrCat("--max_server_memory_bytes=", bound),
          "--max_memory_bytes=200000000"};
}

// A search that holds a 200 MB budget while it runs (paper mode: see
// FixedPropertiesAreInvalidBeforeAnyWork).
v1::CopsRequest SearchHolding200Megabytes() {
  v1::CopsRequest cops;
  *cops.mutable_automaton() = Room(60);
  *cops.mutable_estimator() = B4();
  cops.set_mode(v1::COPS_MODE_PAPER);
  cops.mutable_budget()->set_max_results(100000);
  cops.mutable_budget()->set_max_memory_bytes(200'000'000);
  cops.set_progress_interval_ms(10);
  return cops;
}

TEST(BoundedRequestTest, BudgetBeyondTheServerBoundIsRefused) {
  testing::TestServer server(ThreeHundredMegabytesForRequests());
  ASSERT_TRUE(server.ok());
  grpc::ClientContext first;
  v1::CopsRequest cops = SearchHolding200Megabytes();
  auto reader = server.stub().Cops(&first, cops);
  v1::CopsResponse event;
  ASSERT_TRUE(reader->Read(&event));  // admitted and running
  grpc::ClientContext second;
  auto other = server.stub().Cops(&second, cops);
  while (other->Read(&event)) {
  }
  grpc::Status refused = other->Finish();
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(refused.error_message(), HasSubstr("--max_server_memory_bytes"));
  // A smaller budget fits beside it.
  cops.mutable_budget()->set_max_memory_bytes(10'000'000);
  cops.mutable_budget()->set_max_results(1);
  cops.set_mode(v1::COPS_MODE_PAPER);
  *cops.mutable_automaton() = Room(5);
  grpc::ClientContext third;
  auto small = server.stub().Cops(&third, cops);
  while (small->Read(&event)) {
  }
  EXPECT_TRUE(small->Finish().ok());
  first.TryCancel();
  while (reader->Read(&event)) {
  }
  reader->Finish();
}

// Finding 12: a grid world named by a few bytes (EVAL1, size 2048) was
// built, 205 MB of tables, before the request was admitted and refused, so
// concurrent small requests could take the server past its bound. The build
// is now reserved from the server's memory first: refused before anything
// is built when no request could hold it, or while the memory is in use.
grpc::Status SolveOptimal(testing::TestServer& server, int size) {
  v1::SolveOptimalRequest request;
  *request.mutable_automaton() = Room(size);
  v1::SolveOptimalResponse response;
  grpc::ClientContext context;
  return server.stub().SolveOptimal(&context, request, &response);
}

TEST(BoundedRequestTest, RoomsAreReservedBeforeTheyAreBuilt) {
  testing::TestServer server(ThreeHundredMegabytesForRequests());
  ASSERT_TRUE(server.ok());
  const int64_t peak_before = PeakRss(server);
  // 2048^2 cells x 4 actions x 12 bytes, + 1 per cell: 205.5 MB.
  grpc::Status too_big = SolveOptimal(server, 2048);
  EXPECT_EQ(too_big.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(too_big.error_message(), HasSubstr("building this automaton"));
  EXPECT_THAT(too_big.error_message(), HasSubstr("--max_memory_bytes"));
  if (!testing::kSanitized) {
    EXPECT_LT(PeakRss(server) - peak_before, 50'000'000);  // not built
  }

  // 1500^2 cells: 110 MB, which fits a request but not beside a running
  // search holding 200 of the 300 MB.
  grpc::ClientContext first;
  v1::CopsRequest cops = SearchHolding200Megabytes();
  auto reader = server.stub().Cops(&first, cops);
  v1::CopsResponse event;
  ASSERT_TRUE(reader->Read(&event));  // admitted and running
  grpc::Status busy = SolveOptimal(server, 1500);
  EXPECT_EQ(busy.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(busy.error_message(), HasSubstr("building this automaton"));
  EXPECT_THAT(busy.error_message(), HasSubstr("--max_server_memory_bytes"));
  first.TryCancel();
  while (reader->Read(&event)) {
  }
  reader->Finish();
  // Once the cancelled search has let its memory go, the room is built: its
  // dynamic programming over the default horizon is what no request can
  // hold. (Refusals build nothing, so retrying until then is cheap.)
  grpc::Status after = SolveOptimal(server, 1500);
  const absl::Time cancelled = absl::Now();
  while (after.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED &&
         absl::Now() - cancelled < absl::Seconds(10)) {
    after = SolveOptimal(server, 1500);
  }
  EXPECT_EQ(after.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(after.error_message(), HasSubstr("dynamic programming"));
}

}  // namespace
}  // namespace kplan

// Faults against a real kplan-server over loopback: storms of cancelled and
// expired searches, a client that stops reading, SIGTERM with open streams,
// and requests above the server's caps. Synchronization is by stream events
// and by polling observable conditions (metrics, /proc) with deadlines.
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/metrics_scrape.h"
#include "client/rss_probe.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/rooms.h"
#include "support/sanitized.h"
#include "test_server.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;
using testing::Room;

constexpr int64_t kMiB = int64_t{1} << 20;

using testing::kSanitized;

v1::CopsRequest BigCops(int n, int64_t k, int progress_ms) {
  v1::CopsRequest r;
  *r.mutable_automaton() = Room(n);
  r.mutable_estimator()->set_table("syn-b4");
  r.mutable_estimator()->set_block(8);
  r.set_mode(v1::COPS_MODE_EXACT);
  r.mutable_budget()->set_max_results(k);
  r.set_progress_interval_ms(progress_ms);
  return r;
}

std::chrono::system_clock::time_point In(absl::Duration d) {
  return std::chrono::system_clock::now() + absl::ToChronoMilliseconds(d);
}

// Polls `condition` every 10 ms until it holds or `timeout` passes.
bool WaitFor(const std::function<bool()>& condition, absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  while (!condition()) {
    if (absl::Now() > deadline) return false;
    absl::SleepFor(absl::Milliseconds(10));
  }
  return true;
}

// VmRSS of a process in bytes, -1 if unreadable.
int64_t RssBytes(pid_t pid) {
  absl::StatusOr<double> rss = client::RssProbe::ForPid(pid).Read();
  return rss.ok() ? static_cast<int64_t>(*rss) : -1;
}

// The value of `series` on the server's metrics endpoint, -1 if unreadable.
double Metric(testing::TestServer& server, const std::string& series) {
  absl::StatusOr<std::string> body =
      client::HttpGet("127.0.0.1", server.process().metrics_port(), "/metrics");
  if (!body.ok()) return -1;
  return client::FindSample(*body, series).value_or(-1);
}

double ActiveSearches(testing::TestServer& server) {
  return Metric(server, "kplan_active_searches");
}

// A small search that must succeed: the server still works.
grpc::Status SmallCops(testing::TestServer& server, int* solutions) {
  v1::CopsRequest r = BigCops(6, 5, 500);
  grpc::ClientContext context;
  context.set_deadline(In(absl::Seconds(30)));
  auto reader = server.stub().Cops(&context, r);
  v1::CopsResponse event;
  *solutions = 0;
  while (reader->Read(&event)) *solutions += event.has_solution() ? 1 : 0;
  return reader->Finish();
}

// ---------------------------------------------------------------------------
// Cancellation and deadline storms.

struct StormResult {
  int cancelled = 0;         // streams that ended CANCELLED after TryCancel
  int expired = 0;           // streams that ended DEADLINE_EXCEEDED
  int other = 0;             // anything else (a failure)
  int64_t memory_bytes = 0;  // search memory at cancellation, summed
  absl::Duration free_time;  // last cancellation -> kplan_active_searches 0
};

// `cancels` streams are cancelled once a Progress event shows the search
// holding >= `hold` bytes; `expiries` streams get a 400 ms deadline.
StormResult Storm(testing::TestServer& server, int cancels, int expiries,
                  int64_t hold) {
  StormResult result;
  std::mutex mu;
  absl::Time last_cancel = absl::InfinitePast();
  std::vector<std::thread> threads;
  for (int i = 0; i < cancels + expiries; ++i) {
    const bool cancel = i < cancels;
    threads.emplace_back([&, cancel] {
      const v1::CopsRequest request = BigCops(60, 100000, 20);
      grpc::ClientContext context;
      context.set_deadline(
          In(cancel ? absl::Seconds(120) : absl::Milliseconds(400)));
      auto reader = server.stub().Cops(&context, request);
      v1::CopsResponse event;
      int64_t held = 0;
      while (reader->Read(&event)) {
        if (cancel && event.has_progress() &&
            event.progress().memory_bytes() >= hold) {
          held = event.progress().memory_bytes();
          context.TryCancel();
          break;
        }
      }
      const absl::Time cancelled_at = absl::Now();
      while (reader->Read(&event)) {
      }
      const grpc::StatusCode code = reader->Finish().error_code();
      std::lock_guard<std::mutex> lock(mu);
      result.memory_bytes += held;
      if (cancel && held > 0 && code == grpc::StatusCode::CANCELLED) {
        ++result.cancelled;
        last_cancel = std::max(last_cancel, cancelled_at);
      } else if (!cancel && code == grpc::StatusCode::DEADLINE_EXCEEDED) {
        ++result.expired;
      } else {
        ++result.other;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  // The gauge drops only after a search's memory is freed (the handler
  // holds it for the search's whole life).
  EXPECT_TRUE(
      WaitFor([&] { return ActiveSearches(server) == 0; }, absl::Seconds(30)))
      << "searches still active: " << ActiveSearches(server);
  result.free_time = absl::Now() - last_cancel;
  return result;
}

TEST(FaultTest, CancellationStormFreesSearchesAndMemory) {
  // glibc's dynamic mmap threshold keeps freed 2 MiB search chunks in its
  // per-thread arenas (RSS then wanders by ~100 MiB with no leak); a fixed
  // threshold makes each chunk an mmap returned on free, so the server's
  // RSS tracks live memory and a leaked arena shows at once. No chunk pool
  // either (it would keep up to its size by design; the next test checks
  // that it gives memory back).
  setenv("GLIBC_TUNABLES", "glibc.malloc.mmap_threshold=131072", 0);
  testing::TestServer server(
      {"--max_concurrent_searches=64", "--arena_pool_bytes=0"});
  unsetenv("GLIBC_TUNABLES");
  ASSERT_TRUE(server.ok());
  constexpr int kCancels = 50, kExpiries = 14;
  constexpr int64_t kHold = 2 * kMiB;
  // The warm-up fills the caches and the allocator's free lists; growth is
  // measured from there.
  const StormResult warm = Storm(server, kCancels, kExpiries, kHold);
  ASSERT_EQ(warm.cancelled, kCancels);
  ASSERT_EQ(warm.other, 0);
  const int64_t rss_warm = RssBytes(server.process().pid());
  int64_t held = 0;
  for (int round = 0; round < 3; ++round) {
    const StormResult r = Storm(server, kCancels, kExpiries, kHold);
    EXPECT_EQ(r.cancelled, kCancels);
    EXPECT_EQ(r.expired, kExpiries);
    EXPECT_EQ(r.other, 0);
    // Cancellation is seen within one step (1,024 expansions).
    EXPECT_LT(r.free_time, absl::Seconds(5));
    held += r.memory_bytes;
    std::printf(
        "storm %d: %d cancelled, %d expired, %.1f MiB held, "
        "all freed %.0f ms after the last cancel\n",
        round, r.cancelled, r.expired,
        static_cast<double>(r.memory_bytes) / kMiB,
        absl::ToDoubleMilliseconds(r.free_time));
  }
  const int64_t rss_after = RssBytes(server.process().pid());
  std::printf("server RSS after warm-up %.1f MiB, after 3 storms %.1f MiB\n",
              static_cast<double>(rss_warm) / kMiB,
              static_cast<double>(rss_after) / kMiB);
  // 150 cancelled searches held >= 300 MiB between them: a leak of their
  // arenas would show far above the 32 MiB allowed for allocator noise
  // (measured: under 3 MiB over 20 storms).
  EXPECT_GE(held, 150 * kHold);
  if (!kSanitized) {
    EXPECT_LT(rss_after - rss_warm, 32 * kMiB);
  }
  int solutions = 0;
  const grpc::Status s = SmallCops(server, &solutions);
  EXPECT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(solutions, 5);
}

// Runs eval1(60) COPS until its 96 MiB memory budget stops it (having
// filled about 90 MiB of arena); returns the status, the memory it held.
grpc::Status CopsToMemoryBudget(testing::TestServer& server, int64_t* held) {
  v1::CopsRequest request = BigCops(60, 100000, 1000);
  request.mutable_budget()->set_max_memory_bytes(96 * kMiB);
  grpc::ClientContext context;
  context.set_deadline(In(absl::Seconds(120)));
  auto reader = server.stub().Cops(&context, request);
  v1::CopsResponse event;
  while (reader->Read(&event)) {
    if (event.has_summary()) *held = event.summary().progress().memory_bytes();
  }
  return reader->Finish();
}

// The chunk pool keeps a finished search's arena for the next search, and
// returns what no search needed for a whole release interval.
TEST(FaultTest, IdleSearchMemoryGoesBackToTheSystem) {
  if (kSanitized) GTEST_SKIP() << "RSS is not live memory under sanitizers";
  testing::TestServer server({"--arena_pool_bytes=268435456",
                              "--arena_prefault_bytes=0",
                              "--arena_pool_release_seconds=0.2"});
  ASSERT_TRUE(server.ok());
  const int64_t rss_before = RssBytes(server.process().pid());
  int64_t arena = 0;
  // A budget stop is a normal end of the stream.
  const grpc::Status status = CopsToMemoryBudget(server, &arena);
  EXPECT_TRUE(status.ok()) << status.error_message();
  ASSERT_GE(arena, 64 * kMiB);
  // The gauge shows what the pool keeps (until the next release empties it).
  const double kept = Metric(server, "kplan_arena_pool_bytes");
  EXPECT_GE(kept, 0);
  EXPECT_LE(kept, 256.0 * kMiB);
  EXPECT_TRUE(
      WaitFor([&] { return Metric(server, "kplan_arena_pool_bytes") == 0; },
              absl::Seconds(20)));
  // Within a few release intervals the server is back near where it started
  // (the DP cache and allocator noise stay).
  int64_t rss = 0;
  EXPECT_TRUE(WaitFor(
      [&] {
        rss = RssBytes(server.process().pid());
        return rss - rss_before < 32 * kMiB;
      },
      absl::Seconds(20)))
      << "RSS " << rss / kMiB << " MiB, started at " << rss_before / kMiB
      << " MiB, search used " << arena / kMiB << " MiB";
}

// Memory prefaulted at start-up is kept through idle releases: the pool
// drains down to it and no further.
TEST(FaultTest, PrefaultedSearchMemoryIsKept) {
  if (kSanitized) GTEST_SKIP() << "RSS is not live memory under sanitizers";
  testing::TestServer server({"--arena_pool_bytes=268435456",
                              "--arena_prefault_bytes=67108864",
                              "--arena_pool_release_seconds=0.2"});
  ASSERT_TRUE(server.ok());
  EXPECT_EQ(Metric(server, "kplan_arena_pool_bytes"), 64.0 * kMiB);
  EXPECT_GE(RssBytes(server.process().pid()), 64 * kMiB);
  int64_t held = 0;
  EXPECT_TRUE(CopsToMemoryBudget(server, &held).ok());
  // The search's further chunks go back; the prefaulted 64 MiB stay.
  EXPECT_TRUE(WaitFor(
      [&] { return Metric(server, "kplan_arena_pool_bytes") == 64.0 * kMiB; },
      absl::Seconds(20)));
}

// ---------------------------------------------------------------------------
// A client that stops reading.

TEST(FaultTest, SlowReaderPausesTheSearchInsteadOfBuffering) {
  testing::TestServer server({"--max_results=1000000"});
  ASSERT_TRUE(server.ok());
  const int64_t rss_before = RssBytes(server.process().pid());
  // 705,432 equally rewarded sequences in the 12x12 room: far more results
  // than the transport's windows hold.
  constexpr int64_t kResults = 100000;
  const v1::CopsRequest request = BigCops(12, kResults, 10);
  grpc::ClientContext context;
  context.set_deadline(In(absl::Seconds(120)));
  auto reader = server.stub().Cops(&context, request);
  v1::CopsResponse event;
  int64_t solutions = 0;
  while (solutions == 0 && reader->Read(&event)) {
    solutions += event.has_solution() ? 1 : 0;
  }
  ASSERT_EQ(solutions, 1);

  // Not reading: the search must stall while still alive (no Summary
  // written, handler running), i.e. its node counter stops advancing for
  // 300 ms while kplan_active_searches stays 1.
  const std::string nodes_series =
      "kplan_nodes_expanded_total{method=\"Cops\"}";
  double last = -1;
  absl::Time unchanged_since = absl::Now();
  const bool stalled = WaitFor(
      [&] {
        const double nodes = Metric(server, nodes_series);
        if (nodes != last) {
          last = nodes;
          unchanged_since = absl::Now();
          return false;
        }
        return nodes > 0 && ActiveSearches(server) == 1 &&
               absl::Now() - unchanged_since >= absl::Milliseconds(300);
      },
      absl::Seconds(60));
  ASSERT_TRUE(stalled) << "the search did not pause: nodes " << last
                       << ", active " << ActiveSearches(server);
  const absl::Time stall_seen = absl::Now();
  const int64_t rss_stalled = RssBytes(server.process().pid());
  std::printf("stalled at %.0f nodes; server RSS %.1f -> %.1f MiB\n", last,
              static_cast<double>(rss_before) / kMiB,
              static_cast<double>(rss_stalled) / kMiB);
  if (!kSanitized) {
    // A stalled search holds only the transport's windows, not its
    // results (~150 bytes each as messages).
    EXPECT_LT(rss_stalled - rss_before, 128 * kMiB);
  }

  // Reading again resumes the search: every result arrives, then the
  // Summary, and the Progress events show the pause as a gap in time at a
  // standstill in nodes, well before the search's end.
  double max_gap = 0, prev_elapsed = -1;
  int64_t prev_nodes = -1, found_at_gap = -1;
  bool summary = false;
  while (reader->Read(&event)) {
    if (event.has_solution()) ++solutions;
    if (event.has_progress()) {
      const v1::Progress& p = event.progress();
      if (prev_elapsed >= 0 && p.nodes_expanded() - prev_nodes < 200000 &&
          p.elapsed_seconds() - prev_elapsed > max_gap) {
        max_gap = p.elapsed_seconds() - prev_elapsed;
        found_at_gap = p.solutions();
      }
      prev_elapsed = p.elapsed_seconds();
      prev_nodes = p.nodes_expanded();
    }
    summary = summary || event.has_summary();
  }
  const grpc::Status status = reader->Finish();
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_TRUE(summary);
  EXPECT_EQ(solutions, kResults);
  EXPECT_GE(max_gap, 0.3) << "no pause in the Progress events";
  EXPECT_LT(found_at_gap, kResults / 2);
  std::printf(
      "paused %.2f s after %lld of %lld solutions; stream done %.2f s after "
      "the stall was seen\n",
      max_gap, static_cast<long long>(found_at_gap),
      static_cast<long long>(kResults),
      absl::ToDoubleSeconds(absl::Now() - stall_seen));
}

// ---------------------------------------------------------------------------
// SIGTERM while streams are open.

TEST(FaultTest, SigtermDrainsOpenStreamsAndExitsInTime) {
  constexpr double kDrain = 1.0;
  // Signal delivery to a busy server, cancelling the searches, and exit.
  constexpr double kMargin = 3.0;
  constexpr int kStreams = 16;
  testing::TestServer server({"--max_concurrent_searches=16",
                              absl::StrCat("--drain_seconds=", kDrain)});
  ASSERT_TRUE(server.ok());
  std::mutex mu;
  std::condition_variable cv;
  int started = 0;
  struct Outcome {
    grpc::Status status;
    bool summary = false;
    absl::Time ended;
  };
  std::vector<Outcome> outcomes(kStreams);
  std::vector<std::thread> threads;
  for (int i = 0; i < kStreams; ++i) {
    threads.emplace_back([&, i] {
      // Half long searches the drain must cut off, half shorter ones that
      // may finish inside it.
      const v1::CopsRequest request =
          i % 2 == 0 ? BigCops(30, 100000, 20) : BigCops(12, 60000, 20);
      grpc::ClientContext context;
      context.set_deadline(In(absl::Seconds(60)));
      auto reader = server.stub().Cops(&context, request);
      v1::CopsResponse event;
      bool first = true;
      while (reader->Read(&event)) {
        if (first) {
          first = false;
          std::lock_guard<std::mutex> lock(mu);
          ++started;
          cv.notify_all();
        }
        if (event.has_summary()) outcomes[i].summary = true;
      }
      outcomes[i].status = reader->Finish();
      outcomes[i].ended = absl::Now();
      if (first) {
        std::lock_guard<std::mutex> lock(mu);
        ++started;
        cv.notify_all();
      }
    });
  }
  {
    std::unique_lock<std::mutex> lock(mu);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(60),
                            [&] { return started == kStreams; }));
  }
  const absl::Time signalled = absl::Now();
  const int exit_status = server.process().Stop(SIGTERM);
  const absl::Duration exit_time = absl::Now() - signalled;
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(exit_status, 0) << server.process().Log();
  EXPECT_LT(exit_time, absl::Seconds(kDrain + kMargin));
  int finished = 0, unavailable = 0;
  for (const Outcome& o : outcomes) {
    // Finished within the drain: OK and a Summary. Cut off by it:
    // UNAVAILABLE, the server went away and the request may be retried
    // elsewhere (not CANCELLED: the client did not cancel). Never a hang
    // until the client's own deadline.
    if (o.status.ok()) {
      EXPECT_TRUE(o.summary);
      ++finished;
    } else {
      EXPECT_EQ(o.status.error_code(), grpc::StatusCode::UNAVAILABLE)
          << o.status.error_message();
      ++unavailable;
    }
    EXPECT_LT(o.ended - signalled, absl::Seconds(kDrain + kMargin));
  }
  std::printf(
      "SIGTERM: exit after %.0f ms (drain %.1f s); %d streams "
      "finished OK, %d UNAVAILABLE\n",
      absl::ToDoubleMilliseconds(exit_time), kDrain, finished, unavailable);
}

// ---------------------------------------------------------------------------
// Caps: refused up front or stopped by the budget, never an OOM kill.

class FaultCapsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new testing::TestServer(
        {"--max_concurrent_searches=2", "--max_memory_bytes=67108864",
         "--max_nodes=50000000", "--max_message_bytes=65536"});
  }
  static void TearDownTestSuite() { delete server_; }
  void SetUp() override { ASSERT_TRUE(server_->ok()); }
  void TearDown() override {
    // Still the same process: no cap took the server down.
    int status = 0;
    EXPECT_EQ(waitpid(server_->process().pid(), &status, WNOHANG), 0);
  }

  grpc::Status Run(const v1::CopsRequest& r, v1::Summary* summary = nullptr) {
    grpc::ClientContext context;
    context.set_deadline(In(absl::Seconds(60)));
    auto reader = server_->stub().Cops(&context, r);
    v1::CopsResponse event;
    while (reader->Read(&event)) {
      if (event.has_summary() && summary != nullptr) *summary = event.summary();
    }
    return reader->Finish();
  }

  static testing::TestServer* server_;
};

testing::TestServer* FaultCapsTest::server_ = nullptr;

TEST_F(FaultCapsTest, SearchesAboveTheConcurrencyCapAreRefusedThenServed) {
  // Two searches that hold both slots until cancelled: unread, they stall
  // on flow control with ~20 MiB, inside the memory cap.
  grpc::ClientContext c1, c2;
  const v1::CopsRequest big = BigCops(12, 100000, 500);
  auto r1 = server_->stub().Cops(&c1, big);
  auto r2 = server_->stub().Cops(&c2, big);
  v1::CopsResponse event;
  ASSERT_TRUE(r1->Read(&event));
  ASSERT_TRUE(r2->Read(&event));

  const grpc::Status third = Run(BigCops(6, 5, 500));
  EXPECT_EQ(third.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(third.error_message(), HasSubstr("--max_concurrent_searches"));
  v1::ScapRequest scap;
  *scap.mutable_automaton() = Room(6);
  scap.mutable_estimator()->set_table("syn-b4");
  scap.mutable_estimator()->set_block(8);
  scap.set_stage_length(8);
  scap.mutable_hard()->add_limits(40);
  grpc::ClientContext c3;
  auto r3 = server_->stub().Scap(&c3, scap);
  v1::ScapResponse scap_event;
  while (r3->Read(&scap_event)) {
  }
  const grpc::Status scap_status = r3->Finish();
  EXPECT_EQ(scap_status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(scap_status.error_message(),
              HasSubstr("--max_concurrent_searches"));

  c1.TryCancel();
  c2.TryCancel();
  while (r1->Read(&event)) {
  }
  while (r2->Read(&event)) {
  }
  r1->Finish();
  r2->Finish();
  ASSERT_TRUE(
      WaitFor([] { return ActiveSearches(*server_) == 0; }, absl::Seconds(30)));
  int solutions = 0;
  const grpc::Status again = SmallCops(*server_, &solutions);
  EXPECT_TRUE(again.ok()) << again.error_message();
  EXPECT_EQ(solutions, 5);
}

TEST_F(FaultCapsTest, UnsetMemoryBudgetTakesTheCapAndStopsTheSearch) {
  const int64_t rss_before = RssBytes(server_->process().pid());
  const v1::CopsRequest r = BigCops(30, 100000, 20);
  v1::Summary summary;
  const grpc::Status s = Run(r, &summary);
  // The cap is the search's budget: running out of it ends the stream OK,
  // and the Summary says which budget stopped it.
  EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  EXPECT_EQ(summary.stop_reason(), v1::STOP_REASON_MEMORY_LIMIT);
  EXPECT_LE(summary.progress().memory_bytes(), 64 * kMiB);
  if (!kSanitized) {
    EXPECT_LT(RssBytes(server_->process().pid()) - rss_before, 128 * kMiB);
  }
}

TEST_F(FaultCapsTest, BudgetsAboveTheCapsAreInvalid) {
  v1::CopsRequest r = BigCops(6, 5, 500);
  r.mutable_budget()->set_max_memory_bytes(65 * kMiB);
  grpc::Status s = Run(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("budget.max_memory_bytes"));
  EXPECT_THAT(s.error_message(), HasSubstr("--max_memory_bytes"));
  r = BigCops(6, 5, 500);
  r.mutable_budget()->set_max_nodes(50000001);
  s = Run(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("--max_nodes"));
}

TEST_F(FaultCapsTest, SearchRequestAboveTheMessageCapIsRefused) {
  // An inline automaton of ~400 KB against a 64 KB cap.
  v1::CopsRequest r = BigCops(6, 5, 500);
  v1::InlineAutomaton* m = r.mutable_automaton()->mutable_inline_();
  m->set_num_states(20000);
  m->add_action_names("stay");
  m->add_action_names("next");
  m->set_horizon(3);
  v1::NextLayer* next = m->add_next();
  v1::RewardLayer* reward = m->add_reward();
  for (int s = 0; s < 20000; ++s) {
    next->add_states(s);
    next->add_states((s + 1) % 20000);
    reward->add_values(0.5);
    reward->add_values(0.25);
  }
  ASSERT_GT(r.ByteSizeLong(), 65536u);
  const grpc::Status s = Run(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
}

}  // namespace
}  // namespace kplan

#include "core/util/parallel_for.h"

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "absl/time/time.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

TEST(ParallelForTest, RunsEveryIndexOnce) {
  for (int threads : {1, 2, 4, 64}) {
    std::vector<std::atomic<int>> runs(1000);
    std::vector<std::atomic<int>> by_worker(threads);
    ParallelFor(threads, 10, 1000, [&](int worker, uint64_t i) {
      runs[i].fetch_add(1);
      by_worker[worker].fetch_add(1);
    });
    for (uint64_t i = 0; i < runs.size(); ++i) {
      EXPECT_EQ(runs[i].load(), i >= 10 ? 1 : 0) << i << " on " << threads;
    }
    int total = 0;
    for (auto& n : by_worker) total += n.load();
    EXPECT_EQ(total, 990);
  }
}

TEST(ParallelForTest, OneThreadOrOneItemRunsOnTheCaller) {
  const std::thread::id caller = std::this_thread::get_id();
  int ran = 0;
  ParallelFor(1, 0, 5, [&](int worker, uint64_t) {
    EXPECT_EQ(worker, 0);
    EXPECT_EQ(std::this_thread::get_id(), caller);
    ++ran;  // not atomic: a single thread
  });
  EXPECT_EQ(ran, 5);
  ParallelFor(8, 3, 4, [&](int worker, uint64_t i) {
    EXPECT_EQ(worker, 0);
    EXPECT_EQ(i, 3u);
    EXPECT_EQ(std::this_thread::get_id(), caller);
    ++ran;
  });
  EXPECT_EQ(ran, 6);
  ParallelFor(8, 4, 4, [&](int, uint64_t) { ++ran; });
  EXPECT_EQ(ran, 6);
}

TEST(ParallelForTest, PollingStopsAtAPrefix) {
  std::atomic<bool> stop{false};
  std::vector<std::atomic<int>> runs(100000);
  std::atomic<int> polls{0};
  // The 50th index stops the loop: the threads take no index after it.
  const uint64_t done = ParallelForPolling(
      3, 0, runs.size(), stop,
      [&](int, uint64_t i) {
        runs[i].fetch_add(1);
        if (i == 50) {
          stop = true;
          // This worker runs until the caller has polled once: work that
          // ends before the first poll interval would not be polled at all.
          while (polls.load() == 0) std::this_thread::yield();
        }
      },
      [&] { polls.fetch_add(1); }, absl::Milliseconds(1));
  EXPECT_GT(done, 50u);
  EXPECT_LT(done, runs.size());
  for (uint64_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].load(), i < done ? 1 : 0) << i;
  }
  EXPECT_GE(polls.load(), 1);
  // Without a stop, all of it.
  stop = false;
  std::atomic<int> total{0};
  EXPECT_EQ(ParallelForPolling(
                2, 5, 105, stop, [&](int, uint64_t) { total.fetch_add(1); },
                [] {}, absl::Milliseconds(1)),
            105u);
  EXPECT_EQ(total.load(), 100);
}

}  // namespace
}  // namespace kplan

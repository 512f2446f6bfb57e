// SharedCache: one computation per key however many threads ask, errors
// handed to every waiter and not cached, LRU eviction within the byte budget,
// waiters that leave on their own budget, and a computation cancelled (and
// not cached) once every caller has left.
#include "core/cache/shared_cache.h"

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/clock.h"
#include "core/cache/cache_key.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using Cache = SharedCache<std::string>;

// A budget that never stops, for callers that wait as long as it takes.
WorkBudget& Patient() {
  static WorkBudget* budget = new WorkBudget();
  return *budget;
}

size_t Length(const std::string& s) { return s.size(); }

absl::StatusOr<Cache::Value> Get(Cache& cache, const std::string& key,
                                 int* computations) {
  return cache.GetOrCompute(
      key, Patient(),
      [&](WorkBudget&) -> absl::StatusOr<Cache::Value> {
        ++*computations;
        return std::make_shared<const std::string>("value of " + key);
      },
      Length);
}

TEST(SharedCacheTest, ComputesOnceAndThenHits) {
  Cache cache(1 << 20);
  int computations = 0;
  auto first = Get(cache, "a", &computations);
  auto second = Get(cache, "a", &computations);
  ASSERT_TRUE(first.ok() && second.ok());
  EXPECT_EQ(computations, 1);
  EXPECT_EQ(first->get(), second->get());
  EXPECT_EQ(**first, "value of a");
  CacheStats stats = cache.stats();
  EXPECT_EQ(stats.hits, 1);
  EXPECT_EQ(stats.misses, 1);
  EXPECT_EQ(stats.entries, 1);
}

// Every thread asks while the one computation is held open, so all but the
// owner must find it pending and wait for it.
TEST(SharedCacheTest, ConcurrentCallersShareOneComputation) {
  constexpr int kThreads = 8;
  std::mutex mu;
  std::condition_variable cv;
  int lookups = 0;
  Cache cache(1 << 20, [&](bool) {
    std::lock_guard lock(mu);
    ++lookups;
    cv.notify_all();
  });
  std::atomic<int> computations = 0;
  std::vector<Cache::Value> results(kThreads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      auto value = cache.GetOrCompute(
          "k", Patient(),
          [&](WorkBudget&) -> absl::StatusOr<Cache::Value> {
            ++computations;
            std::unique_lock lock(mu);
            cv.wait(lock, [&] { return lookups == kThreads; });
            return std::make_shared<const std::string>("v");
          },
          Length);
      ASSERT_TRUE(value.ok());
      results[i] = *value;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(computations.load(), 1);
  for (const auto& r : results) EXPECT_EQ(r.get(), results[0].get());
  EXPECT_EQ(cache.stats().misses, 1);
  EXPECT_EQ(cache.stats().hits, kThreads - 1);
}

TEST(SharedCacheTest, ErrorsReachTheCallerAndAreNotCached) {
  Cache cache(1 << 20);
  int computations = 0;
  auto fail = [&](WorkBudget&) -> absl::StatusOr<Cache::Value> {
    ++computations;
    return absl::InvalidArgumentError("bad key");
  };
  auto first = cache.GetOrCompute("k", Patient(), fail, Length);
  auto second = cache.GetOrCompute("k", Patient(), fail, Length);
  EXPECT_EQ(first.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(second.status().message(), "bad key");
  EXPECT_EQ(computations, 2);
  EXPECT_EQ(cache.stats().entries, 0);
}

TEST(SharedCacheTest, EvictsLeastRecentlyUsedWithinBudget) {
  // An entry costs its value, its key and some bookkeeping: a budget that
  // holds two 1000-byte values but not three.
  constexpr size_t kBudget = 2500;
  Cache cache(kBudget);
  auto put = [&](const std::string& key) {
    return cache.GetOrCompute(
        key, Patient(),
        [](WorkBudget&) -> absl::StatusOr<Cache::Value> {
          return std::make_shared<const std::string>(1000, 'x');
        },
        Length);
  };
  ASSERT_TRUE(put("a").ok());
  ASSERT_TRUE(put("b").ok());
  ASSERT_TRUE(put("a").ok());  // "a" is now the most recent
  ASSERT_TRUE(put("c").ok());  // evicts "b"
  EXPECT_EQ(cache.stats().entries, 2);
  EXPECT_LE(cache.stats().bytes, static_cast<int64_t>(kBudget));
  int computations = 0;
  ASSERT_TRUE(Get(cache, "a", &computations).ok());
  EXPECT_EQ(computations, 0) << "a was used more recently than b";
  ASSERT_TRUE(Get(cache, "b", &computations).ok());
  EXPECT_EQ(computations, 1) << "b should have been evicted";
}

TEST(SharedCacheTest, ValueLargerThanBudgetIsReturnedButNotKept) {
  Cache cache(64);
  int computations = 0;
  auto big = cache.GetOrCompute(
      "big", Patient(),
      [&](WorkBudget&) -> absl::StatusOr<Cache::Value> {
        ++computations;
        return std::make_shared<const std::string>(1000, 'y');
      },
      Length);
  ASSERT_TRUE(big.ok());
  EXPECT_EQ((*big)->size(), 1000u);
  EXPECT_EQ(cache.stats().entries, 0);
  EXPECT_EQ(cache.stats().bytes, 0);
}

// A waiter whose own budget stops leaves with its status; the computation
// goes on for the caller that still wants it.
TEST(SharedCacheTest, WaiterLeavesOnItsOwnBudget) {
  Cache cache(1 << 20);
  std::mutex mu;
  std::condition_variable cv;
  bool started = false, release = false;
  std::thread owner_thread;
  absl::StatusOr<Cache::Value> owner_result;
  owner_thread = std::thread([&] {
    owner_result = cache.GetOrCompute(
        "k", Patient(),
        [&](WorkBudget& work) -> absl::StatusOr<Cache::Value> {
          std::unique_lock lock(mu);
          started = true;
          cv.notify_all();
          cv.wait(lock, [&] { return release; });
          return std::make_shared<const std::string>("v");
        },
        Length);
  });
  {
    std::unique_lock lock(mu);
    cv.wait(lock, [&] { return started; });
  }
  WorkBudget impatient(WorkLimits{absl::Now() + absl::Milliseconds(20)});
  auto waiter = cache.GetOrCompute(
      "k", impatient,
      [](WorkBudget&) -> absl::StatusOr<Cache::Value> {
        ADD_FAILURE() << "the waiter must not compute";
        return absl::InternalError("computed twice");
      },
      Length);
  EXPECT_EQ(waiter.status().code(), absl::StatusCode::kDeadlineExceeded);
  {
    std::lock_guard lock(mu);
    release = true;
  }
  cv.notify_all();
  owner_thread.join();
  ASSERT_TRUE(owner_result.ok());
  EXPECT_EQ(**owner_result, "v");
  EXPECT_EQ(cache.stats().entries, 1);
  EXPECT_EQ(cache.stats().abandoned, 0);
}

// When the owner and every waiter have gone, the computation is cancelled
// through its budget, its result is not cached, and the key starts afresh.
TEST(SharedCacheTest, LastCallerLeavingCancelsTheComputation) {
  Cache cache(1 << 20);
  std::atomic<bool> cancel{false};
  WorkBudget caller(WorkLimits{}, &cancel);
  std::atomic<bool> running{false};
  std::thread canceller([&] {
    while (!running.load()) std::this_thread::yield();
    cancel.store(true);
  });
  int loops = 0;
  auto result = cache.GetOrCompute(
      "k", caller,
      [&](WorkBudget& work) -> absl::StatusOr<Cache::Value> {
        running.store(true);
        // Runs until its budget stops it: only the caller leaving can.
        while (true) {
          if (absl::Status s = work.Check(); !s.ok()) return s;
          ++loops;
          std::this_thread::yield();
        }
      },
      Length);
  canceller.join();
  EXPECT_EQ(result.status().code(), absl::StatusCode::kCancelled);
  EXPECT_GT(loops, 0);
  EXPECT_EQ(cache.stats().entries, 0);
  EXPECT_EQ(cache.stats().abandoned, 1);
  int computations = 0;
  ASSERT_TRUE(Get(cache, "k", &computations).ok());
  EXPECT_EQ(computations, 1) << "a cancelled computation must not be cached";
}

// Memory a computation charges goes to the caller's budget, and a cached
// value's charge moves to the cache.
TEST(SharedCacheTest, ComputationChargesTheCallerUntilCached) {
  Cache cache(1 << 20);
  WorkBudget caller(WorkLimits{.max_memory_bytes = 1000});
  auto over = cache.GetOrCompute(
      "big", caller,
      [](WorkBudget& work) -> absl::StatusOr<Cache::Value> {
        if (absl::Status s = work.Charge(5000, "test"); !s.ok()) return s;
        return std::make_shared<const std::string>("never");
      },
      Length);
  EXPECT_EQ(over.status().code(), absl::StatusCode::kResourceExhausted);
  WorkBudget roomy(WorkLimits{.max_memory_bytes = 1000});
  auto fits = cache.GetOrCompute(
      "small", roomy,
      [](WorkBudget& work) -> absl::StatusOr<Cache::Value> {
        if (absl::Status s = work.Charge(500, "test"); !s.ok()) return s;
        return std::make_shared<const std::string>("v");
      },
      Length);
  ASSERT_TRUE(fits.ok());
  EXPECT_EQ(roomy.charged(), 0);
}

// Cache keys: doubles by their bits (limits and margins one ulp apart are
// different keys), strings length-prefixed (no separator can be forged).
TEST(CacheKeyTest, DoublesOneUlpApartAndStringsDoNotCollide) {
  const double v = 23.963773958375796;
  EXPECT_NE(CacheKey("admissible").Add(v).str(),
            CacheKey("admissible").Add(std::nextafter(v, 0.0)).str());
  EXPECT_NE(CacheKey("m").Add("search").Add(2.0).str(),
            CacheKey("m").Add("search").Add(std::nextafter(2.0, 3.0)).str());
  EXPECT_EQ(CacheKey("k").Add(v).str(), CacheKey("k").Add(v).str());
  EXPECT_NE(CacheKey("k").Add("a|b").Add("c").str(),
            CacheKey("k").Add("a").Add("b|c").str());
  EXPECT_NE(CacheKey("k").Add(int64_t{12}).str(),
            CacheKey("k").Add("12").str());
}

}  // namespace
}  // namespace kplan

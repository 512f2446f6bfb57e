// ParallelFor: a loop body run over [begin, end) on a few threads, each
// index once: the one thread pool of core/ (loading a folder of CTM tables,
// the CTM builder's machine chunks). The threads claim indices one at a
// time in increasing order from an atomic counter, so items of uneven cost
// balance, and a stop flag leaves a prefix of the range done.
//
// Header-only: the body is a template parameter, inlined into the workers'
// loop. Threads are started per call and joined before it returns.
#ifndef KPLAN_CORE_UTIL_PARALLEL_FOR_H_
#define KPLAN_CORE_UTIL_PARALLEL_FOR_H_

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace kplan {

namespace parallel_for_internal {

// Worker `worker`'s loop: claims indices from `next` until `end` or `stop`.
template <typename Body>
void Claim(int worker, uint64_t end, std::atomic<uint64_t>& next,
           const std::atomic<bool>* stop, const Body& body) {
  while (stop == nullptr || !stop->load(std::memory_order_relaxed)) {
    const uint64_t i = next.fetch_add(1);
    if (i >= end) return;
    body(worker, i);
  }
}

}  // namespace parallel_for_internal

// Runs body(worker, i) for every i in [begin, end) on min(threads, end -
// begin) threads, worker in [0, threads); the calling thread is worker 0
// (threads <= 1: all of it inline). Returns once every index has run.
template <typename Body>
void ParallelFor(int threads, uint64_t begin, uint64_t end, const Body& body) {
  if (end <= begin) return;
  const int n =
      static_cast<int>(std::min<uint64_t>(std::max(threads, 1), end - begin));
  std::atomic<uint64_t> next{begin};
  std::vector<std::thread> pool;
  pool.reserve(n - 1);
  for (int t = 1; t < n; ++t) {
    pool.emplace_back(
        [&, t] { parallel_for_internal::Claim(t, end, next, nullptr, body); });
  }
  parallel_for_internal::Claim(0, end, next, nullptr, body);
  for (std::thread& th : pool) th.join();
}

// As ParallelFor on `threads` (>= 1) workers, but the calling thread does
// not work: it calls poll() every `poll_interval` until the workers are done
// (progress reports, time limits; poll may set `stop`). Once `stop` is set
// no index is taken; those taken finish, so the indices done are
// [begin, returned).
template <typename Body, typename Poll>
uint64_t ParallelForPolling(int threads, uint64_t begin, uint64_t end,
                            const std::atomic<bool>& stop, const Body& body,
                            const Poll& poll, absl::Duration poll_interval) {
  threads = std::max(threads, 1);
  std::atomic<uint64_t> next{begin};
  std::atomic<int> running{threads};
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      parallel_for_internal::Claim(t, end, next, &stop, body);
      running.fetch_sub(1);
    });
  }
  while (running.load() > 0) {
    absl::SleepFor(poll_interval);
    poll();
  }
  for (std::thread& th : pool) th.join();
  return std::min(next.load(), end);
}

}  // namespace kplan

#endif  // KPLAN_CORE_UTIL_PARALLEL_FOR_H_

// PoolReleaser: a thread that calls ChunkPool::ReleaseIdle() every
// `interval`, so search memory that no request needed for a whole interval
// goes back to the system (an idle server shrinks to its live memory within
// two intervals). Stops, without a last release, when destroyed.
#ifndef KPLAN_CORE_MEMORY_POOL_RELEASER_H_
#define KPLAN_CORE_MEMORY_POOL_RELEASER_H_

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "core/memory/chunk_pool.h"

namespace kplan {

class PoolReleaser {
 public:
  // No thread when the pool retains nothing or interval is not positive.
  PoolReleaser(std::shared_ptr<ChunkPool> pool,
               std::chrono::milliseconds interval)
      : pool_(std::move(pool)), interval_(interval) {
    if (pool_->max_bytes() > 0 && interval_.count() > 0) {
      thread_ = std::thread([this] { Run(); });
    }
  }
  ~PoolReleaser() {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  PoolReleaser(const PoolReleaser&) = delete;
  PoolReleaser& operator=(const PoolReleaser&) = delete;

 private:
  void Run() {
    std::unique_lock lock(mu_);
    while (!wake_.wait_for(lock, interval_, [this] { return stop_; })) {
      lock.unlock();
      pool_->ReleaseIdle();
      lock.lock();
    }
  }

  const std::shared_ptr<ChunkPool> pool_;
  const std::chrono::milliseconds interval_;
  std::mutex mu_;
  std::condition_variable wake_;
  bool stop_ = false;  // guarded by mu_
  std::thread thread_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_MEMORY_POOL_RELEASER_H_

// Capacity: a bound on units held at once (bytes of the server's memory,
// running searches), as admission control: a Lease that does not fit is
// refused at once rather than queued, so what is held never exceeds the
// bound. Thread-safe.
//
// ServerMemory is the server-wide memory bound: --max_server_memory_bytes,
// less the caches' and the chunk pool's fixed budgets, is what running
// requests may use. A request reserves its whole memory budget (search
// memory plus its automaton and DP) before it starts; its work is charged
// against its own reservation (WorkBudget), so none can outgrow it. The
// search slots (--max_concurrent_searches) are a Capacity of searches, each
// leasing 1: a request that finds every slot taken is turned away
// (RESOURCE_EXHAUSTED) instead of queueing behind searches that may run for
// minutes.
#ifndef KPLAN_SERVER_SERVER_MEMORY_H_
#define KPLAN_SERVER_SERVER_MEMORY_H_

#include <atomic>
#include <cstdint>

namespace kplan::server {

class Capacity {
 public:
  explicit Capacity(int64_t capacity) : capacity_(capacity) {}

  // Holds `units` of `capacity` while alive; check ok() after construction.
  // A null `capacity` bounds nothing: the lease holds nothing and is ok().
  class Lease {
   public:
    Lease(Capacity* capacity, int64_t units) : capacity_(capacity) {
      if (capacity_ == nullptr) {
        ok_ = true;
        return;
      }
      int64_t used = capacity_->used_.load(std::memory_order_relaxed);
      while (units <= capacity_->capacity_ - used) {
        if (capacity_->used_.compare_exchange_weak(used, used + units)) {
          units_ = units;
          ok_ = true;
          return;
        }
      }
    }
    ~Lease() {
      if (ok_ && capacity_ != nullptr) capacity_->used_.fetch_sub(units_);
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    bool ok() const { return ok_; }
    int64_t units() const { return units_; }

   private:
    Capacity* capacity_;
    int64_t units_ = 0;
    bool ok_ = false;
  };

  int64_t capacity() const { return capacity_; }
  int64_t used() const { return used_.load(std::memory_order_relaxed); }

 private:
  const int64_t capacity_;
  std::atomic<int64_t> used_{0};
};

// The server's memory, in bytes.
using ServerMemory = Capacity;

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SERVER_MEMORY_H_

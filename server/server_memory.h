// ServerMemory: the server-wide memory bound, as admission control.
//
// --max_server_memory_bytes, less the caches' and the chunk pool's fixed
// budgets, is what running requests may use. A request reserves its whole
// memory budget (search memory plus its automaton and DP) before it starts;
// one that does not fit is refused at once rather than queued, so the sum
// of running budgets never exceeds the bound. Each request's work is
// charged against its own reservation (WorkBudget), so none can outgrow it.
// Thread-safe.
#ifndef KPLAN_SERVER_SERVER_MEMORY_H_
#define KPLAN_SERVER_SERVER_MEMORY_H_

#include <atomic>
#include <cstdint>

namespace kplan::server {

class ServerMemory {
 public:
  explicit ServerMemory(int64_t capacity) : capacity_(capacity) {}

  // Holds `bytes` while alive; check ok() after construction.
  class Lease {
   public:
    Lease(ServerMemory* memory, int64_t bytes) : memory_(memory) {
      int64_t used = memory_->used_.load(std::memory_order_relaxed);
      while (bytes <= memory_->capacity_ - used) {
        if (memory_->used_.compare_exchange_weak(used, used + bytes)) {
          bytes_ = bytes;
          ok_ = true;
          return;
        }
      }
    }
    ~Lease() {
      if (ok_) memory_->used_.fetch_sub(bytes_);
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    bool ok() const { return ok_; }
    int64_t bytes() const { return bytes_; }

   private:
    ServerMemory* memory_;
    int64_t bytes_ = 0;
    bool ok_ = false;
  };

  int64_t capacity() const { return capacity_; }
  int64_t used() const { return used_.load(std::memory_order_relaxed); }

 private:
  const int64_t capacity_;
  std::atomic<int64_t> used_{0};
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SERVER_MEMORY_H_

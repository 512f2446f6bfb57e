// SearchSlots: at most N searches run at once; a request that finds every
// slot taken is turned away at once (RESOURCE_EXHAUSTED) instead of queueing
// behind searches that may run for minutes. Thread-safe.
#ifndef KPLAN_SERVER_SEARCH_SLOTS_H_
#define KPLAN_SERVER_SEARCH_SLOTS_H_

#include <atomic>

namespace kplan::server {

class SearchSlots {
 public:
  explicit SearchSlots(int capacity) : capacity_(capacity) {}

  // Holds a slot while alive; check ok() after construction.
  class Lease {
   public:
    explicit Lease(SearchSlots* slots) : slots_(slots) {
      if (slots_ == nullptr) {
        ok_ = true;
        return;
      }
      int used = slots_->used_.load(std::memory_order_relaxed);
      while (used < slots_->capacity_) {
        if (slots_->used_.compare_exchange_weak(used, used + 1)) {
          ok_ = true;
          return;
        }
      }
    }
    ~Lease() {
      if (ok_ && slots_ != nullptr) slots_->used_.fetch_sub(1);
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    bool ok() const { return ok_; }

   private:
    SearchSlots* slots_;
    bool ok_ = false;
  };

  int capacity() const { return capacity_; }
  int active() const { return used_.load(std::memory_order_relaxed); }

 private:
  const int capacity_;
  std::atomic<int> used_{0};
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SEARCH_SLOTS_H_

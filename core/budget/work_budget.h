// WorkBudget: the limits one request's work runs under, and the one place
// that work asks whether it may go on.
//
// Every loop that can run longer than a few milliseconds (DP layers, the
// enumeration and sorting of stage classes, admissible-set builds, SCAP
// stages and their workers, PlanSearch's expansions) calls Check() every
// few thousand units of work; allocations that grow with the request call
// Charge() first. It is the only budget a request's work runs under (a
// search's max_nodes is limits().max_nodes). Work stops on:
//  * the deadline (DEADLINE_EXCEEDED),
//  * Cancel(), a caller-owned cancel flag, or the `poll` hook returning true
//    (CANCELLED); the hook (e.g. "has the client gone?") may be costly, so it
//    runs at most once per poll interval and on one thread at a time,
//  * a Charge() beyond max_memory_bytes (RESOURCE_EXHAUSTED).
// Once stopped, Check() keeps returning the same status.
//
// A budget may have a parent: charges are made to both (a shared
// computation charges the request that runs it), while stopping is the
// child's own (a computation others wait on outlives its starter's
// deadline; see core/cache/shared_cache.h).
//
// Thread-safe: Check, Charge, Release and Cancel may be called from any
// number of threads. The parent must outlive the child.
#ifndef KPLAN_CORE_BUDGET_WORK_BUDGET_H_
#define KPLAN_CORE_BUDGET_WORK_BUDGET_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace kplan {

struct WorkLimits {
  absl::Time deadline = absl::InfiniteFuture();
  int64_t max_memory_bytes = 0;  // 0: no cap
  int64_t max_nodes = 0;         // for searches run under the budget; 0: none
};

class WorkBudget {
 public:
  // How often the poll hook is asked, at most.
  static constexpr absl::Duration kPollInterval = absl::Milliseconds(5);

  // Unlimited: never stops unless cancelled.
  WorkBudget() = default;
  // `cancel` (may be null) is owned by the caller; `poll` (may be empty)
  // returns true when the work should stop.
  explicit WorkBudget(WorkLimits limits,
                      const std::atomic<bool>* cancel = nullptr,
                      std::function<bool()> poll = nullptr,
                      WorkBudget* parent = nullptr);
  WorkBudget(const WorkBudget&) = delete;
  WorkBudget& operator=(const WorkBudget&) = delete;

  // OK while the work may go on, else why it must stop.
  absl::Status Check();
  bool stopped() const { return stopped_.load(std::memory_order_acquire); }

  // Reserves `bytes` more (and in the parent); RESOURCE_EXHAUSTED naming
  // `what` and the cap if that would exceed max_memory_bytes. A failed
  // charge stops the budget.
  absl::Status Charge(int64_t bytes, std::string_view what);
  void Release(int64_t bytes);
  int64_t charged() const { return charged_.load(std::memory_order_relaxed); }

  void Cancel();
  const WorkLimits& limits() const { return limits_; }

 private:
  void Stop(absl::Status status);
  // Charge() without the stop check, here and in the parents.
  absl::Status Reserve(int64_t bytes, std::string_view what);

  const WorkLimits limits_{};
  const std::atomic<bool>* const cancel_ = nullptr;
  const std::function<bool()> poll_;
  WorkBudget* const parent_ = nullptr;

  std::atomic<int64_t> charged_{0};
  std::atomic<bool> stopped_{false};
  std::atomic<int64_t> next_poll_nanos_{0};  // absl::ToUnixNanos
  std::mutex mu_;  // guards status_ and serializes the poll hook
  absl::Status status_;
};

// Polls a budget every `every` calls of Tick(): for inner loops whose single
// iteration is too cheap to pay for a clock read. Not thread-safe (one per
// thread); a null budget never stops.
class BudgetTicker {
 public:
  explicit BudgetTicker(WorkBudget* budget, uint32_t every = 4096)
      : budget_(budget), every_(every), left_(every) {}
  // False once the budget says stop.
  bool Tick() {
    if (--left_ != 0) return true;
    left_ = every_;
    return budget_ == nullptr || budget_->Check().ok();
  }
  absl::Status status() const {
    return budget_ == nullptr ? absl::OkStatus() : budget_->Check();
  }

 private:
  WorkBudget* budget_;
  uint32_t every_;
  uint32_t left_;
};

// Check() of a possibly null budget.
inline absl::Status CheckBudget(WorkBudget* budget) {
  return budget == nullptr ? absl::OkStatus() : budget->Check();
}
// Charge() of a possibly null budget.
inline absl::Status ChargeBudget(WorkBudget* budget, int64_t bytes,
                                 std::string_view what) {
  return budget == nullptr ? absl::OkStatus() : budget->Charge(bytes, what);
}

}  // namespace kplan

#endif  // KPLAN_CORE_BUDGET_WORK_BUDGET_H_

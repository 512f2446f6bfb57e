#include "core/budget/work_budget.h"

#include <utility>

#include "absl/strings/str_format.h"
#include "absl/time/clock.h"

namespace kplan {

WorkBudget::WorkBudget(WorkLimits limits, const std::atomic<bool>* cancel,
                       std::function<bool()> poll, WorkBudget* parent)
    : limits_(limits),
      cancel_(cancel),
      poll_(std::move(poll)),
      parent_(parent) {}

void WorkBudget::Stop(absl::Status status) {
  std::lock_guard lock(mu_);
  if (stopped_.load(std::memory_order_relaxed)) return;
  status_ = std::move(status);
  stopped_.store(true, std::memory_order_release);
}

absl::Status WorkBudget::Check() {
  if (!stopped()) {
    if (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) {
      Stop(absl::CancelledError("cancelled"));
    } else {
      const absl::Time now = absl::Now();
      if (now >= limits_.deadline) {
        Stop(absl::DeadlineExceededError("deadline passed"));
      } else if (poll_ != nullptr) {
        const int64_t nanos = absl::ToUnixNanos(now);
        int64_t next = next_poll_nanos_.load(std::memory_order_relaxed);
        // One thread wins the slot; the others go on without waiting.
        if (nanos >= next &&
            next_poll_nanos_.compare_exchange_strong(
                next, nanos + absl::ToInt64Nanoseconds(kPollInterval))) {
          std::unique_lock lock(mu_, std::try_to_lock);
          if (lock.owns_lock() && poll_()) {
            lock.unlock();
            Stop(absl::CancelledError("cancelled"));
          }
        }
      }
    }
    if (!stopped()) return absl::OkStatus();
  }
  std::lock_guard lock(mu_);
  return status_;
}

absl::Status WorkBudget::Charge(int64_t bytes, std::string_view what) {
  if (absl::Status s = Check(); !s.ok()) return s;
  if (absl::Status s = Reserve(bytes, what); !s.ok()) {
    Stop(s);
    return s;
  }
  return absl::OkStatus();
}

absl::Status WorkBudget::Reserve(int64_t bytes, std::string_view what) {
  const int64_t total = charged_.fetch_add(bytes) + bytes;
  if (limits_.max_memory_bytes > 0 && total > limits_.max_memory_bytes) {
    charged_.fetch_sub(bytes);
    return absl::ResourceExhaustedError(absl::StrFormat(
        "%s needs %d more bytes, beyond the memory budget of %d bytes (%d "
        "already in use)",
        what, bytes, limits_.max_memory_bytes, total - bytes));
  }
  // The parent's cap applies, not its deadline: see the header.
  if (parent_ != nullptr) {
    if (absl::Status s = parent_->Reserve(bytes, what); !s.ok()) {
      charged_.fetch_sub(bytes);
      return s;
    }
  }
  return absl::OkStatus();
}

void WorkBudget::Release(int64_t bytes) {
  charged_.fetch_sub(bytes);
  if (parent_ != nullptr) parent_->Release(bytes);
}

void WorkBudget::Cancel() { Stop(absl::CancelledError("cancelled")); }

}  // namespace kplan

// SharedCache<V>: a thread-safe LRU cache of immutable values, bounded in
// bytes, that computes each missing value once.
//
// GetOrCompute(key, caller, compute) returns the cached value, or runs
// `compute` without holding the lock; threads asking for the same key
// meanwhile wait for that one computation instead of repeating it (single
// flight). The computation runs under a WorkBudget of its own whose memory
// charges go to the budget of the caller that started it (the owner, whose
// thread runs it), and which stops once no caller still wants the value:
// each waiter leaves when its own budget stops (deadline, cancellation),
// the owner when its budget stops, and when the last has left the
// computation is cancelled and the key is free for a fresh start. Errors
// and stopped computations are handed to the callers still waiting and
// never cached. A value larger than the whole budget is returned but not
// kept (its memory stays charged to the owner's budget); a cached value's
// charge moves from the owner to the cache. Safe to call from any number
// of threads.
//
// std::mutex and std::condition_variable rather than absl's: the system
// abseil is not built with ThreadSanitizer, which then cannot see its locks,
// while it intercepts the pthread calls beneath the std types.
#ifndef KPLAN_CORE_CACHE_SHARED_CACHE_H_
#define KPLAN_CORE_CACHE_SHARED_CACHE_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/budget/work_budget.h"

namespace kplan {

struct CacheStats {
  int64_t hits = 0;    // answered from the cache or a computation under way
  int64_t misses = 0;  // started a computation
  int64_t entries = 0;
  int64_t bytes = 0;
  int64_t abandoned = 0;  // computations cancelled when every caller left
};

template <typename V>
class SharedCache {
 public:
  using Value = std::shared_ptr<const V>;
  using Compute = absl::FunctionRef<absl::StatusOr<Value>(WorkBudget&)>;
  using Size = absl::FunctionRef<size_t(const V&)>;

  // `on_lookup(hit)` (optional) is called for every lookup, without the
  // lock held: for metrics.
  explicit SharedCache(size_t max_bytes,
                       std::function<void(bool hit)> on_lookup = nullptr)
      : max_bytes_(max_bytes), on_lookup_(std::move(on_lookup)) {}

  // `caller` is the asking request's budget: its stop ends its wait, and the
  // computation it starts is charged to it. Returns the caller's stop status
  // if it stopped first.
  absl::StatusOr<Value> GetOrCompute(const std::string& key, WorkBudget& caller,
                                     Compute compute, Size bytes) {
    std::shared_ptr<Pending> pending;
    bool owner = false;
    {
      std::unique_lock lock(mu_);
      if (auto it = entries_.find(key); it != entries_.end()) {
        lru_.splice(lru_.begin(), lru_, it->second.lru);
        ++hits_;
        Value value = it->second.value;
        lock.unlock();
        if (on_lookup_) on_lookup_(true);
        return value;
      }
      if (auto it = pending_.find(key); it != pending_.end()) {
        pending = it->second;
        ++pending->interested;
        ++hits_;
      } else {
        pending = std::make_shared<Pending>();
        pending->interested = 1;
        pending_.emplace(key, pending);
        owner = true;
        ++misses_;
      }
    }
    if (on_lookup_) on_lookup_(!owner);
    if (!owner) return Wait(key, *pending, caller);

    // The owner's interest ends when its own budget stops; the computation
    // then goes on only for the callers still waiting.
    bool owner_left = false;
    WorkBudget work(
        WorkLimits{}, &pending->abandoned,
        [&] {
          if (!owner_left && !caller.Check().ok()) {
            owner_left = true;
            std::lock_guard lock(mu_);
            Leave(key, *pending);
          }
          return false;
        },
        &caller);
    absl::StatusOr<Value> result = compute(work);
    {
      std::lock_guard lock(mu_);
      const bool abandoned = pending->abandoned.load();
      if (!abandoned) pending_.erase(key);
      if (result.ok() && !abandoned && Insert(key, *result, bytes)) {
        // Now the cache's memory, bounded by its own budget.
        work.Release(work.charged());
      }
      pending->result =
          abandoned && result.ok()
              ? absl::StatusOr<Value>(absl::CancelledError("every caller left"))
              : result;
      pending->done = true;
    }
    // One condition for all keys: computations are rare next to hits, and
    // a waiter woken for another key just waits again.
    computed_.notify_all();
    if (owner_left) return caller.Check();
    return result;
  }

  CacheStats stats() const {
    std::lock_guard lock(mu_);
    return CacheStats{hits_, misses_, static_cast<int64_t>(entries_.size()),
                      static_cast<int64_t>(bytes_), abandoned_};
  }

 private:
  struct Pending {  // guarded by mu_, except `abandoned` (read by the work)
    bool done = false;
    int interested = 0;  // callers that still want the value
    std::atomic<bool> abandoned{false};
    absl::StatusOr<Value> result;
  };
  struct Entry {
    Value value;
    size_t bytes;
    std::list<std::string>::iterator lru;
  };

  absl::StatusOr<Value> Wait(const std::string& key, Pending& pending,
                             WorkBudget& caller) {
    std::unique_lock lock(mu_);
    while (!pending.done) {
      // As often as any budget polls its hook.
      computed_.wait_for(lock,
                         absl::ToChronoNanoseconds(WorkBudget::kPollInterval));
      if (pending.done) break;
      lock.unlock();
      absl::Status own = caller.Check();
      lock.lock();
      if (!own.ok() && !pending.done) {
        Leave(key, pending);
        return own;
      }
    }
    return pending.result;
  }

  // A caller gives up on `pending`; the last one cancels the computation and
  // frees the key (a new caller starts afresh). Requires mu_ held.
  void Leave(const std::string& key, Pending& pending) {
    if (--pending.interested > 0 || pending.done) return;
    pending.abandoned.store(true);
    ++abandoned_;
    if (auto it = pending_.find(key);
        it != pending_.end() && it->second.get() == &pending) {
      pending_.erase(it);
    }
  }

  // Requires mu_ held. False if the value is larger than the whole cache.
  bool Insert(const std::string& key, const Value& value, Size bytes) {
    const size_t size = bytes(*value) + key.size() + sizeof(Entry);
    if (size > max_bytes_) return false;
    while (bytes_ + size > max_bytes_ && !lru_.empty()) {
      auto it = entries_.find(lru_.back());
      bytes_ -= it->second.bytes;
      entries_.erase(it);
      lru_.pop_back();
    }
    lru_.push_front(key);
    entries_.emplace(key, Entry{value, size, lru_.begin()});
    bytes_ += size;
    return true;
  }

  const size_t max_bytes_;
  const std::function<void(bool)> on_lookup_;
  mutable std::mutex mu_;
  std::condition_variable computed_;  // a Pending became done
  // Everything below is guarded by mu_.
  absl::flat_hash_map<std::string, Entry> entries_;
  absl::flat_hash_map<std::string, std::shared_ptr<Pending>> pending_;
  std::list<std::string> lru_;  // most recent first
  size_t bytes_ = 0;
  int64_t hits_ = 0;
  int64_t misses_ = 0;
  int64_t abandoned_ = 0;
};

}  // namespace kplan

#endif  // KPLAN_CORE_CACHE_SHARED_CACHE_H_

// SharedCache<V>: a thread-safe LRU cache of immutable values, bounded in
// bytes, that computes each missing value once.
//
// GetOrCompute(key, compute) returns the cached value, or runs `compute`
// without holding the lock; threads asking for the same key meanwhile wait
// for that one computation instead of repeating it. Errors are handed to
// every waiter and not cached. A value larger than the whole budget is
// returned but not kept. Safe to call from any number of threads.
//
// std::mutex and std::condition_variable rather than absl's: the system
// abseil is not built with ThreadSanitizer, which then cannot see its locks,
// while it intercepts the pthread calls beneath the std types.
#ifndef KPLAN_SERVER_SHARED_CACHE_H_
#define KPLAN_SERVER_SHARED_CACHE_H_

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

namespace kplan::server {

struct CacheStats {
  int64_t hits = 0;    // answered from the cache or a computation under way
  int64_t misses = 0;  // started a computation
  int64_t entries = 0;
  int64_t bytes = 0;
};

template <typename V>
class SharedCache {
 public:
  using Value = std::shared_ptr<const V>;
  using Compute = absl::FunctionRef<absl::StatusOr<Value>()>;
  using Size = absl::FunctionRef<size_t(const V&)>;

  // `on_lookup(hit)` (optional) is called for every lookup, without the
  // lock held: for metrics.
  explicit SharedCache(size_t max_bytes,
                       std::function<void(bool hit)> on_lookup = nullptr)
      : max_bytes_(max_bytes), on_lookup_(std::move(on_lookup)) {}

  absl::StatusOr<Value> GetOrCompute(const std::string& key, Compute compute,
                                     Size bytes) {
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
        ++hits_;
      } else {
        pending = std::make_shared<Pending>();
        pending_.emplace(key, pending);
        owner = true;
        ++misses_;
      }
    }
    if (on_lookup_) on_lookup_(!owner);
    if (!owner) {
      std::unique_lock lock(mu_);
      computed_.wait(lock, [&] { return pending->done; });
      return pending->result;
    }
    absl::StatusOr<Value> result = compute();
    {
      std::lock_guard lock(mu_);
      pending_.erase(key);
      if (result.ok()) Insert(key, *result, bytes);
      pending->result = result;
      pending->done = true;
    }
    // One condition for all keys: computations are rare next to hits, and
    // a waiter woken for another key just waits again.
    computed_.notify_all();
    return result;
  }

  CacheStats stats() const {
    std::lock_guard lock(mu_);
    return CacheStats{hits_, misses_, static_cast<int64_t>(entries_.size()),
                      static_cast<int64_t>(bytes_)};
  }

 private:
  struct Pending {  // guarded by mu_
    bool done = false;
    absl::StatusOr<Value> result;
  };
  struct Entry {
    Value value;
    size_t bytes;
    std::list<std::string>::iterator lru;
  };

  // Requires mu_ held.
  void Insert(const std::string& key, const Value& value, Size bytes) {
    const size_t size = bytes(*value) + key.size() + sizeof(Entry);
    if (size > max_bytes_) return;
    while (bytes_ + size > max_bytes_ && !lru_.empty()) {
      auto it = entries_.find(lru_.back());
      bytes_ -= it->second.bytes;
      entries_.erase(it);
      lru_.pop_back();
    }
    lru_.push_front(key);
    entries_.emplace(key, Entry{value, size, lru_.begin()});
    bytes_ += size;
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
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SHARED_CACHE_H_

// OpenList: the priority queue of a best-first search over arena nodes.
//
// Priorities are doubles compared exactly. BDM sums take comparatively few
// distinct values, so nodes are kept in buckets of equal priority: a bucket
// is a stack of 4-byte node indices, and a binary min-heap orders the
// distinct priorities. Push and Pop are O(1) plus O(log #priorities) when a
// priority first appears or its bucket empties.
//
// Tie rule (deterministic): among equal priorities the node pushed last is
// popped first (depth-first among ties). Searches push the children of a node
// in decreasing action order, so sibling ties come out in increasing action
// order.
//
// Containers grow geometrically; no allocation per entry once warm. Empty
// buckets are recycled. Not thread-safe.
#ifndef KPLAN_CORE_PLANNING_OPEN_LIST_H_
#define KPLAN_CORE_PLANNING_OPEN_LIST_H_

#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/container/flat_hash_map.h"

namespace kplan {

class OpenList {
 public:
  bool empty() const { return size_ == 0; }
  size_t size() const { return size_; }
  // Bytes reserved by the buckets, the priority heap and the index.
  size_t bytes() const {
    return bucket_bytes_ + heap_.capacity() * sizeof(uint32_t) +
           buckets_.capacity() * sizeof(Bucket) +
           index_.capacity() * (sizeof(uint64_t) + sizeof(uint32_t) + 1);
  }
  // Bytes one more entry may need (a new bucket, index slot and heap slot at
  // worst, amortized doubling included).
  static constexpr size_t kEntryBytesBound =
      2 * (sizeof(uint32_t) * 2 + sizeof(uint64_t) + 1 + 40);

  void Push(double priority, uint32_t node) {
    const uint64_t key = Key(priority);
    auto [it, inserted] = index_.try_emplace(key, 0);
    if (inserted) {
      uint32_t b;
      if (!free_.empty()) {
        b = free_.back();
        free_.pop_back();
      } else {
        b = static_cast<uint32_t>(buckets_.size());
        buckets_.emplace_back();
      }
      buckets_[b].priority = priority == 0 ? 0.0 : priority;
      it->second = b;
      HeapPush(b);
    }
    std::vector<uint32_t>& nodes = buckets_[it->second].nodes;
    const size_t before = nodes.capacity();
    nodes.push_back(node);
    bucket_bytes_ += (nodes.capacity() - before) * sizeof(uint32_t);
    ++size_;
  }

  // REQUIRES: !empty().
  double top_priority() const { return buckets_[heap_.front()].priority; }
  uint32_t top_node() const { return buckets_[heap_.front()].nodes.back(); }

  // Removes top_node(). REQUIRES: !empty().
  void Pop() {
    const uint32_t b = heap_.front();
    Bucket& bucket = buckets_[b];
    bucket.nodes.pop_back();
    --size_;
    if (bucket.nodes.empty()) {
      index_.erase(Key(bucket.priority));
      HeapPop();
      free_.push_back(b);
    }
  }

 private:
  struct Bucket {
    double priority = 0;
    std::vector<uint32_t> nodes;
  };

  static uint64_t Key(double priority) {
    return std::bit_cast<uint64_t>(priority == 0 ? 0.0 : priority);
  }
  bool Less(uint32_t a, uint32_t b) const {
    return buckets_[a].priority < buckets_[b].priority;
  }
  void HeapPush(uint32_t b) {
    size_t i = heap_.size();
    heap_.push_back(b);
    while (i > 0) {
      const size_t parent = (i - 1) / 2;
      if (!Less(b, heap_[parent])) break;
      heap_[i] = heap_[parent];
      i = parent;
    }
    heap_[i] = b;
  }
  void HeapPop() {
    const uint32_t last = heap_.back();
    heap_.pop_back();
    const size_t n = heap_.size();
    if (n == 0) return;
    size_t i = 0;
    while (true) {
      size_t child = 2 * i + 1;
      if (child >= n) break;
      if (child + 1 < n && Less(heap_[child + 1], heap_[child])) ++child;
      if (!Less(heap_[child], last)) break;
      heap_[i] = heap_[child];
      i = child;
    }
    heap_[i] = last;
  }

  size_t size_ = 0;
  size_t bucket_bytes_ = 0;
  std::vector<Bucket> buckets_;
  std::vector<uint32_t> free_;
  std::vector<uint32_t> heap_;  // bucket ids, min-heap on priority
  absl::flat_hash_map<uint64_t, uint32_t> index_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_OPEN_LIST_H_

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
// Memory: a bucket's stack is a linked list of 64-byte segments (14 nodes
// each) in a ChunkedArray, so a growing stack never copies and its pages
// come from the search's ChunkPool; emptied segments are recycled. Entries
// cost 4.6 bytes in full segments, a bucket at least one segment. The
// per-priority containers (heap, index) grow geometrically. Push is
// allocation-free after Reserve(); without it Push grows the segments itself
// and, like a std::vector, throws std::bad_alloc when out of memory.
// Not thread-safe.
#ifndef KPLAN_CORE_PLANNING_OPEN_LIST_H_
#define KPLAN_CORE_PLANNING_OPEN_LIST_H_

#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "core/memory/chunk_pool.h"
#include "core/memory/chunked_array.h"

namespace kplan {

class OpenList {
 public:
  // pool: where the segments' blocks come from (nullptr: own mappings); must
  // outlive the list.
  explicit OpenList(ChunkPool* pool = nullptr) : segments_(pool) {}

  bool empty() const { return size_ == 0; }
  size_t size() const { return size_; }
  // Bytes reserved by the segments, the buckets, the heap and the index.
  size_t bytes() const { return segments_.bytes() + per_priority_bytes(); }
  // Bytes that Reserve(extra) and `extra` Push() calls may add at most: a
  // block of segments, and the per-priority containers doubling.
  size_t growth_bound(size_t extra) const {
    return (HasRoom(extra) ? 0 : ChunkPool::kChunkBytes) +
           per_priority_bytes() + extra * kPriorityBytes;
  }
  // Makes `extra` Push() calls allocation-free for the segments; false when
  // out of memory.
  bool Reserve(size_t extra) {
    while (!HasRoom(extra)) {
      if (!segments_.Grow()) return false;
    }
    return true;
  }

  void Push(double priority, uint32_t node) {
    const uint64_t key = Key(priority);
    auto [it, inserted] = index_.try_emplace(key, 0);
    if (inserted) {
      uint32_t b;
      if (!free_buckets_.empty()) {
        b = free_buckets_.back();
        free_buckets_.pop_back();
      } else {
        b = static_cast<uint32_t>(buckets_.size());
        buckets_.emplace_back();
      }
      buckets_[b] = Bucket{priority == 0 ? 0.0 : priority, kNone};
      it->second = b;
      HeapPush(b);
    }
    Bucket& bucket = buckets_[it->second];
    if (bucket.top == kNone || segments_[bucket.top].count == kSegmentNodes) {
      const uint32_t s = NewSegment();
      segments_[s].below = bucket.top;
      segments_[s].count = 0;
      bucket.top = s;
    }
    Segment& top = segments_[bucket.top];
    top.nodes[top.count++] = node;
    ++size_;
  }

  // REQUIRES: !empty().
  double top_priority() const { return buckets_[heap_.front()].priority; }
  uint32_t top_node() const {
    const Segment& top = segments_[buckets_[heap_.front()].top];
    return top.nodes[top.count - 1];
  }

  // Removes top_node(). REQUIRES: !empty().
  void Pop() {
    const uint32_t b = heap_.front();
    Bucket& bucket = buckets_[b];
    const uint32_t s = bucket.top;
    Segment& top = segments_[s];
    --size_;
    if (--top.count > 0) return;
    bucket.top = top.below;
    top.below = free_segment_;  // the free list reuses the link
    free_segment_ = s;
    ++free_segments_;
    if (bucket.top == kNone) {
      index_.erase(Key(bucket.priority));
      HeapPop();
      free_buckets_.push_back(b);
    }
  }

 private:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;
  static constexpr uint32_t kSegmentNodes = 14;
  struct Segment {
    uint32_t below;  // next segment down the bucket's stack (or free list)
    uint32_t count;  // nodes used
    uint32_t nodes[kSegmentNodes];
  };
  static_assert(sizeof(Segment) == 64);
  struct Bucket {
    double priority = 0;
    uint32_t top = kNone;  // segment on top of the stack
  };
  // Per new priority: a bucket, a heap slot and an index slot.
  static constexpr size_t kPriorityBytes =
      sizeof(Bucket) + 2 * sizeof(uint32_t) + sizeof(uint64_t) + 1;

  bool HasRoom(size_t extra) const {
    return free_segments_ >= extra || segments_.HasRoom(extra - free_segments_);
  }
  size_t per_priority_bytes() const {
    return buckets_.capacity() * sizeof(Bucket) +
           (heap_.capacity() + free_buckets_.capacity()) * sizeof(uint32_t) +
           index_.capacity() * (sizeof(uint64_t) + sizeof(uint32_t) + 1);
  }
  uint32_t NewSegment() {
    if (free_segment_ != kNone) {
      const uint32_t s = free_segment_;
      free_segment_ = segments_[s].below;
      --free_segments_;
      return s;
    }
    // Searches reserve ahead; other callers grow here, as a vector would.
    return static_cast<uint32_t>(segments_.PushBack(Segment{}));
  }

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
  ChunkedArray<Segment> segments_;
  uint32_t free_segment_ = kNone;  // head of the recycled segments
  size_t free_segments_ = 0;
  std::vector<Bucket> buckets_;
  std::vector<uint32_t> free_buckets_;
  std::vector<uint32_t> heap_;  // bucket ids, min-heap on priority
  absl::flat_hash_map<uint64_t, uint32_t> index_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_OPEN_LIST_H_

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
// Layout, for a search's cache: the hash index (PriorityIndex) maps a
// priority straight to its bucket's state (top segment, entries in it) in
// one 16-byte slot, so a Push reads one cache line and writes into a segment;
// the heap holds the distinct priorities themselves. The bucket of the least
// priority is kept out of the index while it is the top, so expanding it
// touches no index slot at all.
//
// Memory: a bucket's stack is a linked list of 64-byte segments (15 nodes
// each) in a ChunkedArray, so a growing stack never copies and its pages
// come from the search's ChunkPool; emptied segments are recycled. Entries
// cost 4.3 bytes in full segments, a bucket at least one segment, and each
// distinct priority 24 to 40 bytes in the index (at most half full) and the
// heap, which grow geometrically. Push is allocation-free for the segments
// after Reserve(); without it Push grows them itself and, like a std::vector,
// throws std::bad_alloc when out of memory. Not thread-safe.
#ifndef KPLAN_CORE_PLANNING_OPEN_LIST_H_
#define KPLAN_CORE_PLANNING_OPEN_LIST_H_

#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/memory/chunk_pool.h"
#include "core/memory/chunked_array.h"
#include "core/planning/priority_index.h"

namespace kplan {

class OpenList {
 public:
  // pool: where the segments' blocks come from (nullptr: own mappings); must
  // outlive the list.
  explicit OpenList(ChunkPool* pool = nullptr) : segments_(pool) {}

  bool empty() const { return size_ == 0; }
  size_t size() const { return size_; }
  // Bytes reserved by the segments, the heap and the index.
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
    priority = Canonical(priority);
    const uint64_t key = Key(priority);
    if (size_++ == 0) {
      HeapPush(priority);
    } else if (key == top_key_) {
      Append(top_, node);
      return;
    } else if (!(priority < heap_top_)) {
      auto [bucket, inserted] = index_.FindOrInsert(key, Bucket{kNone, 0});
      if (inserted) HeapPush(priority);
      Append(*bucket, node);
      return;
    } else {
      // A new least priority (every indexed one is >= the top): the old top
      // goes back into the index.
      index_.FindOrInsert(top_key_, top_);
      HeapPush(priority);
    }
    top_key_ = key;
    heap_top_ = priority;
    top_ = Bucket{kNone, 0};
    Append(top_, node);
  }

  // Starts fetching what a Push(priority, ...) will touch.
  void Prefetch(double priority) const {
    const uint64_t key = Key(Canonical(priority));
    if (key != top_key_) index_.Prefetch(key);
  }

  // REQUIRES: !empty().
  double top_priority() const { return heap_top_; }
  uint32_t top_node() const {
    return segments_[top_.segment].nodes[top_.count - 1];
  }

  // Removes top_node(). REQUIRES: !empty().
  void Pop() {
    --size_;
    if (--top_.count > 0) return;
    const uint32_t s = top_.segment;
    top_.segment = segments_[s].below;
    segments_[s].below = free_segment_;  // the free list reuses the link
    free_segment_ = s;
    ++free_segments_;
    if (top_.segment != kNone) {
      top_.count = kSegmentNodes;  // segments below the top are full
      return;
    }
    HeapPop();
    if (heap_.empty()) {
      top_key_ = kNoKey;
      return;
    }
    heap_top_ = heap_.front();
    top_key_ = Key(heap_top_);
    top_ = index_.Take(top_key_);
  }

 private:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;
  // No double has these bits after Key() (a NaN payload priorities never
  // carry).
  static constexpr uint64_t kNoKey = PriorityIndex::kEmptyKey;
  static constexpr uint32_t kSegmentNodes = 15;
  struct Segment {
    uint32_t below;  // next segment down the bucket's stack (or free list)
    uint32_t nodes[kSegmentNodes];
  };
  static_assert(sizeof(Segment) == 64);
  // segment: on top of the stack (kNone: none); count: nodes used in it.
  using Bucket = PriorityIndex::Value;
  // Per new priority: a heap slot and up to two index slots (half full).
  static constexpr size_t kPriorityBytes =
      sizeof(double) + 2 * PriorityIndex::kSlotBytes;

  bool HasRoom(size_t extra) const {
    return free_segments_ >= extra || segments_.HasRoom(extra - free_segments_);
  }
  size_t per_priority_bytes() const {
    return heap_.capacity() * sizeof(double) +
           index_.capacity() * PriorityIndex::kSlotBytes;
  }
  void Append(Bucket& bucket, uint32_t node) {
    if (bucket.segment == kNone || bucket.count == kSegmentNodes) {
      const uint32_t s = NewSegment();
      segments_[s].below = bucket.segment;
      bucket.segment = s;
      bucket.count = 0;
    }
    segments_[bucket.segment].nodes[bucket.count++] = node;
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

  // -0 and +0 are one priority.
  static double Canonical(double priority) {
    return priority == 0 ? 0.0 : priority;
  }
  static uint64_t Key(double priority) {
    return std::bit_cast<uint64_t>(priority);
  }
  void HeapPush(double p) {
    size_t i = heap_.size();
    heap_.push_back(p);
    while (i > 0) {
      const size_t parent = (i - 1) / 2;
      if (!(p < heap_[parent])) break;
      heap_[i] = heap_[parent];
      i = parent;
    }
    heap_[i] = p;
  }
  void HeapPop() {
    const double last = heap_.back();
    heap_.pop_back();
    const size_t n = heap_.size();
    if (n == 0) return;
    size_t i = 0;
    while (true) {
      size_t child = 2 * i + 1;
      if (child >= n) break;
      if (child + 1 < n && heap_[child + 1] < heap_[child]) ++child;
      if (!(heap_[child] < last)) break;
      heap_[i] = heap_[child];
      i = child;
    }
    heap_[i] = last;
  }

  size_t size_ = 0;
  ChunkedArray<Segment> segments_;
  uint32_t free_segment_ = kNone;  // head of the recycled segments
  size_t free_segments_ = 0;
  // The least priority's bucket, held here rather than in index_.
  uint64_t top_key_ = kNoKey;
  double heap_top_ = 0;
  Bucket top_{kNone, 0};
  std::vector<double> heap_;  // distinct priorities, min-heap
  PriorityIndex index_;       // every bucket but the top
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_OPEN_LIST_H_

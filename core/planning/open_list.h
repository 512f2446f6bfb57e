// OpenList: the priority queue of a best-first search.
//
// An entry is a 64-bit value the search chooses (PlanSearch: the parent's
// arena index and the child's state and action, so a child takes no arena
// node until it is expanded). Priorities are doubles compared exactly. BDM
// sums take comparatively few distinct values, so entries are kept in
// buckets of equal priority: a bucket is a stack of entries, and a binary
// min-heap orders the distinct priorities. Push and Pop are O(1) plus O(log
// #priorities) when a priority first appears or its bucket empties.
//
// Tie rule (deterministic): among equal priorities the entry pushed last is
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
// Far entries: a push whose priority lies in a later bin (1/kBinsPerBit
// wide) than the least priority's goes to that bin's FIFO list of
// (priority, entry) pairs instead: an append to one of a few thousand tails,
// no index lookup. When the buckets run empty, the next non-empty bin moves
// into them in push order, so the order is that of one exact queue (bins are
// monotone in the priority, and a bin's entries are all older than any later
// push of its priorities). About half a search's pushes are never popped:
// they stay in their bins, and the index and heap hold one bin's priorities,
// small enough to stay in cache.
//
// Memory: a bucket's stack is a linked list of 128-byte segments (15
// entries each) in a RecycledArray, so a growing stack never copies and its
// pages come from the search's ChunkPool; emptied segments are reused.
// Entries cost 8.5 bytes in full segments, a bucket at least one segment, and
// each distinct priority 24 to 40 bytes in the index (at most half full) and
// the heap, which grow geometrically; a far entry costs 17.1 bytes (15 in a
// 256-byte block, four cache lines fetched ahead as a bin moves), and the
// bins a fixed 128 KiB. After Reserve(n), n pushes and the next Pop (which
// may move a bin in) are allocation-free for segments and blocks, and add
// at most growth_bound(n) bytes; without it they grow the arrays themselves
// and, like a std::vector, throw std::bad_alloc when out of memory. Not
// thread-safe.
#ifndef KPLAN_CORE_PLANNING_OPEN_LIST_H_
#define KPLAN_CORE_PLANNING_OPEN_LIST_H_

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/memory/chunk_pool.h"
#include "core/memory/recycled_array.h"
#include "core/planning/priority_index.h"

namespace kplan {

class OpenList {
 public:
  // pool: where the segments' blocks come from (nullptr: own mappings); must
  // outlive the list.
  explicit OpenList(ChunkPool* pool = nullptr)
      : segments_(pool), far_blocks_(pool) {}

  // Bins per unit of priority (a BDM bit): narrow enough that most children
  // land in a later bin than their parent and a bin's priorities fit in
  // cache; 4096 bins cover 64 bits before the overflow is redistributed.
  // (On eval1(60), 1/64 measured best of 1/4, 1/16 and 1/64.)
  static constexpr double kBinsPerBit = 64;
  using Entry = uint64_t;
  // Bytes of an entry in a far bin, rounded up (15 to a 256-byte block).
  static constexpr size_t kFarEntryBytes = 18;

  bool empty() const { return size_ == 0; }
  size_t size() const { return size_; }
  // Bytes reserved by the segments, the far blocks, the heap and the index.
  size_t bytes() const {
    return segments_.bytes() + far_blocks_.bytes() + per_priority_bytes();
  }
  // Bytes that Reserve(extra), `extra` Push() calls and one Pop() may add at
  // most: the blocks Reserve() adds, and the heap and index growing for a
  // new priority per push and per priority of a bin moving in.
  size_t growth_bound(size_t extra) const {
    const MoveNeeds move = NextMoveNeeds();
    return segments_.GrowthBytes(extra + move.segments) +
           far_blocks_.GrowthBytes(extra + move.far_blocks) +
           PriorityGrowthBytes(extra + move.priorities);
  }
  // Whether `extra` Push() calls and one Pop() leave every container as it
  // is (nothing is allocated, bytes() stays the same). Asked before every
  // expansion, so inlined as Pop() is.
  [[gnu::always_inline]] bool HasRoom(size_t extra) const {
    const MoveNeeds move = NextMoveNeeds();
    const size_t q = extra + move.priorities;
    return segments_.HasRoom(extra + move.segments) &&
           far_blocks_.HasRoom(extra + move.far_blocks) &&
           heap_.size() + q <= heap_.capacity() && index_.HasRoom(q);
  }
  // Makes `extra` Push() calls and one Pop() allocation-free for the
  // segments and far blocks; false when out of memory.
  bool Reserve(size_t extra) {
    const MoveNeeds move = NextMoveNeeds();
    return segments_.Reserve(extra + move.segments) &&
           far_blocks_.Reserve(extra + move.far_blocks);
  }

  void Push(double priority, Entry entry) {
    priority = Canonical(priority);
    const int64_t bin = BinOf(priority);
    ++size_;
    if (bin > near_bin_) {
      if (near_size_ > 0) {
        FarPush(bin, priority, entry);
        return;
      }
      // Everything is empty: the bins start over at this one.
      near_bin_ = base_ = bin;
    }
    NearPush(priority, entry);
  }

  // Starts fetching what a Push(priority, ...) will touch.
  void Prefetch(double priority) const {
    priority = Canonical(priority);
    const uint64_t key = Key(priority);
    if (key != top_key_ && BinOf(priority) <= near_bin_) index_.Prefetch(key);
  }

  // REQUIRES: !empty().
  double top_priority() const { return heap_top_; }
  Entry top_entry() const {
    return segments_[top_.segment].entries[top_.count - 1];
  }
  // Whether the top bucket's top segment holds `depth` entries below the top
  // (popped after top_entry(), in order, unless a push comes first).
  bool has_below_top(uint32_t depth) const { return top_.count > depth; }
  // REQUIRES: has_below_top(depth).
  Entry entry_below_top(uint32_t depth) const {
    return segments_[top_.segment].entries[top_.count - 1 - depth];
  }

  // Removes top_entry(). REQUIRES: !empty(). Inlined into a search's loop
  // (one per search order, more than the compiler inlines unasked).
  [[gnu::always_inline]] void Pop() {
    --size_;
    NearPop();
    if (near_size_ == 0 && size_ > 0) MoveNextBin();
  }

 private:
  static constexpr uint32_t kNone = RecycledArray<int>::kNone;
  // No double has these bits after Key() (a NaN payload priorities never
  // carry).
  static constexpr uint64_t kNoKey = PriorityIndex::kEmptyKey;
  static constexpr uint32_t kSegmentEntries = 15;
  // A bucket's stack of entries, two cache lines.
  struct Segment {
    uint32_t below;  // next segment down the stack (or the free list)
    uint32_t unused;
    Entry entries[kSegmentEntries];
  };
  static_assert(sizeof(Segment) == 128);
  static constexpr uint32_t kFarEntries = 15;
  // A far entry with its priority, side by side so that a push writes one
  // cache line of its bin's tail block, not two.
  struct FarSlot {
    double priority;
    Entry entry;
  };
  // A bin's queue of (priority, entry), four cache lines.
  struct FarBlock {
    uint32_t next;  // next block of the queue (or the free list)
    uint32_t unused[3];
    FarSlot slots[kFarEntries];
  };
  static_assert(sizeof(FarBlock) == 256);
  static_assert(kFarEntryBytes * kFarEntries >= sizeof(FarBlock));
  // A bin: a queue of far blocks.
  struct Bin {
    uint32_t head = kNone;
    uint32_t tail = kNone;
    uint32_t tail_count = 0;  // entries in the tail block
    uint32_t size = 0;        // entries in the bin
    // Runs of equal priorities in push order: >= its distinct priorities.
    uint32_t runs = 0;
    // The last entry's priority, kept here so a push reads no block: tails
    // are scattered over many bins and their lines are rarely cached.
    double last = 0;
  };
  static_assert(sizeof(Bin) == 32);
  // What moving a bin into the buckets may take.
  struct MoveNeeds {
    size_t segments = 0;
    size_t far_blocks = 0;
    size_t priorities = 0;
  };
  // Bins [base_, base_ + kBins) have their own queues; later ones share
  // overflow_, which is redistributed when the window is used up.
  static constexpr int64_t kBins = 4096;
  // segment: on top of the stack (kNone: none); count: entries used in it.
  using Bucket = PriorityIndex::Value;

  // Above every BinOf().
  static constexpr int64_t kNoBin = std::numeric_limits<int64_t>::max();
  // The least priority's bin holds the buckets; later bins are far.
  static int64_t BinOf(double priority) {
    // Monotone in the priority (rounding and truncation both are).
    const double x = priority * kBinsPerBit;
    return x < 4e18 ? static_cast<int64_t>(x) : int64_t{4000000000000000000};
  }

  void NearPush(double priority, Entry entry) { NearPushAt(priority, entry); }
  // NearPush(), returning the bucket the entry went to (valid until the
  // index next changes).
  Bucket* NearPushAt(double priority, Entry entry) {
    const uint64_t key = Key(priority);
    if (near_size_++ == 0) {
      HeapPush(priority);
    } else if (key == top_key_) {
      Append(top_, entry);
      return &top_;
    } else if (!(priority < heap_top_)) {
      auto [bucket, inserted] = index_.FindOrInsert(key, Bucket{kNone, 0});
      if (inserted) HeapPush(priority);
      Append(*bucket, entry);
      return bucket;
    } else {
      // A new least priority (every indexed one is >= the top): the old top
      // goes back into the index.
      index_.FindOrInsert(top_key_, top_);
      HeapPush(priority);
    }
    top_key_ = key;
    heap_top_ = priority;
    top_ = Bucket{kNone, 0};
    Append(top_, entry);
    return &top_;
  }
  void NearPop() {
    --near_size_;
    if (--top_.count > 0) return;
    const uint32_t s = top_.segment;
    top_.segment = segments_[s].below;
    segments_.Free(s);
    if (top_.segment != kNone) {
      top_.count = kSegmentEntries;  // segments below the top are full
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
  void Append(Bucket& bucket, Entry entry) {
    if (bucket.segment == kNone || bucket.count == kSegmentEntries) {
      const uint32_t s = segments_.New();
      segments_[s].below = bucket.segment;
      bucket.segment = s;
      bucket.count = 0;
    }
    segments_[bucket.segment].entries[bucket.count++] = entry;
  }

  Bin& BinFor(int64_t bin) {
    return bin - base_ < kBins ? bins_[bin - base_] : overflow_;
  }
  void FarPush(int64_t bin, double priority, Entry entry) {
    Bin& b = BinFor(bin);
    if (&b == &overflow_) overflow_least_ = std::min(overflow_least_, bin);
    if (b.size == 0 || b.last != priority) ++b.runs;
    b.last = priority;
    if (b.tail == kNone || b.tail_count == kFarEntries) {
      const uint32_t f = far_blocks_.New();
      far_blocks_[f].next = kNone;
      if (b.tail == kNone) {
        b.head = f;
      } else {
        far_blocks_[b.tail].next = f;
      }
      b.tail = f;
      b.tail_count = 0;
    }
    far_blocks_[b.tail].slots[b.tail_count++] = FarSlot{priority, entry};
    ++b.size;
    ++far_size_;
  }
  // Calls f(priority, entry) for the bin's entries in push order, giving its
  // blocks back as it goes, and leaves the bin empty.
  template <typename F>
  void Drain(Bin& bin, F f) {
    const Bin taken = bin;
    bin = Bin{};
    far_size_ -= taken.size;
    uint32_t left = taken.size;
    for (uint32_t b = taken.head; b != kNone;) {
      const FarBlock& block = far_blocks_[b];
      const uint32_t next = block.next;
      // Blocks are scattered: fetch the next while this one moves.
      if (next != kNone) {
        const char* line = reinterpret_cast<const char*>(&far_blocks_[next]);
        for (size_t i = 0; i < sizeof(FarBlock); i += 64) {
          __builtin_prefetch(line + i);
        }
      }
      const uint32_t n = std::min(left, kFarEntries);
      for (uint32_t i = 0; i < n; ++i) {
        f(block.slots[i].priority, block.slots[i].entry);
      }
      left -= n;
      far_blocks_.Free(b);
      b = next;
    }
  }
  // The first non-empty bin after near_bin_ in the window, or kBins.
  int64_t NextBinSlot() const {
    for (int64_t i = near_bin_ + 1 - base_; i < kBins; ++i) {
      if (bins_[i].size > 0) return i;
    }
    return kBins;
  }
  // What the next Pop() may take: nothing unless it empties the buckets.
  // A bin of n entries in r runs needs at most r + n / 15 + 1 segments (one
  // per priority, one per 15 entries of it) and r new priorities; from the
  // overflow, its entries first go back into bins (at most a new block per
  // bin and per 15 entries), then one of those bins moves.
  MoveNeeds NextMoveNeeds() const {
    if (near_size_ > 1 || far_size_ == 0) return {};
    const int64_t i = NextBinSlot();
    const Bin& b = i < kBins ? bins_[i] : overflow_;
    MoveNeeds needs;
    needs.segments = b.runs + b.size / kSegmentEntries + 1;
    needs.priorities = b.runs;
    if (i == kBins) {
      needs.far_blocks =
          b.size / kFarEntries + std::min<size_t>(b.size, kBins + 1);
    }
    return needs;
  }
  // REQUIRES: the buckets are empty and some bin is not.
  void MoveNextBin() {
    int64_t i = NextBinSlot();
    if (i == kBins) {
      // The window is used up: it restarts at the overflow's least bin.
      base_ = overflow_least_;
      near_bin_ = base_ - 1;
      overflow_least_ = kNoBin;  // the entries pushed back set it again
      Drain(overflow_, [this](double p, Entry e) { FarPush(BinOf(p), p, e); });
      i = 0;
    }
    near_bin_ = base_ + i;
    // A bin holds runs of equal priorities (11 entries on average on
    // eval1(60)): the rest of a run goes to the bucket its first entry went
    // to, without a lookup (only pushes of other priorities change the
    // index).
    uint64_t run_key = kNoKey;
    Bucket* run = nullptr;
    Drain(bins_[i], [&](double p, Entry e) {
      const uint64_t key = Key(p);
      if (key == run_key) {
        ++near_size_;
        Append(*run, e);
        return;
      }
      run = NearPushAt(p, e);
      run_key = key;
    });
  }

  // Bytes the heap and the index may add for q new priorities: a vector
  // ends below twice what it holds, the index at most half full in powers of
  // two, so below four slots per key.
  size_t PriorityGrowthBytes(size_t q) const {
    const size_t heap = 2 * (heap_.size() + q);
    const size_t slots = 4 * (index_.size() + q + 1);
    return (heap > heap_.capacity() ? heap - heap_.capacity() : 0) *
               sizeof(double) +
           (slots > index_.capacity() ? slots - index_.capacity() : 0) *
               PriorityIndex::kSlotBytes;
  }
  size_t per_priority_bytes() const {
    return heap_.capacity() * sizeof(double) +
           index_.capacity() * PriorityIndex::kSlotBytes;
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

  size_t size_ = 0;       // entries in all
  size_t near_size_ = 0;  // entries in the buckets
  size_t far_size_ = 0;   // entries in the bins
  int64_t near_bin_ = 0;  // the bin of every bucket's priority, or later
  int64_t base_ = 0;      // bins_[i] is bin base_ + i
  std::vector<Bin> bins_ = std::vector<Bin>(kBins);
  Bin overflow_;  // bins from base_ + kBins on, in push order
  int64_t overflow_least_ = kNoBin;  // the least bin in overflow_
  RecycledArray<Segment> segments_;
  RecycledArray<FarBlock> far_blocks_;
  // The least priority's bucket, held here rather than in index_.
  uint64_t top_key_ = kNoKey;
  double heap_top_ = 0;
  Bucket top_{kNone, 0};
  std::vector<double> heap_;  // distinct priorities, min-heap
  PriorityIndex index_;       // every bucket but the top
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_OPEN_LIST_H_

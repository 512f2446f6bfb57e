// OpenList: the priority queue of a best-first search over arena nodes.
//
// Entries are 16 bytes: a priority and a 64-bit tie key. The tie rule (the
// order among equal priorities, compared as exact doubles) is deterministic:
// the deeper node first, then the node created first (lower arena index).
// Deeper-first keeps the many equal-cost prefixes of BDM from being expanded
// breadth-first; index order makes the result independent of the heap's
// internal layout.
//
// A binary min-heap in a std::vector; Push/Pop never allocate while
// size() < capacity(). Not thread-safe.
#ifndef KPLAN_CORE_PLANNING_OPEN_LIST_H_
#define KPLAN_CORE_PLANNING_OPEN_LIST_H_

#include <cstddef>
#include <cstdint>
#include <vector>

namespace kplan {

struct OpenEntry {
  double priority;
  uint64_t tie;  // (kMaxDepth - depth) << 32 | node index

  uint32_t node() const { return static_cast<uint32_t>(tie); }
};
static_assert(sizeof(OpenEntry) == 16);

class OpenList {
 public:
  static constexpr uint32_t kMaxDepth = 0xFFFFFFFFu;

  static OpenEntry MakeEntry(double priority, uint32_t depth, uint32_t node) {
    return OpenEntry{priority,
                     (uint64_t{kMaxDepth - depth} << 32) | uint64_t{node}};
  }

  bool empty() const { return heap_.empty(); }
  size_t size() const { return heap_.size(); }
  size_t capacity() const { return heap_.capacity(); }
  void reserve(size_t n) { heap_.reserve(n); }
  size_t bytes() const { return heap_.capacity() * sizeof(OpenEntry); }
  const OpenEntry& top() const { return heap_.front(); }

  void Push(OpenEntry e) {
    size_t i = heap_.size();
    heap_.push_back(e);
    while (i > 0) {
      const size_t parent = (i - 1) / 2;
      if (!Less(e, heap_[parent])) break;
      heap_[i] = heap_[parent];
      i = parent;
    }
    heap_[i] = e;
  }

  // REQUIRES: !empty().
  OpenEntry Pop() {
    const OpenEntry top = heap_.front();
    const OpenEntry last = heap_.back();
    heap_.pop_back();
    const size_t n = heap_.size();
    if (n == 0) return top;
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
    return top;
  }

  void Clear() { heap_.clear(); }

  static bool Less(const OpenEntry& a, const OpenEntry& b) {
    if (a.priority != b.priority) return a.priority < b.priority;
    return a.tie < b.tie;
  }

 private:
  std::vector<OpenEntry> heap_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_OPEN_LIST_H_

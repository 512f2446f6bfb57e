// PriorityIndex: the open list's map from a priority (the bits of a double)
// to its bucket's state, built for one cache miss per lookup.
//
// Open addressing with linear probing over 16-byte slots that hold the key
// and the value side by side (a lookup reads one cache line, where a
// control-byte table reads two), at most half full, Fibonacci hashing of the
// key's bits; erasing shifts the following slots back, so there are no
// tombstones and no rehash without growth. Keys are any 64-bit patterns but
// kEmptyKey. Growth doubles the slots (a std::vector: std::bad_alloc when out
// of memory, like the other per-priority containers).
//
// Not thread-safe.
#ifndef KPLAN_CORE_PLANNING_PRIORITY_INDEX_H_
#define KPLAN_CORE_PLANNING_PRIORITY_INDEX_H_

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace kplan {

class PriorityIndex {
 public:
  static constexpr uint64_t kEmptyKey = ~uint64_t{0};
  struct Value {
    uint32_t segment;
    uint32_t count;
  };
  static constexpr size_t kSlotBytes = 16;

  PriorityIndex() { Rehash(kMinSlots); }

  size_t size() const { return size_; }
  size_t capacity() const { return slots_.capacity(); }
  // Whether `keys` more insertions fit without growing.
  bool HasRoom(size_t keys) const {
    return 2 * (size_ + keys) <= slots_.size();
  }

  // The value of `key`, inserted as `init` if absent; second: whether it was
  // inserted. The reference is valid until the next insertion or erasure.
  // REQUIRES: key != kEmptyKey.
  std::pair<Value*, bool> FindOrInsert(uint64_t key, Value init) {
    if (2 * (size_ + 1) > slots_.size()) Rehash(2 * slots_.size());
    size_t i = Home(key);
    while (slots_[i].key != kEmptyKey) {
      if (slots_[i].key == key) return {&slots_[i].value, false};
      i = (i + 1) & mask_;
    }
    slots_[i] = Slot{key, init};
    ++size_;
    return {&slots_[i].value, true};
  }

  // Removes `key` and returns its value. REQUIRES: key is present.
  Value Take(uint64_t key) {
    size_t i = Home(key);
    while (slots_[i].key != key) i = (i + 1) & mask_;
    const Value value = slots_[i].value;
    // Backward shift: move up every later slot of the run that may live in
    // the hole, so lookups never meet a gap inside a run.
    size_t hole = i;
    for (size_t j = (i + 1) & mask_; slots_[j].key != kEmptyKey;
         j = (j + 1) & mask_) {
      const size_t home = Home(slots_[j].key);
      // Slot j may move to the hole iff its home is not in (hole, j].
      if (((j - home) & mask_) >= ((j - hole) & mask_)) {
        slots_[hole] = slots_[j];
        hole = j;
      }
    }
    slots_[hole].key = kEmptyKey;
    --size_;
    return value;
  }

  // Starts fetching the slot a lookup of `key` reads first.
  void Prefetch(uint64_t key) const { __builtin_prefetch(&slots_[Home(key)]); }

 private:
  static constexpr size_t kMinSlots = 64;
  struct Slot {
    uint64_t key;
    Value value;
  };
  static_assert(sizeof(Slot) == kSlotBytes);

  size_t Home(uint64_t key) const {
    return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  void Rehash(size_t slots) {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(slots, Slot{kEmptyKey, Value{0, 0}});
    mask_ = slots - 1;
    shift_ = 64 - __builtin_ctzll(slots);
    for (const Slot& s : old) {
      if (s.key == kEmptyKey) continue;
      size_t i = Home(s.key);
      while (slots_[i].key != kEmptyKey) i = (i + 1) & mask_;
      slots_[i] = s;
    }
  }

  std::vector<Slot> slots_;
  size_t mask_ = 0;
  int shift_ = 64;
  size_t size_ = 0;
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_PRIORITY_INDEX_H_

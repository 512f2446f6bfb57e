// RecycledArray<T>: a ChunkedArray<T> of fixed-size records that are taken
// and given back one at a time; given-back records are reused before the
// array grows.
//
// The free list threads through the first 4 bytes of each free record (a
// record's own link field, which a record in use keeps for itself), so it
// costs no memory. New() prefetches the next free record, whose link the
// following New() reads: records come back in scattered order, and that read
// would otherwise miss the cache. Allocation-free after Reserve(); without it
// New() grows the array and throws std::bad_alloc when out of memory, like
// ChunkedArray::PushBack. Not thread-safe.
#ifndef KPLAN_CORE_MEMORY_RECYCLED_ARRAY_H_
#define KPLAN_CORE_MEMORY_RECYCLED_ARRAY_H_

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/memory/chunk_pool.h"
#include "core/memory/chunked_array.h"

namespace kplan {

template <typename T>
class RecycledArray {
  static_assert(sizeof(T) >= sizeof(uint32_t));

 public:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  // pool: where the blocks come from (nullptr: own mappings); must outlive
  // the array.
  explicit RecycledArray(ChunkPool* pool = nullptr) : records_(pool) {}

  // Bytes reserved (whole blocks).
  size_t bytes() const { return records_.bytes(); }
  // Whether `extra` more New() calls need no growth.
  bool HasRoom(size_t extra) const {
    return free_count_ >= extra || records_.HasRoom(extra - free_count_);
  }
  // Bytes Reserve(extra) would add (whole blocks).
  size_t GrowthBytes(size_t extra) const {
    if (HasRoom(extra)) return 0;
    const size_t missing =
        extra - free_count_ - (records_.capacity() - records_.size());
    const size_t per_block = ChunkedArray<T>::kPerChunk;
    return (missing + per_block - 1) / per_block * ChunkedArray<T>::kChunkBytes;
  }
  // Grows until `extra` more New() calls fit; false when out of memory.
  bool Reserve(size_t extra) {
    while (!HasRoom(extra)) {
      if (!records_.Grow()) return false;
    }
    return true;
  }

  // Index of a record with arbitrary contents.
  uint32_t New() {
    if (free_ == kNone) return Fresh();
    const uint32_t r = free_;
    free_ = Link(r);
    --free_count_;
    if (free_ != kNone) __builtin_prefetch(&records_[free_]);
    return r;
  }
  // Gives record r back; its contents are lost.
  void Free(uint32_t r) {
    std::memcpy(&records_[r], &free_, sizeof(free_));
    free_ = r;
    ++free_count_;
  }

  T& operator[](uint32_t r) { return records_[r]; }
  const T& operator[](uint32_t r) const { return records_[r]; }

 private:
  // Out of line: the rare growth path stays out of New()'s callers.
  [[gnu::noinline]] uint32_t Fresh() {
    return static_cast<uint32_t>(records_.PushBackUninitialized());
  }
  uint32_t Link(uint32_t r) const {
    uint32_t link;
    std::memcpy(&link, &records_[r], sizeof(link));
    return link;
  }

  ChunkedArray<T> records_;
  uint32_t free_ = kNone;  // head of the given-back records
  size_t free_count_ = 0;
};

}  // namespace kplan

#endif  // KPLAN_CORE_MEMORY_RECYCLED_ARRAY_H_

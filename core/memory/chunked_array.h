// ChunkedArray<T>: an index-addressed array of trivially copyable T kept in
// ChunkPool-sized blocks.
//
// Growing adds a block and never moves or copies an element, so there is no
// doubling that copies into fresh pages, and the bytes reserved exceed the
// bytes used by less than one block. Blocks come from, and go back to, an
// optional ChunkPool shared across searches (so a search reuses the pages an
// earlier one faulted in); without a pool each block is its own mapping.
// Indexing is one division by a constant and two loads.
//
// Appending is allocation-free once HasRoom(): callers on a hot path Grow()
// ahead (and stop cleanly when it fails), so memory limits hold without
// exceptions. Not thread-safe; movable, not copyable.
#ifndef KPLAN_CORE_MEMORY_CHUNKED_ARRAY_H_
#define KPLAN_CORE_MEMORY_CHUNKED_ARRAY_H_

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/memory/chunk_pool.h"

namespace kplan {

template <typename T>
class ChunkedArray {
  static_assert(std::is_trivially_copyable_v<T>);
  static_assert(sizeof(T) <= ChunkPool::kChunkBytes);

 public:
  static constexpr size_t kChunkBytes = ChunkPool::kChunkBytes;
  static constexpr size_t kPerChunk = kChunkBytes / sizeof(T);

  // pool: where blocks come from and go back to (nullptr: own mappings);
  // must outlive the array.
  explicit ChunkedArray(ChunkPool* pool = nullptr) : pool_(pool) {}
  ~ChunkedArray() { ReleaseAll(); }
  ChunkedArray(const ChunkedArray&) = delete;
  ChunkedArray& operator=(const ChunkedArray&) = delete;
  ChunkedArray(ChunkedArray&& other) noexcept
      : pool_(other.pool_),
        size_(std::exchange(other.size_, 0)),
        chunks_(std::move(other.chunks_)) {
    other.chunks_.clear();
  }
  ChunkedArray& operator=(ChunkedArray&& other) noexcept {
    if (this != &other) {
      ReleaseAll();
      pool_ = other.pool_;
      size_ = std::exchange(other.size_, 0);
      chunks_ = std::move(other.chunks_);
      other.chunks_.clear();
    }
    return *this;
  }

  size_t size() const { return size_; }
  size_t capacity() const { return chunks_.size() * kPerChunk; }
  // Bytes reserved (whole blocks).
  size_t bytes() const { return chunks_.size() * kChunkBytes; }
  bool HasRoom(size_t extra) const { return size_ + extra <= capacity(); }

  // Adds one block; false when out of memory.
  bool Grow() {
    void* chunk = pool_ != nullptr ? pool_->Take() : ChunkPool::Allocate();
    if (chunk == nullptr) return false;
    chunks_.push_back(chunk);
    return true;
  }
  // Grows until `extra` more elements fit; false when out of memory.
  bool Reserve(size_t extra) {
    while (!HasRoom(extra)) {
      if (!Grow()) return false;
    }
    return true;
  }

  // REQUIRES: HasRoom(1). Returns the new element's index.
  size_t Append(const T& value) {
    const size_t i = size_++;
    (*this)[i] = value;
    return i;
  }

  // Append() of an element the caller then writes through operator[].
  // REQUIRES: HasRoom(1).
  size_t AppendUninitialized() { return size_++; }

  // Append() that grows first when full and, like std::vector::push_back,
  // throws std::bad_alloc when out of memory: for callers that did not
  // reserve ahead.
  size_t PushBack(const T& value) {
    if (!HasRoom(1) && !Grow()) throw std::bad_alloc();
    return Append(value);
  }

  // PushBack() of an element with arbitrary contents (T is trivially
  // copyable): nothing is written, so the caller's stores are the only ones.
  size_t PushBackUninitialized() {
    if (!HasRoom(1) && !Grow()) throw std::bad_alloc();
    return size_++;
  }

  // REQUIRES: i < capacity(). Elements past size() hold arbitrary bytes
  // until written.
  T& operator[](size_t i) {
    return static_cast<T*>(chunks_[i / kPerChunk])[i % kPerChunk];
  }
  const T& operator[](size_t i) const {
    return static_cast<const T*>(chunks_[i / kPerChunk])[i % kPerChunk];
  }

  // Block c: the elements c * kPerChunk up to (c + 1) * kPerChunk, for a
  // caller that numbers its elements by block and slot. REQUIRES: c <
  // capacity() / kPerChunk.
  T* chunk(size_t c) { return static_cast<T*>(chunks_[c]); }
  const T* chunk(size_t c) const { return static_cast<const T*>(chunks_[c]); }

  // Forgets every element and keeps the blocks.
  void Clear() { size_ = 0; }

 private:
  void ReleaseAll() {
    for (void* chunk : chunks_) {
      if (pool_ != nullptr) {
        pool_->Give(chunk);
      } else {
        ChunkPool::Free(chunk);
      }
    }
    chunks_.clear();
    size_ = 0;
  }

  ChunkPool* pool_;
  size_t size_ = 0;
  std::vector<void*> chunks_;  // owned blocks
};

}  // namespace kplan

#endif  // KPLAN_CORE_MEMORY_CHUNKED_ARRAY_H_

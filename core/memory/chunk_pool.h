// ChunkPool: a bounded, thread-safe free list of the 2 MiB blocks that
// ChunkedArray (a search's nodes, BDM chain and open-list segments) stores
// its elements in, shared by the searches of one process.
//
// A search touches every byte of its blocks once. Fresh blocks cost a page
// fault and the kernel's zeroing of every page, which made a served COPS
// search about 2.5x slower than the same search on a warm heap; a finished
// search gives its blocks back here and the next search reuses those already
// mapped pages. At most max_bytes() stay retained; beyond that, blocks go
// back to the system at once. ReleaseIdle(), called periodically, returns
// the blocks no search needed since the previous call, so an idle process
// shrinks back to its live memory.
//
// Prefault() takes blocks ahead of any search and touches every page, so
// that even a process's first search finds its memory mapped and backed
// (this is most of a cold search's extra time where page faults are dear);
// ReleaseIdle() keeps at least that many.
//
// Retained blocks are not charged to any search's memory budget: an owner
// bounding total memory adds max_bytes() to its sum. Blocks are 2 MiB
// aligned; on Linux each is its own mapping (advised as a transparent huge
// page), elsewhere from std::aligned_alloc. They hold arbitrary bytes when
// handed out.
#ifndef KPLAN_CORE_MEMORY_CHUNK_POOL_H_
#define KPLAN_CORE_MEMORY_CHUNK_POOL_H_

#include <cstddef>
#include <mutex>
#include <vector>

namespace kplan {

class ChunkPool {
 public:
  static constexpr size_t kChunkBytes = size_t{2} << 20;

  // max_bytes 0: retain nothing (every block is allocated and freed).
  explicit ChunkPool(size_t max_bytes) : max_chunks_(max_bytes / kChunkBytes) {}
  ~ChunkPool();
  ChunkPool(const ChunkPool&) = delete;
  ChunkPool& operator=(const ChunkPool&) = delete;

  // A block of kChunkBytes (a retained one if any), or nullptr when out of
  // memory.
  void* Take();
  // Retains `chunk` (from Take or Allocate) if there is room, else frees it.
  void Give(void* chunk);

  // Without a pool: a fresh block (nullptr when out of memory), and its
  // release. A block may move between the two ways.
  static void* Allocate();
  static void Free(void* chunk);

  // Maps and touches up to `bytes` of blocks (at most max_bytes() retained
  // in all) and keeps them: ReleaseIdle() never goes below the blocks
  // prefaulted. Returns the bytes added; fewer when out of memory.
  size_t Prefault(size_t bytes);

  // Frees the retained blocks that no Take() needed since the previous call
  // (the free list's low-water mark), down to the prefaulted count; returns
  // how many.
  size_t ReleaseIdle();

  size_t max_bytes() const { return max_chunks_ * kChunkBytes; }
  size_t retained_bytes() const;

 private:
  const size_t max_chunks_;
  mutable std::mutex mu_;
  std::vector<void*> free_;  // guarded by mu_
  size_t low_water_ = 0;     // guarded by mu_; min free_.size() since release
  size_t kept_ = 0;          // guarded by mu_; blocks ReleaseIdle() keeps
};

}  // namespace kplan

#endif  // KPLAN_CORE_MEMORY_CHUNK_POOL_H_

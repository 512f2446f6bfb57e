#include "core/memory/chunk_pool.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace kplan {

ChunkPool::~ChunkPool() {
  for (void* p : free_) Free(p);
}

// On Linux each block is its own 2 MiB-aligned mapping, so Free() returns it
// to the system whatever the allocator's settings, and the kernel can back
// it by one transparent huge page (one fault per 2 MiB instead of 512).
#if defined(__linux__)
void* ChunkPool::Allocate() {
  const size_t span = 2 * kChunkBytes;
  void* raw = mmap(nullptr, span, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const uintptr_t start = reinterpret_cast<uintptr_t>(raw);
  const uintptr_t aligned = (start + kChunkBytes - 1) & ~(kChunkBytes - 1);
  if (aligned > start) munmap(raw, aligned - start);
  if (const uintptr_t end = aligned + kChunkBytes; end < start + span) {
    munmap(reinterpret_cast<void*>(end), start + span - end);
  }
  void* p = reinterpret_cast<void*>(aligned);
#if defined(MADV_HUGEPAGE)
  madvise(p, kChunkBytes, MADV_HUGEPAGE);
#endif
  return p;
}

void ChunkPool::Free(void* chunk) {
  if (chunk != nullptr) munmap(chunk, kChunkBytes);
}
#else
void* ChunkPool::Allocate() {
  return std::aligned_alloc(kChunkBytes, kChunkBytes);
}

void ChunkPool::Free(void* chunk) { std::free(chunk); }
#endif

void* ChunkPool::Take() {
  {
    std::lock_guard lock(mu_);
    if (!free_.empty()) {
      void* p = free_.back();
      free_.pop_back();
      low_water_ = std::min(low_water_, free_.size());
      return p;
    }
  }
  return Allocate();
}

void ChunkPool::Give(void* chunk) {
  if (chunk == nullptr) return;
  {
    std::lock_guard lock(mu_);
    if (free_.size() < max_chunks_) {
      free_.push_back(chunk);
      return;
    }
  }
  Free(chunk);
}

size_t ChunkPool::Prefault(size_t bytes) {
  size_t added = 0;
  while (added + kChunkBytes <= bytes) {
    {
      std::lock_guard lock(mu_);
      if (free_.size() >= max_chunks_) break;
    }
    void* chunk = Allocate();
    if (chunk == nullptr) break;
    // One write per 4 KiB page faults it in (a whole huge page at once where
    // the kernel backs the block by one).
    auto* bytes_of = static_cast<volatile char*>(chunk);
    for (size_t off = 0; off < kChunkBytes; off += 4096) bytes_of[off] = 0;
    std::lock_guard lock(mu_);
    if (free_.size() >= max_chunks_) {
      Free(chunk);
      break;
    }
    free_.push_back(chunk);
    ++kept_;
    added += kChunkBytes;
  }
  return added;
}

size_t ChunkPool::ReleaseIdle() {
  std::vector<void*> idle;
  {
    std::lock_guard lock(mu_);
    // The last-given blocks are the warmest; the low-water mark counts the
    // ones at the bottom that stayed unused the whole interval. Prefaulted
    // blocks stay, however idle.
    const size_t spare = free_.size() > kept_ ? free_.size() - kept_ : 0;
    const size_t n = std::min(low_water_, spare);
    idle.assign(free_.begin(), free_.begin() + n);
    free_.erase(free_.begin(), free_.begin() + n);
    low_water_ = free_.size();
  }
  for (void* p : idle) Free(p);
  return idle.size();
}

size_t ChunkPool::retained_bytes() const {
  std::lock_guard lock(mu_);
  return free_.size() * kChunkBytes;
}

}  // namespace kplan

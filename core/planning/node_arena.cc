#include "core/planning/node_arena.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace kplan {

NodeArena::Chunk NodeArena::NewChunk() {
  void* p = std::aligned_alloc(kChunkBytes, kChunkBytes);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (p != nullptr) madvise(p, kChunkBytes, MADV_HUGEPAGE);
#endif
  return Chunk(p);
}

bool NodeArena::Grow() {
  if (capacity() + kNodesPerChunk > kMaxNodes) return false;
  Chunk chunk = NewChunk();
  if (chunk == nullptr) return false;
  nodes_.push_back(std::move(chunk));
  while (with_payload_ &&
         payload_.size() * size_t{kPayloadPerChunk} < capacity()) {
    Chunk p = NewChunk();
    if (p == nullptr) return false;
    payload_.push_back(std::move(p));
  }
  return true;
}

}  // namespace kplan

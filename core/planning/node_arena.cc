#include "core/planning/node_arena.h"

namespace kplan {

NodeArena::~NodeArena() {
  for (void* p : nodes_) Release(p);
  for (void* p : payload_) Release(p);
}

void* NodeArena::NewChunk() {
  return pool_ != nullptr ? pool_->Take() : ChunkPool::Allocate();
}

void NodeArena::Release(void* chunk) {
  if (pool_ != nullptr) {
    pool_->Give(chunk);
  } else {
    ChunkPool::Free(chunk);
  }
}

bool NodeArena::Grow() {
  if (capacity() + kNodesPerChunk > kMaxNodes) return false;
  void* chunk = NewChunk();
  if (chunk == nullptr) return false;
  nodes_.push_back(chunk);
  while (with_payload_ &&
         payload_.size() * size_t{kPayloadPerChunk} < capacity()) {
    void* p = NewChunk();
    if (p == nullptr) return false;
    payload_.push_back(p);
  }
  return true;
}

}  // namespace kplan

// NodeArena: the search tree's nodes, addressed by uint32 index.
//
// A node is 40 bytes (the incremental BDM state, the parent's index, and the
// state and action packed in 32 bits); the tree is kept through parent
// indices, never through copied sequences. Optionally one double per node
// rides along (the Psi solver's reward lost so far). Storage is a list of
// 2 MiB chunks (52,428 nodes each; on Linux advised as transparent huge
// pages, which cuts page faults), so growing never moves or copies nodes and
// the bytes reserved exceed the bytes used by less than one chunk. Chunks
// come from, and return to, an optional ChunkPool shared across searches.
//
// Not thread-safe.
#ifndef KPLAN_CORE_PLANNING_NODE_ARENA_H_
#define KPLAN_CORE_PLANNING_NODE_ARENA_H_

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "core/complexity/incremental_bdm.h"
#include "core/planning/chunk_pool.h"

namespace kplan {

struct SearchNode {
  BdmPrefix prefix;       // t = prefix.length actions chosen so far
  uint32_t parent;        // arena index of the parent; kNoParent at the root
  uint32_t state_action;  // state << 4 | the action that led here

  static constexpr uint32_t kNoParent = 0xFFFFFFFFu;
  uint32_t state() const { return state_action >> 4; }
  int action() const { return static_cast<int>(state_action & 0xF); }
};
static_assert(sizeof(SearchNode) == 40);
static_assert(std::is_trivially_copyable_v<SearchNode>);

class NodeArena {
 public:
  static constexpr size_t kChunkBytes = ChunkPool::kChunkBytes;
  static constexpr uint32_t kNodesPerChunk = kChunkBytes / sizeof(SearchNode);
  static constexpr uint32_t kPayloadPerChunk = kChunkBytes / sizeof(double);
  // Largest number of nodes (indices stay below SearchNode::kNoParent).
  static constexpr uint64_t kMaxNodes = uint64_t{0xFFFFFFFFu} - kNodesPerChunk;

  // pool: where chunks come from and go back to (nullptr: the heap); must
  // outlive the arena.
  NodeArena(bool with_payload, ChunkPool* pool)
      : with_payload_(with_payload), pool_(pool) {}
  ~NodeArena();
  NodeArena(const NodeArena&) = delete;
  NodeArena& operator=(const NodeArena&) = delete;

  size_t size() const { return size_; }
  size_t capacity() const { return nodes_.size() * size_t{kNodesPerChunk}; }
  // Bytes the next Grow() costs at most.
  size_t chunk_bytes() const {
    return with_payload_ ? 2 * kChunkBytes : kChunkBytes;
  }
  size_t bytes() const {
    return (nodes_.size() + payload_.size()) * kChunkBytes;
  }
  // Whether `extra` more nodes fit without growing.
  bool HasRoom(size_t extra) const { return size_ + extra <= capacity(); }
  // Adds a chunk. False if the arena is at kMaxNodes or out of memory.
  bool Grow();

  // REQUIRES: HasRoom(1).
  uint32_t Add(const SearchNode& node) {
    const uint32_t id = static_cast<uint32_t>(size_++);
    std::memcpy(&(*this)[id], &node, sizeof(SearchNode));
    return id;
  }
  SearchNode& operator[](uint32_t id) {
    return static_cast<SearchNode*>(
        nodes_[id / kNodesPerChunk])[id % kNodesPerChunk];
  }
  const SearchNode& operator[](uint32_t id) const {
    return static_cast<const SearchNode*>(
        nodes_[id / kNodesPerChunk])[id % kNodesPerChunk];
  }
  // REQUIRES: constructed with_payload, id < capacity().
  double& payload(uint32_t id) {
    return static_cast<double*>(
        payload_[id / kPayloadPerChunk])[id % kPayloadPerChunk];
  }

 private:
  void* NewChunk();
  // Returns a chunk to the pool or the heap.
  void Release(void* chunk);

  const bool with_payload_;
  ChunkPool* const pool_;
  size_t size_ = 0;
  std::vector<void*> nodes_;  // owned chunks
  std::vector<void*> payload_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_NODE_ARENA_H_

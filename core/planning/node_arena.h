// NodeArena: the search tree's expanded nodes, addressed by uint32 index.
//
// A node is 40 bytes (the incremental BDM state, the parent's index, and the
// state and action packed in 32 bits); the tree is kept through parent
// indices, never through copied sequences. Optionally one double per node
// rides along (the Psi solver's reward lost so far). Storage is a
// ChunkedArray of 2 MiB chunks (52,428 nodes each; on Linux advised as
// transparent huge pages, which cuts page faults), so growing never moves or
// copies nodes. Chunks come from, and return to, an optional ChunkPool
// shared across searches.
//
// Not thread-safe.
#ifndef KPLAN_CORE_PLANNING_NODE_ARENA_H_
#define KPLAN_CORE_PLANNING_NODE_ARENA_H_

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "core/complexity/incremental_bdm.h"
#include "core/memory/chunk_pool.h"
#include "core/memory/chunked_array.h"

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
  static constexpr uint32_t kNodesPerChunk =
      ChunkedArray<SearchNode>::kPerChunk;
  // Largest number of nodes (indices stay below SearchNode::kNoParent).
  static constexpr uint64_t kMaxNodes = uint64_t{0xFFFFFFFFu} - kNodesPerChunk;

  // pool: where chunks come from and go back to (nullptr: own mappings);
  // must outlive the arena.
  NodeArena(bool with_payload, ChunkPool* pool)
      : with_payload_(with_payload), nodes_(pool), payload_(pool) {}

  size_t size() const { return nodes_.size(); }
  size_t capacity() const { return nodes_.capacity(); }
  // Bytes the next Grow() costs at most.
  size_t chunk_bytes() const {
    return with_payload_ ? 2 * kChunkBytes : kChunkBytes;
  }
  size_t bytes() const { return nodes_.bytes() + payload_.bytes(); }
  // Whether `extra` more nodes fit without growing.
  bool HasRoom(size_t extra) const { return nodes_.HasRoom(extra); }
  // Adds a chunk. False if the arena is at kMaxNodes or out of memory.
  bool Grow() {
    if (capacity() + kNodesPerChunk > kMaxNodes || !nodes_.Grow()) {
      return false;
    }
    return !with_payload_ || payload_.Reserve(capacity());
  }

  // Adds a node the caller then writes in place (a node copied in whole
  // from the stack would read narrow stores back as wide loads).
  // REQUIRES: HasRoom(1).
  uint32_t AddUninitialized() {
    return static_cast<uint32_t>(nodes_.AppendUninitialized());
  }
  SearchNode& operator[](uint32_t id) { return nodes_[id]; }
  const SearchNode& operator[](uint32_t id) const { return nodes_[id]; }
  // REQUIRES: constructed with_payload, id < capacity().
  double& payload(uint32_t id) { return payload_[id]; }

 private:
  const bool with_payload_;
  ChunkedArray<SearchNode> nodes_;
  ChunkedArray<double> payload_;  // indexed like nodes_, size() stays 0
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_NODE_ARENA_H_

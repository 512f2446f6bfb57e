// NodeArena: the search tree's expanded nodes, addressed by uint32 index.
//
// A node is 40 bytes (the incremental BDM state, the parent's index, and the
// state and action packed in 32 bits by SearchNode::StateAction); the tree is
// kept through parent indices, never through copied sequences. An index is a
// chunk number and a slot in it (chunk << 16 | slot), so finding a node is a
// shift and a mask, not a division by the 52,428 nodes a chunk holds: the
// parent's address is on the critical path of every expansion. Optionally one
// double per node rides along (the Psi solver's reward lost so far). Storage is
// a ChunkedArray of 2 MiB chunks (52,428 nodes each; on Linux advised as
// transparent huge pages, which cuts page faults), so growing never moves or
// copies nodes. Chunks come from, and return to, an optional ChunkPool
// shared across searches.
//
// Not thread-safe.
#ifndef KPLAN_CORE_PLANNING_NODE_ARENA_H_
#define KPLAN_CORE_PLANNING_NODE_ARENA_H_

#include <algorithm>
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
  uint32_t state_action;  // StateAction(state, the action that led here)

  static constexpr uint32_t kNoParent = 0xFFFFFFFFu;
  // Actions are symbols of at most kMaxAlphabet = 16 letters: 4 bits.
  static constexpr int kActionBits = 4;
  static constexpr uint32_t kActionMask = (uint32_t{1} << kActionBits) - 1;

  // The one packing of a state and an action (0 at the root) in 32 bits;
  // REQUIRES: state < 2^28, action < 16.
  static constexpr uint32_t StateAction(uint32_t state, int action) {
    return state << kActionBits | static_cast<uint32_t>(action);
  }
  static constexpr uint32_t StateOf(uint32_t state_action) {
    return state_action >> kActionBits;
  }
  static constexpr int ActionOf(uint32_t state_action) {
    return static_cast<int>(state_action & kActionMask);
  }
  uint32_t state() const { return StateOf(state_action); }
  int action() const { return ActionOf(state_action); }
};
static_assert(sizeof(SearchNode) == 40);
static_assert(std::is_trivially_copyable_v<SearchNode>);

class NodeArena {
 public:
  static constexpr size_t kChunkBytes = ChunkPool::kChunkBytes;
  static constexpr uint32_t kNodesPerChunk =
      ChunkedArray<SearchNode>::kPerChunk;
  static constexpr int kSlotBits = 16;
  static constexpr uint32_t kSlotMask = (uint32_t{1} << kSlotBits) - 1;
  static_assert(kNodesPerChunk <= kSlotMask);
  // Largest number of nodes: 65,536 chunks (indices stay below
  // SearchNode::kNoParent, whose slot no chunk has).
  static constexpr uint64_t kMaxNodes = uint64_t{kNodesPerChunk}
                                        << (32 - kSlotBits);

  // pool: where chunks come from and go back to (nullptr: own mappings);
  // must outlive the arena. max_chunks (at most the default) caps Grow().
  NodeArena(bool with_payload, ChunkPool* pool,
            uint32_t max_chunks = kMaxNodes / kNodesPerChunk)
      : with_payload_(with_payload),
        max_nodes_(std::min<uint64_t>(kMaxNodes,
                                      uint64_t{max_chunks} * kNodesPerChunk)),
        nodes_(pool),
        payload_(pool) {}

  size_t size() const { return nodes_.size(); }
  size_t capacity() const { return nodes_.capacity(); }
  // Bytes the next Grow() costs at most.
  size_t chunk_bytes() const {
    return with_payload_ ? 2 * kChunkBytes : kChunkBytes;
  }
  size_t bytes() const { return nodes_.bytes() + payload_.bytes(); }
  // Whether `extra` more nodes fit without growing.
  bool HasRoom(size_t extra) const { return nodes_.HasRoom(extra); }
  uint64_t max_nodes() const { return max_nodes_; }
  // Adds a chunk. False if the arena is at max_nodes() or out of memory.
  bool Grow() {
    if (capacity() + kNodesPerChunk > max_nodes_ || !nodes_.Grow()) {
      return false;
    }
    return !with_payload_ || payload_.Reserve(capacity());
  }

  // Adds a node the caller then writes in place (a node copied in whole
  // from the stack would read narrow stores back as wide loads).
  // REQUIRES: HasRoom(1).
  uint32_t AddUninitialized() {
    nodes_.AppendUninitialized();
    const uint32_t id = next_id_++;
    if ((next_id_ & kSlotMask) == kNodesPerChunk) {
      next_id_ = (id | kSlotMask) + 1;  // slot 0 of the next chunk
    }
    return id;
  }
  SearchNode& operator[](uint32_t id) {
    return nodes_.chunk(id >> kSlotBits)[id & kSlotMask];
  }
  const SearchNode& operator[](uint32_t id) const {
    return nodes_.chunk(id >> kSlotBits)[id & kSlotMask];
  }
  // REQUIRES: constructed with_payload, id returned by AddUninitialized().
  double& payload(uint32_t id) {
    return payload_[size_t{id >> kSlotBits} * kNodesPerChunk +
                    (id & kSlotMask)];
  }

 private:
  const bool with_payload_;
  const uint64_t max_nodes_;
  uint32_t next_id_ = 0;  // the next node's index
  ChunkedArray<SearchNode> nodes_;
  ChunkedArray<double> payload_;  // indexed like nodes_, size() stays 0
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_NODE_ARENA_H_

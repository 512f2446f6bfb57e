// NodeArena: indices are chunk and slot, unique across chunk boundaries, and
// every node and payload keeps what was written to it.
#include "core/planning/node_arena.h"

#include <cstdint>
#include <set>
#include <vector>

#include "core/memory/chunk_pool.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

TEST(NodeArenaTest, IndicesSpanChunksAndKeepTheirNodes) {
  ChunkPool pool(0);
  NodeArena arena(/*with_payload=*/true, &pool);
  const uint32_t n = 2 * NodeArena::kNodesPerChunk + 7;  // three chunks
  std::vector<uint32_t> ids;
  for (uint32_t i = 0; i < n; ++i) {
    if (!arena.HasRoom(1)) {
      ASSERT_TRUE(arena.Grow());
    }
    const uint32_t id = arena.AddUninitialized();
    arena[id] = SearchNode{BdmPrefix{}, i, i * 16 + 3};
    arena.payload(id) = 0.5 * i;
    ids.push_back(id);
  }
  EXPECT_EQ(arena.size(), n);
  EXPECT_EQ(std::set<uint32_t>(ids.begin(), ids.end()).size(), n);
  // The last node of a chunk, then slot 0 of the next one.
  const uint32_t last = NodeArena::kNodesPerChunk - 1;
  EXPECT_EQ(ids[last], last);
  EXPECT_EQ(ids[last + 1], uint32_t{1} << NodeArena::kSlotBits);
  for (uint32_t i = 0; i < n; ++i) {
    ASSERT_NE(ids[i], SearchNode::kNoParent);
    EXPECT_EQ(arena[ids[i]].parent, i);
    EXPECT_EQ(arena[ids[i]].state(), i);
    EXPECT_EQ(arena[ids[i]].action(), 3);
    EXPECT_EQ(arena.payload(ids[i]), 0.5 * i);
  }
}

TEST(NodeArenaTest, StopsGrowingAtMaxNodes) {
  // The largest index the last chunk can hand out stays below kNoParent.
  constexpr uint64_t kLastChunk =
      NodeArena::kMaxNodes / NodeArena::kNodesPerChunk - 1;
  constexpr uint64_t kLargest =
      kLastChunk << NodeArena::kSlotBits | (NodeArena::kNodesPerChunk - 1);
  EXPECT_LT(kLargest, uint64_t{SearchNode::kNoParent});
  EXPECT_EQ(kLastChunk, 0xFFFFu);
  ChunkPool pool(0);
  EXPECT_EQ(NodeArena(false, &pool).max_nodes(), NodeArena::kMaxNodes);

  // Grow() refuses the chunk past the cap (here two chunks: kMaxNodes'
  // 65,536 would map 128 GiB) and the arena keeps what it has.
  NodeArena arena(/*with_payload=*/true, &pool, /*max_chunks=*/2);
  EXPECT_EQ(arena.max_nodes(), 2u * NodeArena::kNodesPerChunk);
  ASSERT_TRUE(arena.Grow());
  ASSERT_TRUE(arena.Grow());
  EXPECT_FALSE(arena.Grow());
  EXPECT_EQ(arena.capacity(), 2u * NodeArena::kNodesPerChunk);
  uint32_t last = 0;
  while (arena.HasRoom(1)) {
    last = arena.AddUninitialized();
    arena[last].parent = last;
    arena.payload(last) = 1.0;
  }
  EXPECT_EQ(arena.size(), 2u * NodeArena::kNodesPerChunk);
  EXPECT_EQ(last, (uint32_t{1} << NodeArena::kSlotBits) |
                      (NodeArena::kNodesPerChunk - 1));
  EXPECT_FALSE(arena.Grow());
  EXPECT_EQ(arena.capacity(), 2u * NodeArena::kNodesPerChunk);
  EXPECT_EQ(arena[last].parent, last);
}

}  // namespace
}  // namespace kplan

// ChunkedArray: elements keep their addresses and values across growth,
// blocks go back to the pool (or the system), Clear keeps the blocks and a
// move hands them over.
#include "core/memory/chunked_array.h"

#include <cstdint>
#include <utility>

#include "gtest/gtest.h"

namespace kplan {
namespace {

struct Entry {
  uint64_t a;
  uint32_t b;
  uint32_t c;
  uint32_t d;
};  // 24 bytes: a block holds a count that is not a power of two

TEST(ChunkedArrayTest, GrowingNeverMovesAnElement) {
  ChunkedArray<Entry> array;
  constexpr size_t kPer = ChunkedArray<Entry>::kPerChunk;
  EXPECT_EQ(kPer, ChunkPool::kChunkBytes / 24);
  EXPECT_EQ(array.capacity(), 0u);
  EXPECT_FALSE(array.HasRoom(1));
  const size_t n = 2 * kPer + 5;  // three blocks
  ASSERT_TRUE(array.Reserve(n));
  EXPECT_EQ(array.bytes(), 3 * ChunkPool::kChunkBytes);
  const Entry* first = nullptr;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t v = static_cast<uint32_t>(i);
    EXPECT_EQ(array.Append(Entry{i, v, v + 1, v + 2}), i);
    if (i == 0) first = &array[0];
  }
  EXPECT_EQ(array.size(), n);
  EXPECT_EQ(&array[0], first);
  // Elements on both sides of every block boundary.
  for (size_t i : {size_t{0}, kPer - 1, kPer, 2 * kPer - 1, 2 * kPer, n - 1}) {
    EXPECT_EQ(array[i].a, i);
    EXPECT_EQ(array[i].d, i + 2);
  }
}

TEST(ChunkedArrayTest, PushBackGrowsWhenFull) {
  ChunkedArray<uint32_t> array;
  constexpr size_t kPer = ChunkedArray<uint32_t>::kPerChunk;
  for (size_t i = 0; i <= kPer; ++i) {
    EXPECT_EQ(array.PushBack(static_cast<uint32_t>(i)), i);
  }
  EXPECT_EQ(array.bytes(), 2 * ChunkPool::kChunkBytes);
  EXPECT_EQ(array[kPer], kPer);
}

TEST(ChunkedArrayTest, BlocksGoBackToThePoolAndClearKeepsThem) {
  ChunkPool pool(8 * ChunkPool::kChunkBytes);
  {
    ChunkedArray<uint32_t> array(&pool);
    ASSERT_TRUE(array.Reserve(ChunkedArray<uint32_t>::kPerChunk + 1));
    EXPECT_EQ(array.bytes(), 2 * ChunkPool::kChunkBytes);
    array.Append(7);
    array.Clear();
    EXPECT_EQ(array.size(), 0u);
    EXPECT_EQ(array.bytes(), 2 * ChunkPool::kChunkBytes);
    EXPECT_EQ(pool.retained_bytes(), 0u);
  }
  EXPECT_EQ(pool.retained_bytes(), 2 * ChunkPool::kChunkBytes);
  ChunkedArray<uint32_t> again(&pool);
  ASSERT_TRUE(again.Grow());
  EXPECT_EQ(pool.retained_bytes(), ChunkPool::kChunkBytes);
}

TEST(ChunkedArrayTest, MoveHandsTheBlocksOver) {
  ChunkPool pool(8 * ChunkPool::kChunkBytes);
  ChunkedArray<uint32_t> a(&pool);
  ASSERT_TRUE(a.Grow());
  a.Append(41);
  a.Append(42);
  ChunkedArray<uint32_t> b(std::move(a));
  EXPECT_EQ(a.size(), 0u);  // NOLINT(bugprone-use-after-move): defined empty
  EXPECT_EQ(a.bytes(), 0u);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[1], 42u);
  ChunkedArray<uint32_t> c(&pool);
  ASSERT_TRUE(c.Grow());
  c = std::move(b);  // c's own block goes back to the pool
  EXPECT_EQ(pool.retained_bytes(), ChunkPool::kChunkBytes);
  EXPECT_EQ(c[0], 41u);
  EXPECT_EQ(c.bytes(), ChunkPool::kChunkBytes);
}

}  // namespace
}  // namespace kplan

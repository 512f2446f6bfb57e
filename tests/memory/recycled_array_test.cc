// RecycledArray: given-back records are reused (last given, first taken)
// before the array grows; Reserve() makes New() growth-free and GrowthBytes()
// says what it adds.
#include "core/memory/recycled_array.h"

#include <cstdint>
#include <set>
#include <vector>

#include "gtest/gtest.h"

namespace kplan {
namespace {

struct Record {
  uint32_t link;
  uint32_t payload[15];
};

TEST(RecycledArrayTest, GivenBackRecordsAreReusedBeforeGrowing) {
  RecycledArray<Record> records;
  std::vector<uint32_t> taken;
  for (int i = 0; i < 1000; ++i) {
    const uint32_t r = records.New();
    records[r].payload[0] = r;
    taken.push_back(r);
  }
  EXPECT_EQ(std::set<uint32_t>(taken.begin(), taken.end()).size(), 1000u);
  const size_t bytes = records.bytes();
  for (uint32_t r : {taken[10], taken[500], taken[999]}) records.Free(r);
  // Last given back, first taken again; no growth for them.
  EXPECT_EQ(records.New(), taken[999]);
  EXPECT_EQ(records.New(), taken[500]);
  EXPECT_EQ(records.New(), taken[10]);
  EXPECT_EQ(records.bytes(), bytes);
  // Records in use keep their contents.
  for (uint32_t r : taken) EXPECT_EQ(records[r].payload[0], r) << r;
}

TEST(RecycledArrayTest, ReserveCountsGivenBackRecords) {
  RecycledArray<Record> records;
  ASSERT_TRUE(records.Reserve(1));
  const size_t per_block = ChunkPool::kChunkBytes / sizeof(Record);
  std::vector<uint32_t> taken;
  for (size_t i = 0; i < per_block; ++i) taken.push_back(records.New());
  EXPECT_FALSE(records.HasRoom(1));
  records.Free(taken[3]);
  EXPECT_TRUE(records.HasRoom(1));
  EXPECT_FALSE(records.HasRoom(2));
  const size_t bytes = records.bytes();
  EXPECT_EQ(records.GrowthBytes(1), 0u);
  EXPECT_EQ(records.GrowthBytes(2), ChunkPool::kChunkBytes);
  EXPECT_EQ(records.GrowthBytes(2 + per_block), 2 * ChunkPool::kChunkBytes);
  ASSERT_TRUE(records.Reserve(2));
  EXPECT_EQ(records.bytes(), bytes + ChunkPool::kChunkBytes);
  EXPECT_TRUE(records.HasRoom(2));
  EXPECT_EQ(records.GrowthBytes(2), 0u);
}

}  // namespace
}  // namespace kplan

// ChunkPool: reuse, the retention bound, release of idle chunks, and a search
// that draws its arena from a pool finds exactly what one without does.
#include "core/memory/chunk_pool.h"

#include <cstring>
#include <vector>

#include "core/planning/plan_search.h"
#include "gtest/gtest.h"
#include "planning_test_util.h"

namespace kplan {
namespace {

constexpr size_t kChunk = ChunkPool::kChunkBytes;

TEST(ChunkPoolTest, ReusesTheLastGivenChunk) {
  ChunkPool pool(4 * kChunk);
  void* a = pool.Take();
  ASSERT_NE(a, nullptr);
  std::memset(a, 7, kChunk);  // every byte is writable
  pool.Give(a);
  EXPECT_EQ(pool.retained_bytes(), kChunk);
  EXPECT_EQ(pool.Take(), a);
  EXPECT_EQ(pool.retained_bytes(), 0u);
  pool.Give(a);
}

TEST(ChunkPoolTest, RetainsAtMostMaxBytes) {
  ChunkPool pool(2 * kChunk + kChunk / 2);  // room for 2 whole chunks
  EXPECT_EQ(pool.max_bytes(), 2 * kChunk);
  std::vector<void*> chunks;
  for (int i = 0; i < 5; ++i) chunks.push_back(pool.Take());
  for (void* c : chunks) pool.Give(c);
  EXPECT_EQ(pool.retained_bytes(), 2 * kChunk);
}

TEST(ChunkPoolTest, ZeroCapacityRetainsNothing) {
  ChunkPool pool(0);
  pool.Give(pool.Take());
  EXPECT_EQ(pool.retained_bytes(), 0u);
}

TEST(ChunkPoolTest, ReleasesOnlyChunksIdleForAWholeInterval) {
  ChunkPool pool(8 * kChunk);
  std::vector<void*> chunks;
  for (int i = 0; i < 3; ++i) chunks.push_back(pool.Take());
  for (void* c : chunks) pool.Give(c);
  // The three were in use during this interval.
  EXPECT_EQ(pool.ReleaseIdle(), 0u);
  EXPECT_EQ(pool.retained_bytes(), 3 * kChunk);
  // One is taken and given back during the next interval: the other two
  // stayed idle throughout.
  pool.Give(pool.Take());
  EXPECT_EQ(pool.ReleaseIdle(), 2u);
  EXPECT_EQ(pool.retained_bytes(), kChunk);
  EXPECT_EQ(pool.ReleaseIdle(), 1u);
  EXPECT_EQ(pool.retained_bytes(), 0u);
}

TEST(ChunkPoolTest, PrefaultedChunksStayThroughIdleReleases) {
  ChunkPool pool(4 * kChunk);
  // Asks for more than the pool retains: it stops at max_bytes().
  EXPECT_EQ(pool.Prefault(6 * kChunk + 1), 4 * kChunk);
  EXPECT_EQ(pool.retained_bytes(), 4 * kChunk);
  EXPECT_EQ(pool.Prefault(kChunk), 0u);
  EXPECT_EQ(pool.ReleaseIdle(), 0u);
  EXPECT_EQ(pool.ReleaseIdle(), 0u);
  EXPECT_EQ(pool.retained_bytes(), 4 * kChunk);
  // Prefaulted chunks are handed out like any other (and readable).
  auto* c = static_cast<char*>(pool.Take());
  ASSERT_NE(c, nullptr);
  c[kChunk - 1] = 1;
  pool.Give(c);

  // Of a pool partly prefaulted, only the blocks beyond the kept ones go.
  ChunkPool partly(8 * kChunk);
  EXPECT_EQ(partly.Prefault(2 * kChunk), 2 * kChunk);
  std::vector<void*> chunks;
  for (int i = 0; i < 5; ++i) chunks.push_back(partly.Take());
  for (void* chunk : chunks) partly.Give(chunk);
  EXPECT_EQ(partly.ReleaseIdle(), 0u);  // all five were in use
  EXPECT_EQ(partly.ReleaseIdle(), 3u);
  EXPECT_EQ(partly.retained_bytes(), 2 * kChunk);
}

TEST(ChunkPoolTest, SearchesWithAPoolFindTheSameAndGiveTheirChunksBack) {
  auto m = testing::MakeGrid(Eval1(12, GridActions::kFive));
  auto table = testing::MakeTestTable(5, 8, 7);
  auto pool = std::make_shared<ChunkPool>(64 * kChunk);
  auto run = [&](std::shared_ptr<ChunkPool> p, int64_t* nodes) {
    SearchOptions o;
    o.mode = SearchMode::kCopsExact;
    o.bdm.block = 6;
    o.max_results = 40;
    SearchCaches caches;
    caches.chunk_pool = std::move(p);
    auto search = PlanSearch::Create(m, table, o, std::move(caches));
    EXPECT_TRUE(search.ok()) << search.status();
    std::vector<std::vector<int>> out;
    while (auto r = (*search)->Next()) out.push_back(r->actions);
    *nodes = (*search)->stats().nodes_expanded;
    return out;
  };
  int64_t plain_nodes = 0, pooled_nodes = 0, again_nodes = 0;
  const auto plain = run(nullptr, &plain_nodes);
  const auto pooled = run(pool, &pooled_nodes);
  const size_t retained = pool->retained_bytes();
  EXPECT_GT(retained, 0u) << "the finished search returned no chunk";
  // The second pooled search reuses chunks the first one wrote to.
  const auto again = run(pool, &again_nodes);
  EXPECT_EQ(plain, pooled);
  EXPECT_EQ(plain, again);
  EXPECT_EQ(plain_nodes, pooled_nodes);
  EXPECT_EQ(plain_nodes, again_nodes);
  EXPECT_EQ(pool->retained_bytes(), retained);
}

}  // namespace
}  // namespace kplan

// OpenList: pops in priority order with the documented tie rule (last pushed
// first), across segment boundaries, recycling emptied segments and buckets;
// checked against a reference ordered container on random operations.
#include "core/planning/open_list.h"

#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "core/planning/priority_index.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

TEST(OpenListTest, EqualPrioritiesComeOutLastPushedFirst) {
  OpenList open;
  for (uint32_t n = 0; n < 100; ++n) open.Push(n % 2 == 0 ? 1.0 : 2.0, n);
  open.Push(-0.0, 500);  // -0 and +0 are one priority
  open.Push(0.0, 501);
  std::vector<uint32_t> order;
  while (!open.empty()) {
    order.push_back(open.top_entry());
    open.Pop();
  }
  ASSERT_EQ(order.size(), 102u);
  EXPECT_EQ(order[0], 501u);
  EXPECT_EQ(order[1], 500u);
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(order[2 + i], 98u - 2 * i);   // priority 1, 50 of them
    EXPECT_EQ(order[52 + i], 99u - 2 * i);  // priority 2
  }
}

TEST(OpenListTest, AgreesWithAnOrderedReferenceOnRandomOperations) {
  std::mt19937 rng(11);
  OpenList open;
  ASSERT_TRUE(open.Reserve(4));
  // priority -> stack of entries: the reference of the tie rule.
  std::map<double, std::vector<OpenList::Entry>> reference;
  size_t size = 0;
  // Entries use all 64 bits.
  OpenList::Entry next = uint64_t{0xFFFFFFFF} << 32;
  for (int step = 0; step < 200000; ++step) {
    // Phases that grow, then drain, so segments are emptied and reused.
    const bool grow = (step / 20000) % 2 == 0;
    if (size == 0 || rng() % 10 < (grow ? 7u : 3u)) {
      const double p = static_cast<double>(rng() % 40) / 4;
      open.Push(p, next);
      reference[p].push_back(next);
      ++next;
      ++size;
    } else {
      auto it = reference.begin();
      ASSERT_EQ(open.top_priority(), it->first) << step;
      ASSERT_EQ(open.top_entry(), it->second.back()) << step;
      open.Pop();
      it->second.pop_back();
      if (it->second.empty()) reference.erase(it);
      --size;
    }
    ASSERT_EQ(open.size(), size);
  }
  EXPECT_GT(open.bytes(), 0u);
}

// Priorities shaped like a search's (children a little above the node just
// popped, sometimes below it, sometimes far above, so entries go to the
// buckets, to later bins and past the bins' window), with many exact ties.
TEST(OpenListTest, FarBinsKeepTheOrderOfOneExactQueue) {
  std::mt19937_64 rng(23);
  OpenList open;
  std::map<double, std::vector<OpenList::Entry>> reference;
  size_t size = 0;
  OpenList::Entry next = uint64_t{0xABCD} << 40;
  double last = 0;
  auto push = [&](double p) {
    ASSERT_TRUE(open.Reserve(1));
    open.Push(p, next);
    reference[p].push_back(next++);
    ++size;
  };
  for (int step = 0; step < 400000; ++step) {
    const bool grow = (step / 40000) % 2 == 0;
    if (size == 0 || rng() % 10 < (grow ? 6u : 4u)) {
      double p;
      switch (rng() % 8) {
        case 0:  // below the last pop
          p = last - static_cast<double>(rng() % 64) / 32;
          break;
        case 1:  // past the window of bins
          p = last + 300 + static_cast<double>(rng() % 100000) / 8;
          break;
        case 2:  // a tie with the last pop
          p = last;
          break;
        default:  // a little above, on a grid finer than a bin
          p = last + static_cast<double>(rng() % 512) / 64;
      }
      push(p);
    } else {
      auto it = reference.begin();
      ASSERT_EQ(open.top_priority(), it->first) << step;
      ASSERT_EQ(open.top_entry(), it->second.back()) << step;
      last = it->first;
      open.Pop();
      it->second.pop_back();
      if (it->second.empty()) reference.erase(it);
      --size;
    }
    ASSERT_EQ(open.size(), size);
  }
  while (!reference.empty()) {
    auto it = reference.begin();
    ASSERT_EQ(open.top_priority(), it->first);
    ASSERT_EQ(open.top_entry(), it->second.back());
    open.Pop();
    it->second.pop_back();
    if (it->second.empty()) reference.erase(it);
  }
  EXPECT_TRUE(open.empty());
}

// What a search charges before an expansion (growth_bound) covers what the
// expansion then adds: Reserve, the pop (which may move a bin in, or
// redistribute the overflow) and the children's pushes. When HasRoom() says
// so beforehand, the expansion adds nothing at all (a search then charges
// nothing).
TEST(OpenListTest, GrowthBoundCoversAnExpansion) {
  std::mt19937_64 rng(31);
  OpenList open;
  uint32_t next = 0;
  open.Push(0, next++);
  int with_room = 0, without_room = 0;
  for (int step = 0; step < 300000 && !open.empty(); ++step) {
    // Now and then a node with 50,000 children of distinct priorities in
    // one bin: moving that bin in needs chunks of new segments.
    const bool batch = step % 20000 == 999;
    const size_t children = batch ? 50000 : rng() % 5;
    const size_t bound = open.growth_bound(children);
    const size_t before = open.bytes();
    const bool room = open.HasRoom(children);
    ++(room ? with_room : without_room);
    ASSERT_TRUE(open.Reserve(children));
    const double p = open.top_priority();
    open.Pop();
    for (size_t c = 0; c < children; ++c) {
      if (batch) {
        open.Push(p + 0.5 + static_cast<double>(c) * 1e-8, next++);
        continue;
      }
      const uint64_t r = rng() % 16;
      // Mostly near the parent, some ties, a few far beyond the bins.
      const double child = r < 2   ? p
                           : r < 3 ? p + 70 + static_cast<double>(rng() % 4096)
                                   : p + static_cast<double>(rng() % 256) / 128;
      open.Push(child, next++);
    }
    ASSERT_LE(open.bytes(), before + bound) << "step " << step;
    if (room) {
      ASSERT_EQ(open.bytes(), before) << "step " << step;
    }
  }
  EXPECT_GT(with_room, 1000);
  EXPECT_GT(without_room, 10);
}

TEST(OpenListTest, SegmentsOfADrainedListAreReused) {
  // The second fill puts all 300,000 entries in buckets (their bins are not
  // later than the last one moved in): 20,000 segments of 128 bytes, more
  // than one block. A third fill after draining that one must reuse its
  // segments and blocks, not grow.
  OpenList open;
  auto fill = [&open] {
    for (uint64_t n = 0; n < 300000; ++n) open.Push(n % 7, n << 20);
  };
  fill();
  while (!open.empty()) open.Pop();
  fill();
  const size_t bytes = open.bytes();
  EXPECT_GT(bytes, 2 * ChunkPool::kChunkBytes);
  while (!open.empty()) open.Pop();
  fill();
  EXPECT_EQ(open.bytes(), bytes);
}

// The index behind the open list: inserts, lookups and backward-shift
// erasures through growth, against std::map, with keys dense enough that
// runs of probes wrap around and collide.
TEST(PriorityIndexTest, AgreesWithAMapThroughGrowthAndErasure) {
  std::mt19937_64 rng(5);
  PriorityIndex index;
  std::map<uint64_t, uint32_t> reference;
  for (int step = 0; step < 300000; ++step) {
    const bool grow = (step / 30000) % 2 == 0;
    const uint64_t key = rng() % 5000;
    if (rng() % 10 < (grow ? 7u : 3u)) {
      auto [value, inserted] =
          index.FindOrInsert(key, PriorityIndex::Value{uint32_t(step), 0});
      ASSERT_EQ(inserted, reference.count(key) == 0) << step;
      if (inserted) reference[key] = uint32_t(step);
      ASSERT_EQ(value->segment, reference[key]) << step;
    } else if (reference.count(key) != 0) {
      ASSERT_EQ(index.Take(key).segment, reference[key]) << step;
      reference.erase(key);
    }
    ASSERT_EQ(index.size(), reference.size());
  }
  for (const auto& [key, segment] : reference) {
    auto [value, inserted] = index.FindOrInsert(key, {0, 0});
    EXPECT_FALSE(inserted);
    EXPECT_EQ(value->segment, segment);
  }
  EXPECT_LE(2 * index.size(), index.capacity());
}

}  // namespace
}  // namespace kplan

// SortWithBudget: the same order as std::sort for any size (runs and merges
// included), and a stop status, not a hang, once the budget stops.
#include "core/budget/budgeted_sort.h"

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "absl/time/clock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

TEST(BudgetedSortTest, MatchesStdSortAcrossRunBoundaries) {
  std::mt19937_64 rng(7);
  for (size_t n : {size_t{0}, size_t{1}, size_t{1000}, size_t{1} << 16,
                   (size_t{1} << 16) + 1, size_t{300000}}) {
    std::vector<std::pair<double, uint64_t>> v(n);
    for (size_t i = 0; i < n; ++i) {
      // Few distinct doubles: ties broken by the second member.
      v[i] = {static_cast<double>(rng() % 97), rng()};
    }
    auto want = v;
    std::sort(want.begin(), want.end());
    WorkBudget budget(WorkLimits{.max_memory_bytes = int64_t{1} << 30});
    ASSERT_TRUE(SortWithBudget(v, &budget).ok()) << n;
    EXPECT_EQ(v, want) << n;
    EXPECT_EQ(budget.charged(), 0) << "the merge buffer is given back";
  }
}

TEST(BudgetedSortTest, StopsWhenTheBudgetStops) {
  std::vector<uint64_t> v(size_t{1} << 18);
  std::mt19937_64 rng(3);
  for (auto& x : v) x = rng();
  WorkBudget expired(WorkLimits{.deadline = absl::Now() - absl::Seconds(1)});
  EXPECT_EQ(SortWithBudget(v, &expired).code(),
            absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(v.size(), size_t{1} << 18) << "no element lost";
}

TEST(BudgetedSortTest, MergeBufferIsCharged) {
  std::vector<uint64_t> v(size_t{1} << 18, 1);
  WorkBudget tight(WorkLimits{.max_memory_bytes = 1000});
  EXPECT_EQ(SortWithBudget(v, &tight).code(),
            absl::StatusCode::kResourceExhausted);
}

}  // namespace
}  // namespace kplan

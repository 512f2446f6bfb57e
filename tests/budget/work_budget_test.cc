// WorkBudget: stops on its deadline, a cancel flag, Cancel(), a poll hook
// and its memory cap, stays stopped with the same status, and charges its
// parent without taking on the parent's deadline.
#include "core/budget/work_budget.h"

#include <atomic>
#include <thread>
#include <vector>

#include "absl/time/clock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

TEST(WorkBudgetTest, UnlimitedNeverStops) {
  WorkBudget budget;
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(budget.Check().ok());
  EXPECT_TRUE(budget.Charge(int64_t{1} << 40, "a lot").ok());
  EXPECT_FALSE(budget.stopped());
}

TEST(WorkBudgetTest, PastDeadlineStopsAndStaysStopped) {
  WorkBudget budget(WorkLimits{.deadline = absl::Now() - absl::Seconds(1)});
  EXPECT_EQ(budget.Check().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_TRUE(budget.stopped());
  EXPECT_EQ(budget.Check().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(budget.Charge(1, "x").code(), absl::StatusCode::kDeadlineExceeded);
}

TEST(WorkBudgetTest, CancelFlagAndCancelStop) {
  std::atomic<bool> flag{false};
  WorkBudget budget(WorkLimits{}, &flag);
  EXPECT_TRUE(budget.Check().ok());
  flag.store(true);
  EXPECT_EQ(budget.Check().code(), absl::StatusCode::kCancelled);
  WorkBudget other;
  other.Cancel();
  EXPECT_EQ(other.Check().code(), absl::StatusCode::kCancelled);
}

TEST(WorkBudgetTest, PollHookStopsTheWork) {
  std::atomic<bool> gone{false};
  std::atomic<int> polls{0};
  WorkBudget budget(WorkLimits{}, nullptr, [&] {
    ++polls;
    return gone.load();
  });
  EXPECT_TRUE(budget.Check().ok());
  EXPECT_EQ(polls.load(), 1);
  gone.store(true);
  // The hook runs at most once per poll interval: keep checking until it
  // has run again.
  absl::Status s;
  while ((s = budget.Check()).ok()) std::this_thread::yield();
  EXPECT_EQ(s.code(), absl::StatusCode::kCancelled);
  EXPECT_GE(polls.load(), 2);
}

TEST(WorkBudgetTest, ChargeBeyondCapIsRefusedAndStops) {
  WorkBudget budget(WorkLimits{.max_memory_bytes = 100});
  EXPECT_TRUE(budget.Charge(60, "first").ok());
  absl::Status s = budget.Charge(60, "second");
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(s.message().find("second"), std::string::npos) << s;
  EXPECT_NE(s.message().find("100"), std::string::npos) << s;
  EXPECT_EQ(budget.charged(), 60);
  EXPECT_TRUE(budget.stopped());
}

TEST(WorkBudgetTest, ChildChargesParentButKeepsItsOwnDeadline) {
  WorkBudget parent(WorkLimits{.deadline = absl::Now() - absl::Seconds(1),
                               .max_memory_bytes = 100});
  ASSERT_FALSE(parent.Check().ok());
  WorkBudget child(WorkLimits{}, nullptr, nullptr, &parent);
  EXPECT_TRUE(child.Check().ok()) << "the parent's deadline is not the child's";
  EXPECT_TRUE(child.Charge(80, "x").ok());
  EXPECT_EQ(parent.charged(), 80);
  EXPECT_EQ(child.Charge(30, "y").code(), absl::StatusCode::kResourceExhausted)
      << "the parent's cap applies";
  EXPECT_EQ(parent.charged(), 80);
  child.Release(80);
  EXPECT_EQ(parent.charged(), 0);
}

TEST(WorkBudgetTest, ManyThreadsCheckAndCharge) {
  WorkBudget budget(WorkLimits{.max_memory_bytes = 1000});
  std::atomic<int> refused{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 100; ++i) {
        if (!budget.Charge(5, "x").ok()) ++refused;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_LE(budget.charged(), 1000);
  EXPECT_EQ(budget.charged() + 5 * refused.load(), 2000);
}

}  // namespace
}  // namespace kplan

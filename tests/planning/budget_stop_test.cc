// Every long computation of the planning layer stops on its WorkBudget with
// the budget's status (no partial result): dynamic programming, stage-class
// enumeration, admissible-set builds and both SCAP solvers. And the rules
// checked before any work: class counts and the overflow of beta * K.
#include <cmath>
#include <limits>

#include "absl/time/clock.h"
#include "core/budget/work_budget.h"
#include "core/planning/admissible_set.h"
#include "core/planning/dynamic_programming.h"
#include "core/planning/objective_bounds.h"
#include "core/planning/scap.h"
#include "core/planning/stage_classes.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "planning_test_util.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;
using testing::MakeGrid;
using testing::MakeTestTable;

BdmEstimator Estimator(std::shared_ptr<const CtmTable> table, BdmConfig c) {
  absl::StatusOr<BdmEstimator> e = BdmEstimator::Create(std::move(table), c);
  if (!e.ok()) std::abort();
  return *std::move(e);
}

WorkLimits Expired() {
  return WorkLimits{.deadline = absl::Now() - absl::Seconds(1)};
}

TEST(StageClassesCountTest, MatchesEnumeration) {
  auto table = MakeTestTable(4, 8, 9);
  const BdmEstimator est =
      Estimator(table, BdmConfig{Partition::kRecursive, 4, 2, 1});
  for (int m = 1; m <= 4; ++m) {
    for (int l = 1; l <= 8; ++l) {
      auto classes = StageClasses::Create(est, m, l);
      ASSERT_TRUE(classes.ok()) << classes.status();
      EXPECT_EQ(StageClasses::Count(m, l),
                static_cast<int64_t>(classes->size()))
          << m << " actions, length " << l;
    }
  }
  // Bell numbers once m >= l; 9 actions of length 14 is past the cap.
  EXPECT_EQ(StageClasses::Count(16, 16), 10480142147);
  EXPECT_EQ(StageClasses::Count(9, 13), 27602602);
  EXPECT_GT(StageClasses::Count(9, 14), StageClasses::kDefaultMaxClasses);
}

TEST(StageClassesCountTest, TooManyClassesRefusedBeforeWork) {
  auto table = MakeTestTable(4, 8, 9);
  const BdmEstimator est =
      Estimator(table, BdmConfig{Partition::kRecursive, 4, 2, 1});
  WorkBudget budget(WorkLimits{.max_memory_bytes = 1});
  auto classes = StageClasses::Create(est, 4, 8, /*max_classes=*/10, &budget);
  EXPECT_EQ(classes.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(budget.charged(), 0) << "refused before anything was charged";
}

TEST(BudgetStopTest, StageClassesStopAndAreCharged) {
  auto table = MakeTestTable(4, 8, 9);
  const BdmEstimator est =
      Estimator(table, BdmConfig{Partition::kRecursive, 4, 2, 1});
  WorkBudget expired(Expired());
  EXPECT_EQ(StageClasses::Create(est, 4, 8, StageClasses::kDefaultMaxClasses,
                                 &expired)
                .status()
                .code(),
            absl::StatusCode::kDeadlineExceeded);
  WorkBudget small(WorkLimits{.max_memory_bytes = 1000});
  EXPECT_EQ(
      StageClasses::Create(est, 4, 8, StageClasses::kDefaultMaxClasses, &small)
          .status()
          .code(),
      absl::StatusCode::kResourceExhausted);
  WorkBudget roomy(WorkLimits{.max_memory_bytes = int64_t{1} << 30});
  auto ok =
      StageClasses::Create(est, 4, 8, StageClasses::kDefaultMaxClasses, &roomy);
  ASSERT_TRUE(ok.ok());
  EXPECT_GE(roomy.charged(),
            static_cast<int64_t>(ok->size()) * StageClasses::kBytesPerClass);
}

TEST(BudgetStopTest, DynamicProgrammingStops) {
  auto automaton = MakeGrid(Eval1(30));
  WorkBudget expired(Expired());
  EXPECT_EQ(
      DpSolution::Solve(*automaton, DpOptions{}, &expired).status().code(),
      absl::StatusCode::kDeadlineExceeded);
  WorkBudget tiny(WorkLimits{.max_memory_bytes = 100});
  EXPECT_EQ(DpSolution::Solve(*automaton, DpOptions{}, &tiny).status().code(),
            absl::StatusCode::kResourceExhausted);
}

TEST(BudgetStopTest, AdmissibleSetsStop) {
  auto table = MakeTestTable(4, 8, 9);
  const BdmConfig config{Partition::kRecursive, 4, 2, 1};
  const BdmEstimator est = Estimator(table, config);
  auto classes = StageClasses::Create(est, 4, 8);
  ASSERT_TRUE(classes.ok());
  const double limit = classes->LimitForCount(5000);
  WorkBudget expired(Expired());
  EXPECT_EQ(AdmissibleSet::FromClasses(
                *classes, limit, AdmissibleSet::kDefaultMaxSequences, &expired)
                .status()
                .code(),
            absl::StatusCode::kDeadlineExceeded);
  WorkBudget expired2(Expired());
  EXPECT_EQ(AdmissibleSet::Search(table, config, 4, 8, limit,
                                  AdmissibleSearch::kMargin, 2.0, 0, &expired2)
                .status()
                .code(),
            absl::StatusCode::kDeadlineExceeded);
  // With room, the budgeted builds give the unbudgeted answers.
  WorkBudget roomy(WorkLimits{.max_memory_bytes = int64_t{1} << 30});
  auto with = AdmissibleSet::FromClasses(
      *classes, limit, AdmissibleSet::kDefaultMaxSequences, &roomy);
  auto without = AdmissibleSet::FromClasses(*classes, limit);
  ASSERT_TRUE(with.ok() && without.ok());
  EXPECT_EQ(with->codes(), without->codes());
  EXPECT_EQ(with->trie(), without->trie());
}

TEST(BudgetStopTest, ScapSolversStop) {
  auto table = MakeTestTable(4, 8, 9);
  const BdmConfig config{Partition::kRecursive, 4, 2, 1};
  auto automaton = MakeGrid(Eval1(12, GridActions::kFour));
  const std::vector<double> betas = {0.5};
  WorkBudget expired(Expired());
  EXPECT_EQ(ScapSolver::SolveSoft(*automaton, 8, table, config, betas, &expired)
                .status()
                .code(),
            absl::StatusCode::kDeadlineExceeded);
  // Cancelled (the flag another thread would raise).
  std::atomic<bool> cancel{true};
  WorkBudget cancelled(WorkLimits{}, &cancel);
  EXPECT_EQ(
      ScapSolver::SolveSoft(*automaton, 8, table, config, betas, &cancelled)
          .status()
          .code(),
      absl::StatusCode::kCancelled);
  const BdmEstimator est = Estimator(table, config);
  auto classes = StageClasses::Create(est, 4, 8);
  ASSERT_TRUE(classes.ok());
  auto set = AdmissibleSet::FromClasses(*classes, classes->LimitForCount(500));
  ASSERT_TRUE(set.ok());
  auto c_tail =
      StageClasses::Create(est, 4, StageLengths(automaton->steps(), 8).back());
  ASSERT_TRUE(c_tail.ok());
  auto tail = AdmissibleSet::FromClasses(
      *c_tail, std::numeric_limits<double>::infinity());
  ASSERT_TRUE(tail.ok());
  const AdmissibleSet* views[] = {&*set, &*tail};
  WorkBudget expired3(Expired());
  EXPECT_EQ(
      ScapSolver::SolveHard(*automaton, 8, views, &expired3).status().code(),
      absl::StatusCode::kDeadlineExceeded);
  WorkBudget tiny(WorkLimits{.max_memory_bytes = 100});
  EXPECT_EQ(ScapSolver::SolveHard(*automaton, 8, views, &tiny).status().code(),
            absl::StatusCode::kResourceExhausted);
}

TEST(ObjectiveBoundsTest, BetaWhoseProductOverflowsIsRefused) {
  auto table = MakeTestTable(4, 8, 9);
  const BdmConfig config{Partition::kRecursive, 4, 2, 1};
  const double bits = MaxComplexityBits(*table, config, 500);
  EXPECT_GT(bits, 0);
  EXPECT_TRUE(CheckBeta(0, bits, 1e6, "beta").ok());
  EXPECT_TRUE(CheckBeta(1e6, bits, 1e6, "beta").ok());
  for (double beta :
       {1e300, 1e306, 1e308, std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::quiet_NaN(), -1.0}) {
    absl::Status s = CheckBeta(beta, bits, 1e6, "soft.betas[2]");
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << beta;
    EXPECT_THAT(s.message(), HasSubstr("soft.betas[2]")) << beta;
  }
  // The largest accepted beta keeps R - beta K finite.
  const double room = kMaxObjective - 2e6;
  const double largest = room / bits;
  ASSERT_TRUE(CheckBeta(largest, bits, 1e6, "beta").ok());
  EXPECT_TRUE(std::isfinite(-1e6 - largest * bits));
}

}  // namespace
}  // namespace kplan

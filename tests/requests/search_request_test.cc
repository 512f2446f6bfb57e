// The search request's rules (CheckBudget, BuildPlanningEstimator,
// CheckSearch, SearchStatus), the one memory rule and the search's driver
// loop (DriveSearch), which hands results to a sink and stops when the sink
// is gone.
#include "core/requests/search_request.h"

#include <memory>
#include <utility>
#include <vector>

#include "absl/time/time.h"
#include "core/automaton/grid_world.h"
#include "core/requests/build_cost.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

constexpr BudgetCaps kCaps{.max_results = 100,
                           .max_nodes = 1000,
                           .max_memory_bytes = int64_t{1} << 30};

CtmTableSet Tables() {
  CtmTableSet set;
  if (!set.Add(testing::MakeTestTable(5, 8, 1, 0, "b5")).ok()) std::abort();
  if (!set.Add(testing::MakeTestTable(2, 8, 1, 0, "b2")).ok()) std::abort();
  return set;
}

std::shared_ptr<const Automaton> Room() {
  GridSpec grid = Eval1(3, GridActions::kFive);
  grid.goals = {{3, 3}};
  grid.horizon = 3;
  absl::StatusOr<Automaton> m = MakeGridWorld(grid);
  if (!m.ok()) std::abort();
  return std::make_shared<const Automaton>(*std::move(m));
}

TEST(SearchRequestTest, BudgetTakesTheCapsAndRefusesWhatExceedsThem) {
  absl::StatusOr<CheckedBudget> unset = CheckBudget({}, kCaps, 30);
  ASSERT_TRUE(unset.ok()) << unset.status();
  EXPECT_EQ(unset->max_results, 30);
  EXPECT_EQ(unset->limits.max_nodes, 1000);
  EXPECT_EQ(unset->limits.max_memory_bytes, int64_t{1} << 30);
  EXPECT_EQ(CheckBudget({}, kCaps, 1000)->max_results, 100);  // at most k's cap
  EXPECT_EQ(
      CheckBudget({.max_nodes = 1001}, kCaps, 30).status().message(),
      "budget.max_nodes must be <= 1000 (the server's --max_nodes), got 1001");
  EXPECT_THAT(CheckBudget({.max_results = 0}, kCaps, 30).status().message(),
              HasSubstr("budget.max_results must be > 0"));
}

TEST(SearchRequestTest, MemoryRuleRefusesOnlyWhatNeedsMoreThanTheBudget) {
  EXPECT_TRUE(CheckMemory(10, 0, 10, "%d > %d").ok());
  EXPECT_EQ(CheckMemory(11, 0, 10, "%d > %d").message(), "11 > 10");
  // The work needs room beside what is held: a budget that the automaton
  // alone fills is refused, and the message names the budget first.
  EXPECT_EQ(
      CheckMemory(10, kRoomForWork, 10, "budget %2$d, held %1$d").message(),
      "budget 10, held 10");
  EXPECT_TRUE(CheckMemory(9, kRoomForWork, 10, "%d %d").ok());
  const std::shared_ptr<const Automaton> m = Room();
  EXPECT_TRUE(CheckScapMemory(*m, AutomatonBytes(*m) + 1).ok());
  EXPECT_THAT(CheckScapMemory(*m, AutomatonBytes(*m)).message(),
              HasSubstr("cannot hold this automaton"));
  EXPECT_TRUE(CheckSolveMemory(*m, SolveMemoryBytes(*m)).ok());
  EXPECT_THAT(CheckSolveMemory(*m, SolveMemoryBytes(*m) - 1).message(),
              HasSubstr("its dynamic programming would take"));
}

TEST(SearchRequestTest, PlanningEstimatorNeedsBdmAndATableCoveringTheActions) {
  const CtmTableSet tables = Tables();
  EstimatorRequest lz76{.kind = EstimatorKind::kLz76};
  EXPECT_EQ(BuildPlanningEstimator(lz76, tables, 5, "Scap needs BDM")
                .status()
                .message(),
            "estimator.kind: Scap needs BDM, got LZ76");
  EXPECT_EQ(BuildPlanningEstimator({.table = "b2"}, tables, 5, "x")
                .status()
                .message(),
            "estimator.table b2 has alphabet 2, fewer symbols than the "
            "automaton's 5 actions");
  EXPECT_TRUE(BuildPlanningEstimator({.table = "b5"}, tables, 5, "x").ok());
}

TEST(SearchRequestTest, CheckSearchFillsTheOptionsAndChecksItsFields) {
  const CtmTableSet tables = Tables();
  const std::shared_ptr<const Automaton> m = Room();
  absl::StatusOr<BuiltEstimator> e =
      BuildPlanningEstimator({.table = "b5"}, tables, 5, "x");
  ASSERT_TRUE(e.ok()) << e.status();
  SearchRequest request{.mode = SearchMode::kCopsExact,
                        .start_state = 4,
                        .budget = {.max_results = 7}};
  absl::StatusOr<CheckedSearch> checked =
      CheckSearch(request, *m, nullptr, *e, kCaps);
  ASSERT_TRUE(checked.ok()) << checked.status();
  EXPECT_EQ(checked->options.start_state, 4);
  EXPECT_EQ(checked->options.max_results, 7);
  EXPECT_EQ(checked->options.mode, SearchMode::kCopsExact);
  EXPECT_EQ(checked->progress_interval, kDefaultProgressInterval);
  request.progress_interval_ms = 9;
  EXPECT_EQ(CheckSearch(request, *m, nullptr, *e, kCaps).status().message(),
            "progress_interval_ms must be >= 10, got 9");
  request.progress_interval_ms.reset();
  request.mode = SearchMode::kPsi;
  request.beta = -1;
  EXPECT_THAT(CheckSearch(request, *m, nullptr, *e, kCaps).status().message(),
              HasSubstr("beta"));
}

TEST(SearchRequestTest, BudgetStopsEndTheRequestNormally) {
  EXPECT_TRUE(SearchStatus(StopReason::kNodeLimit, 3).ok());
  EXPECT_TRUE(SearchStatus(StopReason::kMemoryLimit, 3).ok());
  EXPECT_EQ(SearchStatus(StopReason::kDeadline, 3),
            absl::DeadlineExceededError("deadline passed after 3 solutions"));
  EXPECT_EQ(SearchStatus(StopReason::kCancelled, 0),
            absl::CancelledError("cancelled after 0 solutions"));
}

// Takes `keep` solutions, then reports the receiver gone.
class CountingSink final : public SearchSink {
 public:
  explicit CountingSink(int keep) : keep_(keep) {}
  bool Solution(const PlanResult& result) override {
    ranks.push_back(result.rank);
    return static_cast<int>(ranks.size()) < keep_;
  }
  bool Progress(const SearchStats&) override { return true; }
  std::vector<int64_t> ranks;

 private:
  const int keep_;
};

std::unique_ptr<PlanSearch> Search(const CtmTableSet& tables) {
  SearchOptions options;
  options.max_results = 0;  // every optimal sequence
  options.bdm = BdmConfig{Partition::kRecursive, 4, 2, 1};
  absl::StatusOr<std::unique_ptr<PlanSearch>> search =
      PlanSearch::Create(Room(), tables.Find("b5"), options);
  if (!search.ok()) std::abort();
  return *std::move(search);
}

TEST(SearchRequestTest, DriveSearchHandsEverySolutionToTheSink) {
  const CtmTableSet tables = Tables();
  std::unique_ptr<PlanSearch> search = Search(tables);
  CountingSink sink(1000);
  const SearchStats stats = DriveSearch(*search, absl::Milliseconds(10), sink);
  EXPECT_EQ(search->stop_reason(), StopReason::kExhausted);
  ASSERT_GT(stats.results, 1);
  EXPECT_EQ(static_cast<int64_t>(sink.ranks.size()), stats.results);
  EXPECT_EQ(sink.ranks.front(), 1);
}

TEST(SearchRequestTest, DriveSearchCancelsWhenTheSinkIsGone) {
  const CtmTableSet tables = Tables();
  std::unique_ptr<PlanSearch> search = Search(tables);
  CountingSink sink(1);
  DriveSearch(*search, absl::Milliseconds(10), sink);
  EXPECT_EQ(search->stop_reason(), StopReason::kCancelled);
  EXPECT_EQ(sink.ranks.size(), 1u);  // nothing handed over after it left
}

}  // namespace
}  // namespace kplan

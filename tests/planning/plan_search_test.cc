// PlanSearch: streaming, budgets, cancellation and validation (synthetic
// tables, no shared data needed).
#include "core/planning/plan_search.h"

#include <atomic>
#include <thread>
#include <tuple>
#include <vector>

#include "core/budget/work_budget.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "planning_test_util.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;
using testing::MakeGrid;
using testing::MakeTestTable;

SearchOptions Options(SearchMode mode, int64_t k) {
  SearchOptions o;
  o.mode = mode;
  o.bdm.block = 6;
  o.max_results = k;
  return o;
}

TEST(PlanSearchTest, StreamsResultsWithStatesRewardAndCounters) {
  auto m = MakeGrid(Eval1(5, GridActions::kFive));
  auto search = PlanSearch::Create(m, MakeTestTable(5, 8),
                                   Options(SearchMode::kCopsPaper, 5));
  ASSERT_TRUE(search.ok()) << search.status();
  int seen = 0;
  const StopReason reason = (*search)->Run([&](const PlanResult& r) {
    ++seen;
    EXPECT_EQ(r.rank, seen);
    EXPECT_EQ(r.actions.size(), 8u);
    EXPECT_EQ(r.states.size(), 9u);
    EXPECT_EQ(r.reward, 1.0);
    EXPECT_EQ(r.objective, r.reward);
    EXPECT_EQ(r.states.back(), 24u);  // goal (5,5)
    EXPECT_GT(r.complexity, 0);
    EXPECT_GT(r.nodes_expanded, 0);
    return true;
  });
  EXPECT_EQ(reason, StopReason::kFoundK);
  EXPECT_EQ(seen, 5);
  EXPECT_EQ((*search)->Step(), PlanSearch::StepStatus::kStopped);
  EXPECT_FALSE((*search)->Next().has_value());
  const SearchStats stats = (*search)->stats();
  EXPECT_EQ(stats.results, 5);
  EXPECT_GT(stats.memory_bytes, 0);
  // A node waits as an open entry (17.1 bytes in a far bin, rounded up) and
  // takes a 40-byte arena node only once expanded.
  EXPECT_EQ((*search)->bytes_per_node(), 40u);
}

TEST(PlanSearchTest, ExhaustsSmallTrees) {
  // 4-action 3x3 room: C(4, 2) = 6 optimal sequences.
  auto m = MakeGrid(Eval1(3, GridActions::kFour));
  auto search = PlanSearch::Create(m, MakeTestTable(4, 8),
                                   Options(SearchMode::kCopsPaper, 0));
  ASSERT_TRUE(search.ok());
  int n = 0;
  EXPECT_EQ((*search)->Run([&](const PlanResult&) { return ++n, true; }),
            StopReason::kExhausted);
  EXPECT_EQ(n, 6);
}

TEST(PlanSearchTest, NodeBudget) {
  auto m = MakeGrid(Eval1(8, GridActions::kFive));
  WorkBudget budget(WorkLimits{.max_nodes = 100});
  auto search = PlanSearch::Create(m, MakeTestTable(5, 8),
                                   Options(SearchMode::kCopsExact, 0),
                                   SearchCaches{}, &budget);
  ASSERT_TRUE(search.ok());
  EXPECT_EQ((*search)->Run([](const PlanResult&) { return true; }),
            StopReason::kNodeLimit);
  EXPECT_EQ((*search)->stats().nodes_expanded, 100);
}

// The DP (solved by Create) and the search's containers are charged to the
// one budget, which the search never passes; its charges go back when it
// is destroyed.
TEST(PlanSearchTest, MemoryBudget) {
  auto m = MakeGrid(Eval1(8, GridActions::kFive));
  SearchOptions o = Options(SearchMode::kPsi, 0);
  o.beta = 1;
  constexpr int64_t kBudget = 16 << 20;
  WorkBudget budget(WorkLimits{.max_memory_bytes = kBudget});
  auto search =
      PlanSearch::Create(m, MakeTestTable(5, 8), o, SearchCaches{}, &budget);
  ASSERT_TRUE(search.ok());
  const int64_t dp_bytes = DpSolution::BytesFor(m->num_states(), m->horizon(),
                                                m->num_actions(), true);
  EXPECT_EQ(budget.charged(), dp_bytes);
  EXPECT_EQ((*search)->Run([](const PlanResult&) { return true; }),
            StopReason::kMemoryLimit);
  EXPECT_LE((*search)->stats().memory_bytes, kBudget - dp_bytes);
  EXPECT_GE(budget.charged(), dp_bytes + (*search)->stats().memory_bytes);
  EXPECT_LE(budget.charged(), kBudget);
  EXPECT_GT((*search)->stats().nodes_expanded, 10000);
  search->reset();
  EXPECT_EQ(budget.charged(), 0);
}

// A budget shared with other work: what it already holds is not the
// search's to use.
TEST(PlanSearchTest, MemoryBudgetLeavesOtherChargesRoom) {
  auto m = MakeGrid(Eval1(8, GridActions::kFive));
  SearchOptions o = Options(SearchMode::kPsi, 0);
  o.beta = 1;
  auto run = [&](int64_t held) {
    WorkBudget budget(WorkLimits{.max_memory_bytes = 16 << 20});
    EXPECT_TRUE(budget.Charge(held, "other work").ok());
    auto search =
        PlanSearch::Create(m, MakeTestTable(5, 8), o, SearchCaches{}, &budget);
    EXPECT_TRUE(search.ok());
    EXPECT_EQ((*search)->Run([](const PlanResult&) { return true; }),
              StopReason::kMemoryLimit);
    EXPECT_LE(budget.charged(), 16 << 20);
    return (*search)->stats().nodes_expanded;
  };
  EXPECT_LT(run(8 << 20), run(0));
}

TEST(PlanSearchTest, CancelFlagAndCancelMethod) {
  auto m = MakeGrid(Eval1(8, GridActions::kFive));
  std::atomic<bool> cancel{true};
  WorkBudget budget(WorkLimits{}, &cancel);
  // Solved beforehand: a DP solved by Create would stop on the flag first.
  auto dp = std::make_shared<const DpSolution>(*DpSolution::Solve(*m));
  auto search = PlanSearch::Create(m, MakeTestTable(5, 8),
                                   Options(SearchMode::kCopsPaper, 0),
                                   SearchCaches{dp, nullptr, nullptr}, &budget);
  ASSERT_TRUE(search.ok());
  EXPECT_EQ((*search)->Step(), PlanSearch::StepStatus::kStopped);
  EXPECT_EQ((*search)->stop_reason(), StopReason::kCancelled);
  EXPECT_EQ((*search)->stats().nodes_expanded, 0);

  // Cancel() from the result callback: the next Step() stops.
  search = PlanSearch::Create(m, MakeTestTable(5, 8),
                              Options(SearchMode::kCopsPaper, 0));
  ASSERT_TRUE(search.ok());
  PlanSearch* s = search->get();
  int n = 0;
  while (s->Step() != PlanSearch::StepStatus::kStopped) {
    if (s->stats().results > 0 && n++ == 0) s->Cancel();
  }
  EXPECT_EQ(s->stop_reason(), StopReason::kCancelled);
  EXPECT_EQ(s->stats().results, 1);

  // A callback returning false cancels too.
  search = PlanSearch::Create(m, MakeTestTable(5, 8),
                              Options(SearchMode::kCopsPaper, 0));
  ASSERT_TRUE(search.ok());
  EXPECT_EQ((*search)->Run([](const PlanResult&) { return false; }),
            StopReason::kCancelled);
}

TEST(PlanSearchTest, CancelFromAnotherThread) {
  // An effectively endless search (every action, no result limit) stops
  // once another thread raises the flag.
  auto m = MakeGrid(Eval1(40, GridActions::kFive));
  std::atomic<bool> cancel{false};
  SearchOptions o = Options(SearchMode::kPsi, 0);
  o.beta = 1;
  // The memory cap is a safety net only.
  WorkBudget budget(WorkLimits{.max_memory_bytes = int64_t{1} << 30}, &cancel);
  auto search =
      PlanSearch::Create(m, MakeTestTable(5, 8), o, SearchCaches{}, &budget);
  ASSERT_TRUE(search.ok());
  std::thread other([&] { cancel.store(true); });
  const StopReason reason =
      (*search)->Run([](const PlanResult&) { return true; });
  other.join();
  EXPECT_EQ(reason, StopReason::kCancelled);
}

TEST(PlanSearchTest, DeadlineInThePast) {
  auto m = MakeGrid(Eval1(8, GridActions::kFive));
  auto dp = std::make_shared<const DpSolution>(*DpSolution::Solve(*m));
  WorkBudget budget(WorkLimits{.deadline = absl::Now() - absl::Seconds(1)});
  auto search = PlanSearch::Create(m, MakeTestTable(5, 8),
                                   Options(SearchMode::kCopsPaper, 0),
                                   SearchCaches{dp, nullptr, nullptr}, &budget);
  ASSERT_TRUE(search.ok());
  EXPECT_FALSE((*search)->Next().has_value());
  EXPECT_EQ((*search)->stop_reason(), StopReason::kDeadline);
  EXPECT_EQ((*search)->stats().nodes_expanded, 0);
}

// The budget's poll hook (the server's "has the client gone?") stops the
// search as its cancellation does.
TEST(PlanSearchTest, PollHookCancels) {
  auto m = MakeGrid(Eval1(8, GridActions::kFive));
  WorkBudget budget(WorkLimits{}, nullptr, [] { return true; });
  auto dp = std::make_shared<const DpSolution>(*DpSolution::Solve(*m));
  auto search = PlanSearch::Create(m, MakeTestTable(5, 8),
                                   Options(SearchMode::kCopsExact, 0),
                                   SearchCaches{dp, nullptr, nullptr}, &budget);
  ASSERT_TRUE(search.ok());
  EXPECT_EQ((*search)->Run([](const PlanResult&) { return true; }),
            StopReason::kCancelled);
  EXPECT_EQ((*search)->stats().nodes_expanded, 0);
}

TEST(PlanSearchTest, Validation) {
  auto m = MakeGrid(Eval1(4, GridActions::kFive));
  auto table = MakeTestTable(4, 8);
  EXPECT_THAT(PlanSearch::Create(m, table, Options(SearchMode::kCopsPaper, 1))
                  .status()
                  .message(),
              HasSubstr("table alphabet must be >= the number of actions 5, "
                        "got 4"));
  table = MakeTestTable(5, 8);
  SearchOptions o = Options(SearchMode::kPsi, 1);
  o.beta = -1;
  EXPECT_THAT(PlanSearch::Create(m, table, o).status().message(),
              HasSubstr("beta must be finite and >= 0, got -1"));
  o = Options(SearchMode::kCopsPaper, -2);
  EXPECT_THAT(PlanSearch::Create(m, table, o).status().message(),
              HasSubstr("max_results must be >= 0, got -2"));
  WorkBudget negative_nodes(WorkLimits{.max_nodes = -1});
  EXPECT_THAT(PlanSearch::Create(m, table, Options(SearchMode::kCopsPaper, 1),
                                 SearchCaches{}, &negative_nodes)
                  .status()
                  .message(),
              HasSubstr("max_nodes must be >= 0, got -1"));
  o = Options(SearchMode::kCopsPaper, 1);
  o.start_state = 99;
  EXPECT_THAT(PlanSearch::Create(m, table, o).status().message(),
              HasSubstr("start_state must be in 0..15, got 99"));
  o = Options(SearchMode::kCopsPaper, 1);
  o.bdm.block = 20;
  EXPECT_FALSE(PlanSearch::Create(m, table, o).ok());
  auto other = MakeGrid(Eval1(5, GridActions::kFive));
  auto dp = std::make_shared<const DpSolution>(*DpSolution::Solve(*other));
  EXPECT_THAT(PlanSearch::Create(m, table, Options(SearchMode::kCopsPaper, 1),
                                 SearchCaches{dp, nullptr, nullptr})
                  .status()
                  .message(),
              HasSubstr("dp must be solved for this automaton"));
}

// R - beta K reads V_t at every step; COPS only V_0 and the masks.
TEST(PlanSearchTest, PsiRefusesADpWithoutAllValues) {
  auto m = MakeGrid(Eval1(4, GridActions::kFive));
  auto table = MakeTestTable(5, 8);
  auto dp = std::make_shared<const DpSolution>(
      *DpSolution::Solve(*m, DpOptions{.keep_all_values = false}));
  EXPECT_THAT(PlanSearch::Create(m, table, Options(SearchMode::kPsi, 1),
                                 SearchCaches{dp, nullptr, nullptr})
                  .status()
                  .message(),
              HasSubstr("mode psi (R - beta K) needs the DP's values at every "
                        "step"));
  SearchOptions o = Options(SearchMode::kPsi, 1);
  o.dp.keep_all_values = false;  // solved by Create
  EXPECT_EQ(PlanSearch::Create(m, table, o).status().code(),
            absl::StatusCode::kInvalidArgument);
  for (SearchMode mode : {SearchMode::kCopsPaper, SearchMode::kCopsExact}) {
    absl::StatusOr<std::unique_ptr<PlanSearch>> search = PlanSearch::Create(
        m, table, Options(mode, 3), SearchCaches{dp, nullptr, nullptr});
    ASSERT_TRUE(search.ok()) << search.status();
    auto with_all = PlanSearch::Create(m, table, Options(mode, 3));
    ASSERT_TRUE(with_all.ok()) << with_all.status();
    for (int i = 0; i < 3; ++i) {
      std::optional<PlanResult> a = (*search)->Next();
      std::optional<PlanResult> b = (*with_all)->Next();
      ASSERT_EQ(a.has_value(), b.has_value());
      if (!a.has_value()) break;
      EXPECT_EQ(a->actions, b->actions);
      EXPECT_EQ(a->reward, b->reward);
    }
  }
}

// Two runs of each mode hand out the same sequences, values and node counts
// (and, with k = 20, that many: the equality of two empty runs proves
// nothing).
TEST(PlanSearchTest, Deterministic) {
  auto m = MakeGrid(Eval1(6, GridActions::kFive));
  for (SearchMode mode :
       {SearchMode::kCopsPaper, SearchMode::kCopsExact, SearchMode::kPsi}) {
    auto run = [&] {
      SearchOptions o = Options(mode, 20);
      o.beta = 0.5;
      auto search = PlanSearch::Create(m, MakeTestTable(5, 8, 7), o);
      EXPECT_TRUE(search.ok()) << search.status();
      std::vector<std::tuple<std::vector<int>, double, double, int64_t>> out;
      while (auto r = (*search)->Next()) {
        out.emplace_back(r->actions, r->reward, r->complexity,
                         r->nodes_expanded);
      }
      EXPECT_EQ((*search)->stop_reason(), StopReason::kFoundK);
      return out;
    };
    const auto first = run();
    EXPECT_EQ(first.size(), 20u) << SearchModeName(mode);
    EXPECT_EQ(first, run()) << SearchModeName(mode);
  }
}

// The states and reward a result carries are those of running its actions
// through the automaton (read off the search tree, not recomputed).
TEST(PlanSearchTest, ResultsMatchTheirRuns) {
  auto m = MakeGrid(Eval1(5, GridActions::kFive));
  for (SearchMode mode :
       {SearchMode::kCopsPaper, SearchMode::kCopsExact, SearchMode::kPsi}) {
    SearchOptions o = Options(mode, 50);
    o.beta = 0.25;
    auto search = PlanSearch::Create(m, MakeTestTable(5, 8), o);
    ASSERT_TRUE(search.ok()) << search.status();
    int n = 0;
    while (auto r = (*search)->Next()) {
      ++n;
      std::vector<StateId> states;
      absl::StatusOr<double> reward =
          m->Run(m->start_state(), r->actions, &states);
      ASSERT_TRUE(reward.ok());
      EXPECT_EQ(r->states, states) << SearchModeName(mode) << " " << n;
      EXPECT_EQ(r->reward, *reward) << SearchModeName(mode) << " " << n;
    }
    EXPECT_EQ(n, 50) << SearchModeName(mode);
  }
}

}  // namespace
}  // namespace kplan

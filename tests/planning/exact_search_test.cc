// COPS exact mode and the Psi solver against the brute-force reference.
#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "core/planning/brute_force.h"
#include "core/planning/completion_bound.h"
#include "core/planning/plan_search.h"
#include "gtest/gtest.h"
#include "planning_test_util.h"

namespace kplan {
namespace {

using testing::Digits;
using testing::MakeGrid;
using testing::MakeTestTable;
using testing::SharedB4Table;
using testing::SharedDir;

std::vector<PlanResult> RunAll(PlanSearch& search) {
  std::vector<PlanResult> out;
  while (std::optional<PlanResult> r = search.Next()) out.push_back(*r);
  return out;
}

struct Case {
  GridSpec grid;
  BdmConfig bdm;
};

std::vector<Case> SmallCases() {
  std::vector<Case> cases;
  GridSpec g5 = Eval1(5, GridActions::kFive);
  GridSpec g4x8 = Eval1(4, GridActions::kEight);
  g4x8.horizon = 5;  // diagonals leave slack: many optimal sequences
  GridSpec wander = Eval1(3, GridActions::kFive);
  wander.horizon = 7;
  wander.goals = {{3, 3}, {1, 3}};
  for (const GridSpec& g : {g5, g4x8, wander}) {
    cases.push_back({g, BdmConfig{Partition::kRecursive, 3, 2, 1}});
    cases.push_back({g, BdmConfig{Partition::kRecursive, 4, 1, 1}});
    cases.push_back({g, BdmConfig{Partition::kIgnore, 3, 2, 1}});
    cases.push_back({g, BdmConfig{Partition::kCorrelated, 4, 2, 2}});
  }
  return cases;
}

TEST(CopsExactTest, EqualsBruteForceOnSmallRooms) {
  auto table = MakeTestTable(9, 6, 3);
  for (const Case& c : SmallCases()) {
    auto m = MakeGrid(c.grid);
    SearchOptions o;
    o.mode = SearchMode::kCopsExact;
    o.bdm = c.bdm;
    o.max_results = 0;
    auto search = PlanSearch::Create(m, table, o);
    ASSERT_TRUE(search.ok()) << search.status();
    const std::vector<PlanResult> found = RunAll(**search);
    EXPECT_EQ((*search)->stop_reason(), StopReason::kExhausted);

    auto estimator = BdmEstimator::Create(table, c.bdm);
    ASSERT_TRUE(estimator.ok());
    BruteForceOptions bf;
    bf.optimal_only = &(*search)->dp();
    auto all = EnumerateSequences(*m, *estimator, m->start_state(), bf);
    ASSERT_TRUE(all.ok()) << all.status();
    ASSERT_EQ(found.size(), all->size());
    ASSERT_GT(found.size(), 5u);
    std::sort(all->begin(), all->end(), [](const auto& a, const auto& b) {
      return a.complexity < b.complexity;
    });
    std::set<std::vector<int>> want, got;
    for (size_t i = 0; i < found.size(); ++i) {
      EXPECT_NEAR(found[i].complexity, (*all)[i].complexity, 1e-9)
          << "rank " << i + 1 << " " << Digits(found[i].actions);
      EXPECT_NEAR(found[i].reward, (*all)[i].reward, 1e-12);
      want.insert((*all)[i].actions);
      got.insert(found[i].actions);
    }
    EXPECT_EQ(want, got);
  }
}

// A seeded random automaton with one table per t: the engine must follow
// the time-varying transitions and rewards.
TEST(CopsExactTest, TimeVaryingAutomatonEqualsBruteForce) {
  std::mt19937 rng(77);
  AutomatonSpec spec;
  spec.num_states = 6;
  spec.action_names = {"a", "b", "c"};
  spec.horizon = 7;
  for (int t = 0; t <= spec.horizon; ++t) {
    std::vector<int64_t> next(18);
    std::vector<double> reward(18);
    for (int i = 0; i < 18; ++i) {
      next[i] = static_cast<int64_t>(rng() % 6);
      reward[i] = static_cast<double>(rng() % 2);  // many ties
    }
    spec.next.push_back(next);
    spec.reward.push_back(reward);
  }
  absl::StatusOr<Automaton> made = Automaton::Create(spec);
  ASSERT_TRUE(made.ok()) << made.status();
  auto m = std::make_shared<const Automaton>(*std::move(made));
  auto table = MakeTestTable(3, 6, 8);
  SearchOptions o;
  o.mode = SearchMode::kCopsExact;
  o.bdm = BdmConfig{Partition::kRecursive, 3, 2, 1};
  o.max_results = 0;
  auto search = PlanSearch::Create(m, table, o);
  ASSERT_TRUE(search.ok()) << search.status();
  const std::vector<PlanResult> found = RunAll(**search);
  auto est = BdmEstimator::Create(table, o.bdm);
  BruteForceOptions bf;
  bf.optimal_only = &(*search)->dp();
  auto all = EnumerateSequences(*m, *est, m->start_state(), bf);
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(found.size(), all->size());
  ASSERT_GT(found.size(), 1u);
  std::sort(all->begin(), all->end(), [](const auto& a, const auto& b) {
    return a.complexity < b.complexity;
  });
  for (size_t i = 0; i < found.size(); ++i) {
    EXPECT_NEAR(found[i].complexity, (*all)[i].complexity, 1e-9);
    EXPECT_EQ(found[i].reward, (*search)->dp().Value(0, m->start_state()));
  }
}

TEST(CompletionBoundTest, NeverAboveAnyCompletion) {
  auto table = MakeTestTable(4, 6, 5);
  for (BdmConfig config : {BdmConfig{Partition::kRecursive, 4, 2, 1},
                           BdmConfig{Partition::kIgnore, 3, 1, 1},
                           BdmConfig{Partition::kRecursive, 5, 1, 1}}) {
    const uint32_t n = 9;
    auto bound = CompletionBound::Create(table, config, n);
    ASSERT_TRUE(bound.ok()) << bound.status();
    auto bdm = IncrementalBdm::Create(table, config);
    auto est = BdmEstimator::Create(table, config);
    ASSERT_TRUE(bdm.ok() && est.ok());
    // Every sequence over 3 symbols of length n; check all its prefixes.
    std::vector<Symbol> seq(n, 0);
    int tighter = 0;
    while (true) {
      const double k = est->EstimateUnchecked(seq);
      BdmPrefix p = bdm->Empty();
      // Up to and including the complete sequence, where the bound is exact
      // (a kept tail of length n % block used to be read out of range).
      for (uint32_t t = 0; t <= n; ++t) {
        const double b = bound->Bound(*bdm, p);
        ASSERT_LE(b, k + 1e-9) << "prefix length " << t;
        ASSERT_GE(b, bdm->LowerBound(p, n));
        if (t == n) {
          ASSERT_NEAR(b, k, 1e-9);
          break;
        }
        tighter += b > bdm->LowerBound(p, n) + 1e-9;
        p = bdm->Extend(p, seq[t]);
      }
      size_t i = 0;
      while (i < n && seq[i] == 2) seq[i++] = 0;
      if (i == n) break;
      ++seq[i];
    }
    EXPECT_GT(tighter, 0);
  }
}

// The open block is charged as a new distinct block exactly when no
// completed block begins with its symbols (not merely with its normalized
// form).
TEST(CompletionBoundTest, OpenBlockIsNewUnlessACompletedBlockStartsWithIt) {
  auto table = MakeTestTable(3, 6, 7);
  const BdmConfig config{Partition::kIgnore, 3, 1, 1};
  auto bound = CompletionBound::Create(table, config, 9);
  auto bdm = IncrementalBdm::Create(table, config);
  ASSERT_TRUE(bound.ok() && bdm.ok());
  const NormalizedIndex& index = table->index();
  auto value = [&](std::vector<Symbol> block) {
    return table->ValueAt(3, index.IndexOf(block));
  };
  auto prefix = [&](std::vector<Symbol> symbols) {
    BdmPrefix p = bdm->Empty();
    for (Symbol s : symbols) p = bdm->Extend(p, s);
    return p;
  };
  // Completions of the open "10" (normalized "01"): "010", "011", "012".
  const double open_least =
      std::min({value({0, 1, 0}), value({0, 1, 1}), value({0, 1, 2})});
  // One block after the open one: new, or one copy onto multiplicity 1.
  const double after = std::min(table->MinValue(3), 1.0);
  // "000": no completed block starts with "10".
  EXPECT_GE(bound->Bound(*bdm, prefix({0, 0, 0, 1, 0})),
            value({0, 0, 0}) + open_least + after - 1e-9);
  // "120" has the normalized prefix "01" too, but not the symbols "10".
  EXPECT_GE(bound->Bound(*bdm, prefix({1, 2, 0, 1, 0})),
            value({1, 2, 0}) + open_least + after - 1e-9);
  // "100" starts with "10": both remaining blocks may copy it, log2(3).
  EXPECT_LE(bound->Bound(*bdm, prefix({1, 0, 0, 1, 0})),
            value({1, 0, 0}) + std::log2(3.0) + 1e-9);
}

TEST(PsiSolverTest, EqualsBruteForceOverAllSequences) {
  auto table = MakeTestTable(9, 6, 11);
  GridSpec tiny = Eval1(3, GridActions::kFive);
  tiny.horizon = 3;  // 5^4 = 625 sequences
  GridSpec tiny8 = Eval1(3, GridActions::kEight);
  tiny8.horizon = 3;  // 8^4 = 4096
  for (const GridSpec& g : {tiny, tiny8}) {
    auto m = MakeGrid(g);
    for (double beta : {0.01, 0.2, 3.0}) {
      SearchOptions o;
      o.mode = SearchMode::kPsi;
      o.beta = beta;
      o.bdm = BdmConfig{Partition::kRecursive, 3, 2, 1};
      o.max_results = 0;
      auto search = PlanSearch::Create(m, table, o);
      ASSERT_TRUE(search.ok()) << search.status();
      const std::vector<PlanResult> found = RunAll(**search);
      auto est = BdmEstimator::Create(table, o.bdm);
      auto all = EnumerateSequences(*m, *est, m->start_state());
      ASSERT_TRUE(all.ok());
      ASSERT_EQ(found.size(), all->size());
      std::vector<double> want;
      for (const ScoredSequence& s : *all) {
        want.push_back(s.reward - beta * s.complexity);
      }
      std::sort(want.rbegin(), want.rend());
      std::set<std::vector<int>> seen;
      for (size_t i = 0; i < found.size(); ++i) {
        EXPECT_NEAR(found[i].objective, want[i], 1e-9) << "rank " << i + 1;
        EXPECT_NEAR(found[i].objective,
                    found[i].reward - beta * found[i].complexity, 1e-12);
        seen.insert(found[i].actions);
      }
      EXPECT_EQ(seen.size(), found.size());
    }
  }
}

TEST(PsiSolverTest, SmallBetaAgreesWithCopsExact) {
  auto table = MakeTestTable(5, 6, 2);
  auto m = MakeGrid(Eval1(5, GridActions::kFive));
  SearchOptions o;
  o.bdm = BdmConfig{Partition::kRecursive, 4, 2, 1};
  o.max_results = 25;
  o.mode = SearchMode::kCopsExact;
  auto exact = PlanSearch::Create(m, table, o);
  o.mode = SearchMode::kPsi;
  o.beta = 1e-6;
  auto psi = PlanSearch::Create(m, table, o);
  ASSERT_TRUE(exact.ok() && psi.ok());
  const auto a = RunAll(**exact);
  const auto b = RunAll(**psi);
  ASSERT_EQ(a.size(), 25u);
  ASSERT_EQ(b.size(), 25u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].complexity, b[i].complexity, 1e-9);
    EXPECT_EQ(b[i].reward, 1.0);
  }
}

TEST(CopsExactTest, Grid10B4MatchesBruteForce) {
  if (SharedDir().empty())
    GTEST_SKIP() << "shared data directory not found "
                    "(set KPLAN_SHARED_DIR)";
  auto table = SharedB4Table();
  ASSERT_NE(table, nullptr);
  auto m = MakeGrid(Eval1(10, GridActions::kFour));
  SearchOptions o;
  o.mode = SearchMode::kCopsExact;
  o.max_results = 40;
  auto search = PlanSearch::Create(m, table, o);
  ASSERT_TRUE(search.ok()) << search.status();
  const auto found = RunAll(**search);
  ASSERT_EQ(found.size(), 40u);
  auto est = BdmEstimator::Create(table, o.bdm);
  BruteForceOptions bf;
  bf.optimal_only = &(*search)->dp();
  auto all = EnumerateSequences(*m, *est, m->start_state(), bf);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 48620u);  // C(18, 9)
  std::sort(all->begin(), all->end(), [](const auto& a, const auto& b) {
    return a.complexity < b.complexity;
  });
  for (size_t i = 0; i < found.size(); ++i) {
    EXPECT_NEAR(found[i].complexity, (*all)[i].complexity, 1e-9)
        << "rank " << i + 1;
  }
}

}  // namespace
}  // namespace kplan

#include "core/planning/dynamic_programming.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "core/automaton/grid_world.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "planning_test_util.h"

namespace kplan {
namespace {

using testing::MakeGrid;

TEST(DynamicProgrammingTest, Eval1ValuesAndOptimalSets) {
  const GridSpec spec = Eval1(4, GridActions::kFive);
  auto m = MakeGrid(spec);
  absl::StatusOr<DpSolution> dp = DpSolution::Solve(*m);
  ASSERT_TRUE(dp.ok()) << dp.status();
  const StateId start = GridState(spec, {1, 1});
  EXPECT_EQ(dp->Value(0, start), 1.0);
  EXPECT_EQ(dp->Value(spec.horizon + 1, start), 0.0);
  // Only right (0) and down (1) keep the goal reachable in 6 steps.
  EXPECT_EQ(dp->OptimalMask(0, start), 0b11u);
  EXPECT_EQ(dp->Q(*m, 0, start, 2), 0.0);
  EXPECT_EQ(dp->Q(*m, 0, start, 0), 1.0);
  // One step before the end, next to the goal: only the move onto it.
  const StateId above = GridState(spec, {4, 3});
  EXPECT_EQ(dp->OptimalMask(spec.horizon, above), 0b10u);
  // C(6, 3) monotone paths.
  const OptimalSequenceCount paths = CountOptimalSequences(*m, *dp, start);
  EXPECT_EQ(paths.count, 20u);
  EXPECT_DOUBLE_EQ(paths.log2, std::log2(20.0));
  // Far away with no time left: nothing is reachable, every action ties.
  const StateId far = GridState(spec, {1, 1});
  EXPECT_EQ(dp->OptimalMask(spec.horizon, far), 0b11111u);
  EXPECT_GT(dp->bytes(), 0u);
}

// State 0 earns 1 a step by staying (action 0); actions 1..3 drop into
// state 1, where nothing is earned and all four actions tie. Over 2001 steps
// state 1 has 4^2001 = 2^4002 optimal sequences, beyond a double's range and
// beyond it again relative to state 0's single one.
TEST(DynamicProgrammingTest, CountsBeyondDoubleRangeKeepTheirLog) {
  AutomatonSpec spec;
  spec.num_states = 2;
  spec.action_names = {"stay", "a", "b", "c"};
  spec.horizon = 2000;
  spec.next = {{0, 1, 1, 1, 1, 1, 1, 1}};
  spec.reward = {{1, 0, 0, 0, 0, 0, 0, 0}};
  absl::StatusOr<Automaton> m = Automaton::Create(spec);
  ASSERT_TRUE(m.ok()) << m.status();
  absl::StatusOr<DpSolution> dp = DpSolution::Solve(*m);
  ASSERT_TRUE(dp.ok()) << dp.status();
  const OptimalSequenceCount from_start = CountOptimalSequences(*m, *dp, 0);
  EXPECT_EQ(from_start.count, 1u);
  EXPECT_EQ(from_start.log2, 0.0);
  const OptimalSequenceCount from_trap = CountOptimalSequences(*m, *dp, 1);
  EXPECT_EQ(from_trap.count, UINT64_MAX);
  EXPECT_DOUBLE_EQ(from_trap.log2, 4002.0);
}

TEST(DynamicProgrammingTest, StayingOnTheGoalEarnsEveryStep) {
  GridSpec spec = Eval1(3, GridActions::kFive);
  spec.horizon = 6;  // 7 steps: 4 to reach (3,3), then 3 more on it
  auto m = MakeGrid(spec);
  absl::StatusOr<DpSolution> dp = DpSolution::Solve(*m);
  ASSERT_TRUE(dp.ok());
  EXPECT_EQ(dp->Value(0, m->start_state()), 4.0);
}

TEST(DynamicProgrammingTest, ToleranceMakesNearTiesOptimal) {
  AutomatonSpec spec;
  spec.num_states = 1;
  spec.action_names = {"a", "b", "c"};
  spec.horizon = 0;
  spec.next = {{0, 0, 0}};
  spec.reward = {{1.0, 1.0 - 1e-12, 0.5}};
  absl::StatusOr<Automaton> m = Automaton::Create(spec);
  ASSERT_TRUE(m.ok());
  absl::StatusOr<DpSolution> dp = DpSolution::Solve(*m);
  ASSERT_TRUE(dp.ok());
  EXPECT_EQ(dp->OptimalMask(0, 0), 0b011u);
  dp = DpSolution::Solve(*m, DpOptions{.tolerance = 0});
  ASSERT_TRUE(dp.ok());
  EXPECT_EQ(dp->OptimalMask(0, 0), 0b001u);
  EXPECT_THAT(
      DpSolution::Solve(*m, DpOptions{.tolerance = -1}).status().message(),
      ::testing::HasSubstr("tolerance must be in [0, 1), got -1"));
}

TEST(DynamicProgrammingTest, TimeVaryingRewards) {
  AutomatonSpec spec;
  spec.num_states = 2;
  spec.action_names = {"stay", "flip"};
  spec.horizon = 1;
  spec.next = {{0, 1, 1, 0}, {0, 1, 1, 0}};
  // t = 0: nothing to earn; t = 1: being in state 1 and staying earns 3.
  spec.reward = {{0, 0, 0, 0}, {0, 0, 3, 0}};
  absl::StatusOr<Automaton> m = Automaton::Create(spec);
  ASSERT_TRUE(m.ok());
  absl::StatusOr<DpSolution> dp = DpSolution::Solve(*m);
  ASSERT_TRUE(dp.ok());
  EXPECT_EQ(dp->Value(0, 0), 3.0);
  EXPECT_EQ(dp->OptimalMask(0, 0), 0b10u);
  EXPECT_EQ(dp->OptimalMask(0, 1), 0b01u);
}

// A seeded random automaton with small integer rewards (so that actions tie)
// and time-varying layers.
Automaton RandomAutomaton(int num_states, int num_actions, int horizon,
                          uint32_t seed) {
  std::mt19937 rng(seed);
  AutomatonSpec spec;
  spec.num_states = num_states;
  for (int a = 0; a < num_actions; ++a) {
    spec.action_names.push_back("a" + std::to_string(a));
  }
  spec.horizon = horizon;
  const size_t entries = static_cast<size_t>(num_states) * num_actions;
  for (int t = 0; t <= horizon; ++t) {
    std::vector<int64_t>& next = spec.next.emplace_back(entries);
    std::vector<double>& reward = spec.reward.emplace_back(entries);
    for (size_t i = 0; i < entries; ++i) {
      next[i] = static_cast<int64_t>(rng() % num_states);
      reward[i] = static_cast<double>(rng() % 3);
    }
  }
  absl::StatusOr<Automaton> m = Automaton::Create(spec);
  if (!m.ok()) std::abort();
  return *std::move(m);
}

// 2, 5, 9, 17 and 40 actions: masks of 1, 1, 2, 4 and 8 bytes.
class MaskWidthTest : public ::testing::TestWithParam<int> {};

TEST_P(MaskWidthTest, SameMasksAndV0WithoutAllValues) {
  const int num_actions = GetParam();
  const Automaton m = RandomAutomaton(23, num_actions, 7, 1000 + num_actions);
  absl::StatusOr<DpSolution> all = DpSolution::Solve(m);
  absl::StatusOr<DpSolution> v0 =
      DpSolution::Solve(m, DpOptions{.keep_all_values = false});
  ASSERT_TRUE(all.ok()) << all.status();
  ASSERT_TRUE(v0.ok()) << v0.status();
  EXPECT_TRUE(all->has_all_values());
  EXPECT_FALSE(v0->has_all_values());
  const uint64_t all_actions =
      num_actions == 64 ? ~uint64_t{0} : (uint64_t{1} << num_actions) - 1;
  int ties = 0;
  for (int t = 0; t <= m.horizon(); ++t) {
    for (StateId s = 0; s < static_cast<StateId>(m.num_states()); ++s) {
      const uint64_t mask = all->OptimalMask(t, s);
      ASSERT_EQ(v0->OptimalMask(t, s), mask) << "t " << t << " s " << s;
      // The stored width holds exactly the actions: nothing from the
      // neighbouring entries leaks in, no action is cut off.
      ASSERT_EQ(mask & ~all_actions, 0u) << "t " << t << " s " << s;
      // Against the recursion (integer rewards: exact ties).
      uint64_t want = 0;
      for (int a = 0; a < num_actions; ++a) {
        if (all->Q(m, t, s, a) == all->Value(t, s)) want |= uint64_t{1} << a;
      }
      ASSERT_EQ(mask, want) << "t " << t << " s " << s;
      ties += std::popcount(mask) > 1;
    }
  }
  EXPECT_GT(ties, 0);
  for (StateId s = 0; s < static_cast<StateId>(m.num_states()); ++s) {
    EXPECT_EQ(v0->Value(0, s), all->Value(0, s)) << "s " << s;
  }
  for (bool keep : {true, false}) {
    const DpSolution& dp = keep ? *all : *v0;
    EXPECT_EQ(
        static_cast<int64_t>(dp.bytes()),
        DpSolution::BytesFor(m.num_states(), m.horizon(), num_actions, keep))
        << "keep_all_values " << keep;
  }
  const OptimalSequenceCount a = CountOptimalSequences(m, *all, 0);
  const OptimalSequenceCount b = CountOptimalSequences(m, *v0, 0);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.log2, b.log2);
}

INSTANTIATE_TEST_SUITE_P(Widths, MaskWidthTest,
                         ::testing::Values(2, 5, 9, 17, 40, 64));

TEST(DynamicProgrammingTest, BytesPerStateAndStep) {
  // A 4-connected grid: 1-byte masks; V_0 and V_1 only without all values.
  constexpr int kStates = 512 * 512, kHorizon = 999;
  EXPECT_EQ(DpSolution::BytesFor(kStates, kHorizon, 4, false),
            int64_t{1000} * kStates + 2 * kStates * 8 + 7);
  EXPECT_EQ(DpSolution::BytesFor(kStates, kHorizon, 4, true),
            int64_t{1000} * kStates + int64_t{1001} * kStates * 8 + 7);
  // 64 actions: the old layout, 8-byte masks with no padding.
  EXPECT_EQ(DpSolution::BytesFor(kStates, kHorizon, 64, true),
            int64_t{1000} * kStates * 8 + int64_t{1001} * kStates * 8);
}

TEST(DynamicProgrammingTest, BudgetIsChargedWhatSolveAllocates) {
  const Automaton m = RandomAutomaton(10, 3, 4, 7);
  for (bool keep : {true, false}) {
    const int64_t need = DpSolution::BytesFor(m.num_states(), m.horizon(),
                                              m.num_actions(), keep);
    WorkBudget exact(WorkLimits{.max_memory_bytes = need});
    EXPECT_TRUE(
        DpSolution::Solve(m, DpOptions{.keep_all_values = keep}, &exact).ok())
        << "keep_all_values " << keep;
    WorkBudget short_one(WorkLimits{.max_memory_bytes = need - 1});
    EXPECT_EQ(
        DpSolution::Solve(m, DpOptions{.keep_all_values = keep}, &short_one)
            .status()
            .code(),
        absl::StatusCode::kResourceExhausted)
        << "keep_all_values " << keep;
  }
}

}  // namespace
}  // namespace kplan

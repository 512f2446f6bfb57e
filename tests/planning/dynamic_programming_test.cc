#include "core/planning/dynamic_programming.h"

#include <cmath>
#include <cstdint>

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

}  // namespace
}  // namespace kplan

// The BFS path as a run of the grid world, with its complexity.
#include "core/requests/bfs_path.h"

#include <vector>

#include "core/complexity/lz76.h"
#include "core/maps/grid_paths.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

struct Room {
  GridSpec spec;
  Automaton automaton;
};

Room Build(GridSpec spec) {
  absl::StatusOr<Automaton> m = MakeGridWorld(spec);
  if (!m.ok()) std::abort();
  return Room{spec, *std::move(m)};
}

// 5 x 4, four actions, goal (5,4): d = 7 moves from (1,1), T = d - 1.
GridSpec ShortestRoom() {
  GridSpec spec;
  spec.width = 5;
  spec.height = 4;
  spec.actions = GridActions::kFour;
  spec.goals = {Cell{5, 4}};
  spec.horizon = 6;
  return spec;
}

TEST(BfsPathTest, IsARunOfTheAutomatonWithItsRewardAndComplexity) {
  const Room room = Build(ShortestRoom());
  const Lz76Estimator lz(4);
  absl::StatusOr<PlanResult> path =
      BfsPath(room.automaton, &room.spec, room.automaton.start_state(), lz);
  ASSERT_TRUE(path.ok()) << path.status();
  absl::StatusOr<std::vector<int>> want = BfsPathActions(room.spec);
  ASSERT_TRUE(want.ok());
  EXPECT_EQ(path->actions, *want);
  ASSERT_EQ(path->actions.size(), 7u);
  ASSERT_EQ(path->states.size(), 8u);
  EXPECT_EQ(path->states.front(), 0u);
  EXPECT_EQ(path->states.back(), GridState(room.spec, Cell{5, 4}));
  // The goal is reached at the last step only.
  EXPECT_EQ(path->reward, 1.0);
  EXPECT_EQ(path->objective, path->reward);
  const std::vector<Symbol> symbols(want->begin(), want->end());
  absl::StatusOr<double> bits = lz.Estimate(symbols);
  ASSERT_TRUE(bits.ok());
  EXPECT_EQ(path->complexity, *bits);
  EXPECT_GT(path->complexity, 0.0);
}

TEST(BfsPathTest, StartsFromTheGivenState) {
  const Room room = Build(ShortestRoom());
  const Lz76Estimator lz(4);
  // From (5,1) the goal is 3 moves away: runs of 7 actions do not fit.
  const StateId from = GridState(room.spec, Cell{5, 1});
  const absl::Status s = BfsPath(room.automaton, &room.spec, from, lz).status();
  EXPECT_EQ(s.message(),
            "include_bfs_path needs runs as long as a shortest path: from "
            "(5,1) a shortest path has 3 moves, but automaton.grid.horizon = "
            "6 gives runs of 7 actions; leave the horizon unset (it is then "
            "d - 1)");
}

TEST(BfsPathTest, NeedsAGridWorld) {
  const Room room = Build(ShortestRoom());
  const Lz76Estimator lz(4);
  EXPECT_THAT(BfsPath(room.automaton, nullptr, 0, lz).status().message(),
              HasSubstr("include_bfs_path needs a grid world"));
}

}  // namespace
}  // namespace kplan

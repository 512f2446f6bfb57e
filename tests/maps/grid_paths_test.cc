#include "core/maps/grid_paths.h"

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/automaton/grid_world.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/reference_bfs.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

constexpr int kRight = 0, kDown = 1, kLeft = 2, kUp = 3;

GridSpec Room(int width, int height, GridActions actions, Cell start,
              std::vector<Cell> goals, std::vector<Cell> obstacles = {}) {
  GridSpec spec;
  spec.width = width;
  spec.height = height;
  spec.actions = actions;
  spec.start = start;
  spec.goals = std::move(goals);
  spec.obstacles = std::move(obstacles);
  spec.horizon = 0;
  return spec;
}

StateId After(const Automaton& m, const GridSpec& spec, Cell from, int action) {
  return m.Next(0, GridState(spec, from), action);
}

// --- The corner rule (core/automaton/grid_world.h) --------------------------

TEST(CornerRuleTest, DiagonalNeedsBothOrthogonalNeighboursFree) {
  // Actions of kEight: 4 down-right, 5 down-left, 6 up-left, 7 up-right.
  // . # .
  // . . .
  // . . .
  GridSpec spec = Room(3, 3, GridActions::kEight, {1, 1}, {{3, 3}}, {{2, 1}});
  absl::StatusOr<Automaton> m = MakeGridWorld(spec);
  ASSERT_TRUE(m.ok()) << m.status();
  // (1,1) -> (2,2) passes (2,1), an obstacle: stays.
  EXPECT_EQ(After(*m, spec, {1, 1}, 4), GridState(spec, {1, 1}));
  // (3,1) -> (2,2) passes (2,1) as well.
  EXPECT_EQ(After(*m, spec, {3, 1}, 5), GridState(spec, {3, 1}));
  // (1,2) -> (2,1) enters the obstacle.
  EXPECT_EQ(After(*m, spec, {1, 2}, 7), GridState(spec, {1, 2}));
  // (2,2) -> (1,1) passes (1,2), free, and (2,1), blocked.
  EXPECT_EQ(After(*m, spec, {2, 2}, 6), GridState(spec, {2, 2}));
  // (2,2) -> (3,3): both (3,2) and (2,3) free.
  EXPECT_EQ(After(*m, spec, {2, 2}, 4), GridState(spec, {3, 3}));
  // (1,2) -> (2,3): (2,2) and (1,3) free.
  EXPECT_EQ(After(*m, spec, {1, 2}, 4), GridState(spec, {2, 3}));
  // Orthogonal moves only check their target.
  EXPECT_EQ(After(*m, spec, {1, 1}, kDown), GridState(spec, {1, 2}));

  // The other neighbour blocked: (1,1) -> (2,2) passes (1,2).
  spec.obstacles = {{1, 2}};
  m = MakeGridWorld(spec);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(After(*m, spec, {1, 1}, 4), GridState(spec, {1, 1}));
  EXPECT_EQ(After(*m, spec, {2, 1}, 5), GridState(spec, {2, 1}));
  EXPECT_EQ(After(*m, spec, {2, 1}, 4), GridState(spec, {3, 2}));

  // Off the room: a diagonal from an edge or a corner stays.
  spec.obstacles.clear();
  m = MakeGridWorld(spec);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(After(*m, spec, {3, 2}, 4), GridState(spec, {3, 2}));
  EXPECT_EQ(After(*m, spec, {2, 3}, 4), GridState(spec, {2, 3}));
  EXPECT_EQ(After(*m, spec, {1, 1}, 6), GridState(spec, {1, 1}));
  EXPECT_EQ(After(*m, spec, {1, 1}, 4), GridState(spec, {2, 2}));
}

TEST(CornerRuleTest, GridMoveTargetIsTheRule) {
  // # .
  // . .
  const GridSpec spec =
      Room(2, 2, GridActions::kNine, {2, 2}, {{2, 1}}, {{1, 1}});
  absl::StatusOr<std::vector<bool>> blocked = GridBlockedCells(spec);
  ASSERT_TRUE(blocked.ok()) << blocked.status();
  EXPECT_EQ(*blocked, (std::vector<bool>{true, false, false, false}));
  const std::vector<GridMove> moves = GridMoves(GridActions::kNine);
  ASSERT_EQ(moves.size(), 9u);
  EXPECT_EQ(std::string(moves[4].name), "stay");
  // From (2,1): down-left to (1,2) passes (1,1), blocked.
  EXPECT_EQ(GridMoveTarget(spec, *blocked, {2, 1}, moves[6]), (Cell{2, 1}));
  // From (2,2): up-left is the obstacle itself; up and left are free.
  EXPECT_EQ(GridMoveTarget(spec, *blocked, {2, 2}, moves[7]), (Cell{2, 2}));
  EXPECT_EQ(GridMoveTarget(spec, *blocked, {2, 2}, moves[3]), (Cell{2, 1}));
  EXPECT_EQ(GridMoveTarget(spec, *blocked, {2, 2}, moves[4]), (Cell{2, 2}));
  // The room without the obstacle: the diagonals move.
  const std::vector<bool> open(4, false);
  EXPECT_EQ(GridMoveTarget(spec, open, {2, 1}, moves[6]), (Cell{1, 2}));
  EXPECT_EQ(GridMoveTarget(spec, open, {2, 2}, moves[7]), (Cell{1, 1}));
}

// The paper's rooms have no obstacles, so no corner to cut: every diagonal
// with its target in the room moves.
TEST(CornerRuleTest, OpenRoomsAreUnchanged) {
  const GridSpec spec = Eval1(5, GridActions::kNine);
  absl::StatusOr<Automaton> m = MakeGridWorld(spec);
  ASSERT_TRUE(m.ok()) << m.status();
  const std::vector<GridMove> moves = GridMoves(spec.actions);
  for (int s = 0; s < m->num_states(); ++s) {
    const Cell c = GridCell(spec, s);
    for (int a = 0; a < m->num_actions(); ++a) {
      const Cell to{c.x + moves[a].dx, c.y + moves[a].dy};
      const bool inside = to.x >= 1 && to.x <= 5 && to.y >= 1 && to.y <= 5;
      EXPECT_EQ(m->Next(0, s, a),
                inside ? GridState(spec, to) : static_cast<StateId>(s));
    }
  }
}

// --- Shortest paths ----------------------------------------------------------

// The fewest steps from the start to a goal, by the tests' own BFS.
int BruteForceMoves(const Automaton& m, const GridSpec& spec) {
  std::vector<bool> goal(m.num_states(), false);
  for (Cell g : spec.goals) goal[GridState(spec, g)] = true;
  return testing::ReferenceMoves(m, GridState(spec, spec.start), goal);
}

// The test's own statement of the move rule, to check the tables with.
Cell ExpectedTarget(const GridSpec& spec, const std::vector<bool>& blocked,
                    Cell c, int dx, int dy) {
  auto free = [&](Cell d) {
    return d.x >= 1 && d.x <= spec.width && d.y >= 1 && d.y <= spec.height &&
           !blocked[(d.y - 1) * spec.width + (d.x - 1)];
  };
  const Cell to{c.x + dx, c.y + dy};
  if (!free(to)) return c;
  if (dx != 0 && dy != 0 && (!free({c.x + dx, c.y}) || !free({c.x, c.y + dy})))
    return c;
  return to;
}

// Checks a path: d actions, none of them "stay" or a bump, that end on a
// goal and visit no goal before.
void ExpectValidPath(const GridSpec& spec, const std::vector<int>& path,
                     int d) {
  ASSERT_EQ(static_cast<int>(path.size()), d);
  GridSpec run = spec;
  run.horizon = std::max(d - 1, 0);
  absl::StatusOr<Automaton> m = MakeGridWorld(run);
  ASSERT_TRUE(m.ok()) << m.status();
  std::vector<StateId> states;
  absl::StatusOr<double> reward = m->Run(m->start_state(), path, &states);
  ASSERT_TRUE(reward.ok()) << reward.status();
  std::vector<bool> goal(m->num_states(), false);
  for (Cell g : spec.goals) goal[GridState(spec, g)] = true;
  EXPECT_TRUE(goal[states.back()]);
  for (size_t t = 0; t + 1 < states.size(); ++t) {
    EXPECT_NE(states[t], states[t + 1]) << "step " << t << " does not move";
    EXPECT_FALSE(goal[states[t]]) << "goal before the end at step " << t;
  }
  EXPECT_EQ(*reward, d > 0 ? 1.0 : 0.0);
}

TEST(GridPathsTest, MatchesBruteForceOnRandomMaps) {
  int reachable = 0, unreachable = 0;
  for (GridActions actions : {GridActions::kFour, GridActions::kFive,
                              GridActions::kEight, GridActions::kNine}) {
    std::mt19937 rng(12345 + static_cast<int>(actions));
    for (int trial = 0; trial < 300; ++trial) {
      GridSpec spec;
      spec.actions = actions;
      spec.width = std::uniform_int_distribution<int>(1, 12)(rng);
      spec.height = std::uniform_int_distribution<int>(1, 12)(rng);
      spec.horizon = 0;
      const int density = std::uniform_int_distribution<int>(0, 45)(rng);
      std::vector<bool> blocked(spec.width * spec.height);
      std::vector<Cell> free;
      for (int y = 1; y <= spec.height; ++y) {
        for (int x = 1; x <= spec.width; ++x) {
          if (std::uniform_int_distribution<int>(0, 99)(rng) < density) {
            spec.obstacles.push_back({x, y});
            blocked[(y - 1) * spec.width + (x - 1)] = true;
          } else {
            free.push_back({x, y});
          }
        }
      }
      if (free.empty()) continue;
      auto pick = [&] {
        return free[std::uniform_int_distribution<size_t>(
            0, free.size() - 1)(rng)];
      };
      spec.start = pick();
      spec.goals = {pick()};
      if (trial % 3 == 0) spec.goals.push_back(pick());
      const std::string where =
          absl::StrFormat("trial %d: %dx%d, %d actions", trial, spec.width,
                          spec.height, GridActionCount(actions));

      absl::StatusOr<Automaton> m = MakeGridWorld(spec);
      ASSERT_TRUE(m.ok()) << m.status();
      const std::vector<GridMove> moves = GridMoves(actions);
      for (int s = 0; s < m->num_states(); ++s) {
        const Cell c = GridCell(spec, s);
        for (int a = 0; a < m->num_actions(); ++a) {
          ASSERT_EQ(m->Next(0, s, a),
                    GridState(spec, ExpectedTarget(spec, blocked, c,
                                                   moves[a].dx, moves[a].dy)))
              << where;
        }
      }
      const int expected = BruteForceMoves(*m, spec);
      absl::StatusOr<int> d = ShortestPathMoves(spec);
      absl::StatusOr<std::vector<int>> path = BfsPathActions(spec);
      if (expected < 0) {
        ++unreachable;
        ASSERT_FALSE(d.ok()) << where;
        EXPECT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument);
        EXPECT_THAT(d.status().message(), HasSubstr("no path from start"));
        EXPECT_EQ(path.status(), d.status());
        continue;
      }
      ++reachable;
      ASSERT_TRUE(d.ok()) << where << ": " << d.status();
      EXPECT_EQ(*d, expected) << where;
      ASSERT_TRUE(path.ok()) << path.status();
      ExpectValidPath(spec, *path, expected);
    }
  }
  // The seeds cover both outcomes.
  EXPECT_GT(reachable, 500);
  EXPECT_GT(unreachable, 50);
}

TEST(GridPathsTest, TieRuleOnHandCheckedExamples) {
  // 3x3 open room, 4 actions, (1,1) to (3,3). FIFO with right, down, left,
  // up: (1,1) finds (2,1) and (1,2); (2,1) finds (3,1) and (2,2); (1,2)
  // finds (1,3); (3,1) finds (3,2); (2,2) finds (2,3); (1,3) nothing new;
  // (3,2) finds the goal (3,3) moving down. First parents back:
  // (3,3) <- (3,2) <- (3,1) <- (2,1) <- (1,1).
  GridSpec spec = Room(3, 3, GridActions::kFour, {1, 1}, {{3, 3}});
  absl::StatusOr<std::vector<int>> path = BfsPathActions(spec);
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_EQ(*path, (std::vector<int>{kRight, kRight, kDown, kDown}));
  EXPECT_EQ(CountTurns(*path), 1);
  EXPECT_EQ(*ShortestPathMoves(spec), 4);

  // The same with "stay" (kFive): stay is never used, the indices agree.
  spec.actions = GridActions::kFive;
  EXPECT_EQ(*BfsPathActions(spec),
            (std::vector<int>{kRight, kRight, kDown, kDown}));

  // 8 actions: (1,1) finds (2,1), (1,2), then (2,2) down-right (4); (2,2)
  // is expanded after (2,1) and (1,2), whose moves do not reach (3,3), and
  // reaches it down-right.
  spec.actions = GridActions::kEight;
  EXPECT_EQ(*BfsPathActions(spec), (std::vector<int>{4, 4}));
  // With kNine the diagonals are 5..8.
  spec.actions = GridActions::kNine;
  EXPECT_EQ(*BfsPathActions(spec), (std::vector<int>{5, 5}));

  // An obstacle at (2,2), 8 actions: every diagonal out of (1,1), (2,1) or
  // (1,2) lands on or passes (2,2), so the path goes round. By hand: (1,1)
  // finds (2,1), (1,2); (2,1) finds (3,1); (1,2) finds (1,3); (3,1) finds
  // (3,2); (1,3) finds (2,3); (3,2) finds (3,3) moving down.
  spec = Room(3, 3, GridActions::kEight, {1, 1}, {{3, 3}}, {{2, 2}});
  EXPECT_EQ(*BfsPathActions(spec),
            (std::vector<int>{kRight, kRight, kDown, kDown}));

  // Two goals at distance 1: the first one discovered wins (right before
  // up), whatever their order in the spec.
  spec = Room(3, 3, GridActions::kFour, {2, 2}, {{2, 1}, {3, 2}});
  EXPECT_EQ(*BfsPathActions(spec), (std::vector<int>{kRight}));
  spec.goals = {{1, 2}, {2, 1}};  // left (2) before up (3)
  EXPECT_EQ(*BfsPathActions(spec), (std::vector<int>{kLeft}));
  spec.goals = {{2, 1}};
  EXPECT_EQ(*BfsPathActions(spec), (std::vector<int>{kUp}));

  // The nearest goal, not the first listed.
  spec = Room(5, 1, GridActions::kFour, {3, 1}, {{5, 1}, {2, 1}});
  EXPECT_EQ(*BfsPathActions(spec), (std::vector<int>{kLeft}));
}

TEST(GridPathsTest, StartOnGoalAndHorizonIgnored) {
  GridSpec spec = Room(4, 4, GridActions::kFour, {2, 3}, {{2, 3}});
  spec.horizon = -7;  // ignored
  EXPECT_EQ(*ShortestPathMoves(spec), 0);
  EXPECT_TRUE(BfsPathActions(spec)->empty());
  spec.goals = {{4, 4}, {2, 3}};
  EXPECT_EQ(*ShortestPathMoves(spec), 0);
}

TEST(GridPathsTest, CornerRuleLengthensPaths) {
  // . #
  // . .
  // 8 actions: (1,1) -> (2,2) would cut the corner at (2,1).
  GridSpec spec = Room(2, 2, GridActions::kEight, {1, 1}, {{2, 2}}, {{2, 1}});
  EXPECT_EQ(*ShortestPathMoves(spec), 2);
  EXPECT_EQ(*BfsPathActions(spec), (std::vector<int>{kDown, kRight}));
  // Without the obstacle, one diagonal.
  spec.obstacles.clear();
  EXPECT_EQ(*ShortestPathMoves(spec), 1);
}

TEST(GridPathsTest, UnreachableGoalAndInvalidSpecs) {
  // . #
  // # .   the only way would squeeze between the two obstacles.
  GridSpec spec =
      Room(2, 2, GridActions::kEight, {1, 1}, {{2, 2}}, {{2, 1}, {1, 2}});
  absl::StatusOr<int> d = ShortestPathMoves(spec);
  EXPECT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(d.status().message(),
            "no path from start (1,1) to any goal (e.g. (2,2)) with "
            "8-connected moves (no corner cutting)");
  spec.actions = GridActions::kFour;
  EXPECT_EQ(BfsPathActions(spec).status().message(),
            "no path from start (1,1) to any goal (e.g. (2,2)) with "
            "4-connected moves");
  spec.actions = GridActions::kFive;
  EXPECT_THAT(ShortestPathMoves(spec).status().message(),
              HasSubstr("with 4-connected moves"));

  // What MakeGridWorld refuses, with its messages.
  spec = Room(3, 3, GridActions::kFour, {1, 1}, {{3, 3}}, {{3, 3}});
  EXPECT_THAT(ShortestPathMoves(spec).status().message(),
              HasSubstr("goals[0] must not be an obstacle, got (3,3)"));
  spec = Room(3, 3, GridActions::kFour, {4, 1}, {{3, 3}});
  EXPECT_THAT(BfsPathActions(spec).status().message(),
              HasSubstr("start must lie in the 3x3 room"));
  spec = Room(3, 3, GridActions::kFour, {1, 1}, {});
  EXPECT_THAT(ShortestPathMoves(spec).status().message(),
              HasSubstr("goals must not be empty"));
  spec = Room(0, 3, GridActions::kFour, {1, 1}, {{1, 1}});
  EXPECT_THAT(ShortestPathMoves(spec).status().message(),
              HasSubstr("width must be >= 1, got 0"));
}

TEST(GridPathsTest, LargeOpenMap) {
  GridSpec spec = Room(256, 256, GridActions::kFour, {1, 1}, {{256, 256}});
  EXPECT_EQ(*ShortestPathMoves(spec), 510);
  spec.actions = GridActions::kEight;
  absl::StatusOr<std::vector<int>> path = BfsPathActions(spec);
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_EQ(path->size(), 255u);
  EXPECT_EQ(CountTurns(*path), 0);
}

TEST(GridPathsTest, CountTurns) {
  EXPECT_EQ(CountTurns({}), 0);
  EXPECT_EQ(CountTurns({3}), 0);
  EXPECT_EQ(CountTurns({0, 0, 0}), 0);
  EXPECT_EQ(CountTurns({0, 1, 0, 0, 2}), 3);
}

}  // namespace
}  // namespace kplan

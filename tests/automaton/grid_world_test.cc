#include "core/automaton/grid_world.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

TEST(GridWorldTest, MovesWallsAndRewards) {
  GridSpec spec;
  spec.width = 3;
  spec.height = 2;
  spec.actions = GridActions::kFive;
  spec.start = {1, 1};
  spec.goals = {{3, 2}};
  spec.obstacles = {{2, 2}};
  spec.horizon = 4;
  absl::StatusOr<Automaton> m = MakeGridWorld(spec);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->num_states(), 6);
  EXPECT_EQ(m->num_actions(), 5);
  EXPECT_EQ(m->action_names()[4], "stay");
  const StateId s11 = GridState(spec, {1, 1});
  EXPECT_EQ(m->Next(0, s11, 0), GridState(spec, {2, 1}));  // right
  EXPECT_EQ(m->Next(0, s11, 2), s11);                      // wall
  EXPECT_EQ(m->Next(0, s11, 3), s11);                      // wall
  EXPECT_EQ(m->Next(0, GridState(spec, {2, 1}), 1),        // obstacle
            GridState(spec, {2, 1}));
  const StateId s31 = GridState(spec, {3, 1});
  EXPECT_EQ(m->Next(0, s31, 1), GridState(spec, {3, 2}));
  EXPECT_EQ(m->Reward(0, s31, 1), 1.0);
  EXPECT_EQ(m->Reward(0, GridState(spec, {3, 2}), 4), 1.0);  // stay on goal
  EXPECT_EQ(m->Reward(0, s31, 4), 0.0);
  EXPECT_EQ(GridCell(spec, s31), (Cell{3, 1}));
}

TEST(GridWorldTest, ActionVariants) {
  for (auto [actions, count] :
       {std::pair{GridActions::kFour, 4}, std::pair{GridActions::kFive, 5},
        std::pair{GridActions::kEight, 8}, std::pair{GridActions::kNine, 9}}) {
    GridSpec spec = Eval1(4, actions);
    absl::StatusOr<Automaton> m = MakeGridWorld(spec);
    ASSERT_TRUE(m.ok()) << m.status();
    EXPECT_EQ(m->num_actions(), count);
    EXPECT_EQ(GridActionCount(actions), count);
  }
  GridSpec spec = Eval1(4, GridActions::kEight);
  absl::StatusOr<Automaton> m = MakeGridWorld(spec);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->action_names()[4], "down-right");
  EXPECT_EQ(m->Next(0, GridState(spec, {1, 1}), 4), GridState(spec, {2, 2}));
  EXPECT_TRUE(ParseGridActions("9").ok());
  EXPECT_THAT(ParseGridActions("6").status().message(), HasSubstr("got \"6\""));
}

TEST(GridWorldTest, Presets) {
  const GridSpec e1 = Eval1(10);
  EXPECT_EQ(e1.horizon, 17);
  EXPECT_EQ(e1.goals, (std::vector<Cell>{{10, 10}}));
  EXPECT_EQ(Eval1(60).horizon, 117);
  const GridSpec corner = Eval2Corner();
  EXPECT_EQ(corner.width, 60);
  EXPECT_EQ(corner.horizon, 119);
  EXPECT_EQ(corner.goals, (std::vector<Cell>{{60, 60}}));
  EXPECT_EQ(Eval2Center().goals, (std::vector<Cell>{{30, 30}}));
  EXPECT_TRUE(MakeGridWorld(corner).ok());
}

TEST(GridWorldTest, ValidationNamesFields) {
  GridSpec spec = Eval1(5);
  spec.width = 0;
  EXPECT_THAT(MakeGridWorld(spec).status().message(),
              HasSubstr("width must be >= 1, got 0"));
  spec = Eval1(5);
  spec.goals = {{6, 1}};
  EXPECT_THAT(MakeGridWorld(spec).status().message(),
              HasSubstr("goals[0] must lie in the 5x5 room (1-based), got "
                        "(6,1)"));
  spec = Eval1(5);
  spec.obstacles = {{1, 1}};
  EXPECT_THAT(MakeGridWorld(spec).status().message(),
              HasSubstr("start must not be an obstacle, got (1,1)"));
  spec = Eval1(5);
  spec.goals.clear();
  EXPECT_THAT(MakeGridWorld(spec).status().message(),
              HasSubstr("goals must not be empty"));
  spec = Eval1(5);
  spec.horizon = -3;
  EXPECT_THAT(MakeGridWorld(spec).status().message(),
              HasSubstr("horizon must be >= 0, got -3"));
}

// Found by fuzzing: a large room used to allocate its |S| * |A| tables
// (gigabytes) before Automaton::Create() refused it. The cap counts the one
// stationary layer: |S| * |A| <= kMaxSize whatever the horizon.
TEST(GridWorldTest, RefusesOversizedWorldsBeforeBuildingThem) {
  GridSpec spec = Eval1(15000);  // 2.25 * 10^8 cells, 5 actions
  spec.horizon = 35;
  absl::StatusOr<Automaton> m = MakeGridWorld(spec);
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(m.status().message(),
              HasSubstr("num_states * num_actions * layers must be <= "
                        "1073741824, got 225000000 * 5 * 1"));
  spec.horizon = 0;
  EXPECT_THAT(MakeGridWorld(spec).status().message(),
              HasSubstr("got 225000000 * 5 * 1"));
  spec.horizon = -2;
  m = MakeGridWorld(spec);
  EXPECT_THAT(m.status().message(), HasSubstr("horizon must be >= 0, got -2"));
}

// A 256 x 256 MovingAI map with 4 actions and T = 399 stores 2^18 * 4
// entries; |S| * |A| * (T + 1) would be 4.2 * 10^8 (and an 8-action
// 512 x 512 map with T = 999 2.1 * 10^9, over kMaxSize), but only one layer
// is stored.
TEST(GridWorldTest, LongHorizonsOnLargeMapsAreAccepted) {
  GridSpec spec = Eval1(256, GridActions::kFour);
  spec.horizon = 399;
  absl::StatusOr<Automaton> m = MakeGridWorld(spec);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->num_states(), 256 * 256);
  EXPECT_EQ(m->horizon(), 399);
  EXPECT_TRUE(m->stationary());

  spec = Eval1(512, GridActions::kEight);
  spec.horizon = 999;
  m = MakeGridWorld(spec);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->steps(), 1000);
}

}  // namespace
}  // namespace kplan

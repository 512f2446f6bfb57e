// GridRequest's rules: presets and overrides, the required room size,
// goal positions, maps, the default horizon, the size cap and the build's
// reservation.
#include "core/requests/grid_request.h"

#include <cstdint>
#include <string>
#include <vector>

#include "core/maps/grid_paths.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

constexpr int64_t kCap = int64_t{1} << 26;

// A reservation that records what it was asked for.
struct Recorder {
  std::vector<int64_t> calls;
  absl::Status answer = absl::OkStatus();
  absl::Status operator()(int64_t bytes) {
    calls.push_back(bytes);
    return answer;
  }
};

absl::StatusOr<BuiltGrid> Build(const GridRequest& request,
                                Recorder& recorder) {
  return BuildGrid(request, kCap,
                   [&](int64_t bytes) { return recorder(bytes); });
}

absl::Status BuildError(const GridRequest& request) {
  Recorder recorder;
  return Build(request, recorder).status();
}

GridRequest Room(int width, int height) {
  GridRequest r;
  r.width = width;
  r.height = height;
  r.goals = {Cell{width, height}};
  return r;
}

// A 4 x 3 map with a wall at x = 2, rows 1 and 2.
constexpr char kMap[] =
    "type octile\nheight 3\nwidth 4\nmap\n"
    ".@..\n"
    ".@..\n"
    "....\n";

TEST(GridRequestTest, Eval1PresetFillsTheRoomAndItsHorizon) {
  GridRequest r;
  r.preset = GridPreset::kEval1;
  r.size = 6;
  r.actions = GridActions::kFour;
  Recorder recorder;
  absl::StatusOr<BuiltGrid> built = Build(r, recorder);
  ASSERT_TRUE(built.ok()) << built.status();
  EXPECT_EQ(built->spec.width, 6);
  EXPECT_EQ(built->spec.height, 6);
  EXPECT_EQ(built->spec.goals, (std::vector<Cell>{Cell{6, 6}}));
  EXPECT_EQ(built->spec.horizon, 2 * (6 - 1) - 1);
  EXPECT_EQ(built->automaton->num_states(), 36);
  EXPECT_EQ(built->automaton->num_actions(), 4);
  // A preset's horizon is its own: no search.
  EXPECT_EQ(built->shortest_moves, -1);
}

TEST(GridRequestTest, FieldsOverrideThePreset) {
  GridRequest r;
  r.preset = GridPreset::kEval2Corner;
  r.width = 7;
  r.height = 4;
  r.goals = {Cell{3, 2}};
  r.horizon = 5;
  Recorder recorder;
  absl::StatusOr<BuiltGrid> built = Build(r, recorder);
  ASSERT_TRUE(built.ok()) << built.status();
  EXPECT_EQ(built->spec.width, 7);
  EXPECT_EQ(built->spec.height, 4);
  EXPECT_EQ(built->spec.goals, (std::vector<Cell>{Cell{3, 2}}));
  EXPECT_EQ(built->spec.horizon, 5);
}

TEST(GridRequestTest, Eval1NeedsASizeOfAtLeastTwo) {
  GridRequest r;
  r.preset = GridPreset::kEval1;
  EXPECT_THAT(BuildError(r).message(),
              HasSubstr("automaton.grid.size must be >= 2 for preset EVAL1, "
                        "got none"));
  r.size = 1;
  EXPECT_THAT(BuildError(r).message(), HasSubstr("got 1"));
}

// No preset: every field comes from the request; there is no default room.
TEST(GridRequestTest, WithoutPresetOrMapTheRoomSizeIsRequired) {
  GridRequest r;
  r.goals = {Cell{3, 3}};
  Recorder recorder;
  const absl::Status none = Build(r, recorder).status();
  EXPECT_EQ(none.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(none.message(),
            "automaton.grid.width and automaton.grid.height (or size, map or "
            "preset) are required without a preset, got none");
  EXPECT_TRUE(recorder.calls.empty()) << "refused before anything is built";

  r.width = 7;
  EXPECT_EQ(BuildError(r).message(),
            "automaton.grid.height (or size, map or preset) is required "
            "without a preset, got only automaton.grid.width = 7");
  r.width.reset();
  r.height = 4;
  EXPECT_EQ(BuildError(r).message(),
            "automaton.grid.width (or size, map or preset) is required "
            "without a preset, got only automaton.grid.height = 4");

  r.height.reset();
  r.size = 4;
  absl::StatusOr<BuiltGrid> sized = Build(r, recorder);
  ASSERT_TRUE(sized.ok()) << sized.status();
  EXPECT_EQ(sized->spec.width, 4);
  EXPECT_EQ(sized->spec.height, 4);
}

TEST(GridRequestTest, WithoutPresetThereIsNoDefaultGoal) {
  GridRequest r = Room(4, 4);
  r.goals.clear();
  EXPECT_THAT(BuildError(r).message(), HasSubstr("automaton.grid.goals"));
}

TEST(GridRequestTest, GoalPositionIsOfTheRoomAsSized) {
  GridRequest r;
  r.preset = GridPreset::kEval1;
  r.size = 5;
  r.width = 8;  // overrides the preset's width before the goal is placed
  r.goal_position = GridGoalPosition::kCorner;
  Recorder recorder;
  absl::StatusOr<BuiltGrid> corner = Build(r, recorder);
  ASSERT_TRUE(corner.ok()) << corner.status();
  EXPECT_EQ(corner->spec.goals, (std::vector<Cell>{Cell{8, 5}}));
  r.goal_position = GridGoalPosition::kCenter;
  absl::StatusOr<BuiltGrid> center = Build(r, recorder);
  ASSERT_TRUE(center.ok()) << center.status();
  EXPECT_EQ(center->spec.goals, (std::vector<Cell>{Cell{4, 3}}));
}

TEST(GridRequestTest, GoalsAndGoalPositionAreExclusive) {
  GridRequest r = Room(5, 5);
  r.goal_position = GridGoalPosition::kCenter;
  EXPECT_EQ(BuildError(r).message(),
            "automaton.grid: give goals or goal_position, not both (got 1 "
            "goals and goal_position GRID_GOAL_POSITION_CENTER)");
}

TEST(GridRequestTest, AMapGivesTheRoomAndItsObstacles) {
  GridRequest r;
  r.map = kMap;
  r.start = Cell{1, 1};
  r.goals = {Cell{3, 1}};
  Recorder recorder;
  absl::StatusOr<BuiltGrid> built = Build(r, recorder);
  ASSERT_TRUE(built.ok()) << built.status();
  EXPECT_EQ(built->spec.width, 4);
  EXPECT_EQ(built->spec.height, 3);
  EXPECT_EQ(built->spec.obstacles, (std::vector<Cell>{Cell{2, 1}, Cell{2, 2}}));
  // Around the wall (no diagonals with five actions): down twice, right
  // twice, up twice.
  EXPECT_EQ(built->shortest_moves, 6);
  EXPECT_EQ(built->spec.horizon, 5);
}

TEST(GridRequestTest, AMapTakesNoSizeObstaclesOrPresetAndNeedsAStart) {
  GridRequest r;
  r.map = kMap;
  r.start = Cell{1, 1};
  r.goals = {Cell{3, 1}};
  r.width = 4;
  r.obstacles = {Cell{4, 4}};
  EXPECT_EQ(BuildError(r).message(),
            "automaton.grid.map gives the room's size and obstacles; do not "
            "set automaton.grid.width, automaton.grid.obstacles too");
  r.width.reset();
  r.obstacles.clear();
  r.start.reset();
  EXPECT_EQ(BuildError(r).message(),
            "automaton.grid.start is required with automaton.grid.map");
}

TEST(GridRequestTest, AMapsCellsAreBoundedByTheCapBeforeItsRows) {
  GridRequest r;
  r.map = "type octile\nheight 1000\nwidth 1000\nmap\n";
  r.start = Cell{1, 1};
  r.goals = {Cell{2, 1}};
  Recorder recorder;
  const absl::Status s =
      BuildGrid(r, /*max_automaton_size=*/5000, [&](int64_t bytes) {
        return recorder(bytes);
      }).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("automaton.grid.map"));
  EXPECT_THAT(s.message(),
              HasSubstr("this server's --max_automaton_size = 5000 over 5 "
                        "actions"));
  EXPECT_TRUE(recorder.calls.empty());
}

TEST(GridRequestTest, TheDefaultHorizonIsAShortestPathsMovesLessOne) {
  GridRequest r = Room(6, 4);
  r.actions = GridActions::kEight;
  Recorder recorder;
  absl::StatusOr<BuiltGrid> built = Build(r, recorder);
  ASSERT_TRUE(built.ok()) << built.status();
  // Diagonally to (4,4), then right twice.
  EXPECT_EQ(built->shortest_moves, 5);
  EXPECT_EQ(built->spec.horizon, 4);
  EXPECT_EQ(built->automaton->steps(), 5);
}

TEST(GridRequestTest, AStartOnAGoalHasNoDefaultHorizon) {
  GridRequest r = Room(4, 4);
  r.goals = {Cell{1, 1}};
  EXPECT_EQ(BuildError(r).message(),
            "automaton.grid.start (1,1) is a goal, so a shortest path has no "
            "moves and there is no default horizon; set "
            "automaton.grid.horizon");
  r.horizon = 3;
  Recorder recorder;
  EXPECT_TRUE(Build(r, recorder).ok());
}

TEST(GridRequestTest, AnUnreachableGoalWithoutHorizonNamesTheGrid) {
  GridRequest r = Room(3, 3);
  r.obstacles = {Cell{2, 1}, Cell{2, 2}, Cell{2, 3}};
  const absl::Status s = BuildError(r);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("automaton.grid: "));
}

TEST(GridRequestTest, TheBuildsMessagesNameTheGridsFields) {
  GridRequest r = Room(5, 5);
  r.obstacles = {Cell{1, 1}};
  EXPECT_THAT(BuildError(r).message(), HasSubstr("automaton.grid.start"));
  r = Room(5, 5);
  r.goals = {Cell{6, 2}};
  r.horizon = 4;  // the same message whether the room is searched or not
  EXPECT_THAT(BuildError(r).message(),
              HasSubstr("automaton.grid.goals[0] must lie in the 5x5 room "
                        "(1-based), got (6,2)"));
  r.horizon = -3;
  r.goals = {Cell{5, 5}};
  EXPECT_THAT(BuildError(r).message(),
              HasSubstr("automaton.grid.horizon must be >= 0, got -3"));
}

TEST(GridRequestTest, TheStoredSizeIsCappedOneLayerWhateverTheHorizon) {
  GridRequest r = Room(100, 100);
  r.horizon = 1000000;
  Recorder recorder;
  // 10^4 cells * 5 actions * one layer.
  EXPECT_TRUE(BuildGrid(r, 50000, [&](int64_t b) { return recorder(b); }).ok());
  const absl::Status s =
      BuildGrid(r, 49999, [&](int64_t b) { return recorder(b); }).status();
  EXPECT_EQ(s.message(),
            "automaton.grid has |S| * |A| * layers = 10000 * 5 * 1 = 50000; "
            "this server's limit (--max_automaton_size) is 49999");
}

TEST(GridRequestTest, TheBuildIsReservedOnceBeforeAnythingGrows) {
  GridRequest r = Room(10, 8);
  r.actions = GridActions::kFour;
  absl::StatusOr<SizedGrid> sized = SizeGrid(r, kCap);
  ASSERT_TRUE(sized.ok()) << sized.status();
  EXPECT_TRUE(sized->default_horizon);
  // Tables (12 bytes per state-action), a byte per cell for the obstacles
  // and the shortest-path search's bytes per cell.
  EXPECT_EQ(sized->build_bytes, 80 * (4 * 12 + 1 + kGridPathBytesPerCell));
  Recorder recorder;
  ASSERT_TRUE(Build(r, recorder).ok());
  EXPECT_EQ(recorder.calls, std::vector<int64_t>{sized->build_bytes});

  r.horizon = 9;  // no search to reserve
  absl::StatusOr<SizedGrid> fixed = SizeGrid(r, kCap);
  ASSERT_TRUE(fixed.ok());
  EXPECT_FALSE(fixed->default_horizon);
  EXPECT_EQ(fixed->build_bytes, 80 * (4 * 12 + 1));
}

TEST(GridRequestTest, ARefusedReservationIsReturnedAndNothingIsSearched) {
  // Unreachable goal: a search would fail with its own message.
  GridRequest r = Room(3, 3);
  r.obstacles = {Cell{2, 1}, Cell{2, 2}, Cell{2, 3}};
  Recorder recorder;
  recorder.answer = absl::ResourceExhaustedError("memory in use");
  const absl::Status s = Build(r, recorder).status();
  EXPECT_EQ(s, absl::ResourceExhaustedError("memory in use"));
  EXPECT_EQ(recorder.calls.size(), 1u);
}

}  // namespace
}  // namespace kplan

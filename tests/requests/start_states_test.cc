// Start states by state index or by cell, and their messages.
#include "core/requests/start_states.h"

#include <optional>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

struct Room {
  GridSpec spec;
  Automaton automaton;
};

// 4 x 4, an obstacle at (2,2), start (1,1).
Room FourByFour() {
  GridSpec spec = Eval1(4, GridActions::kFour);
  spec.obstacles = {Cell{2, 2}};
  absl::StatusOr<Automaton> m = MakeGridWorld(spec);
  if (!m.ok()) std::abort();
  return Room{spec, *std::move(m)};
}

Automaton Chain() {
  AutomatonSpec spec;
  spec.num_states = 3;
  spec.action_names = {"stay", "next"};
  spec.horizon = 2;
  spec.start_state = 1;
  spec.next = {{0, 1, 1, 2, 2, 0}};
  spec.reward = {{0, 1, 0, 1, 0, 1}};
  absl::StatusOr<Automaton> m = Automaton::Create(std::move(spec));
  if (!m.ok()) std::abort();
  return *std::move(m);
}

absl::StatusOr<StateId> Start(const Automaton& m, const GridSpec* grid,
                              std::optional<int64_t> state,
                              std::optional<Cell> cell) {
  return ResolveStart(m, grid, state, cell, "start_state", "start_cell");
}

TEST(ResolveStartTest, NeitherGivesTheAutomatonsStart) {
  const Automaton chain = Chain();
  absl::StatusOr<StateId> s = Start(chain, nullptr, std::nullopt, std::nullopt);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(*s, 1u);
}

TEST(ResolveStartTest, AStateIsCheckedAgainstTheAutomaton) {
  const Automaton chain = Chain();
  absl::StatusOr<StateId> s = Start(chain, nullptr, 2, std::nullopt);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(*s, 2u);
  EXPECT_EQ(Start(chain, nullptr, 3, std::nullopt).status().message(),
            "start_state must be in 0..2, got 3");
}

TEST(ResolveStartTest, ACellIsItsGridState) {
  const Room room = FourByFour();
  absl::StatusOr<StateId> s =
      Start(room.automaton, &room.spec, std::nullopt, Cell{3, 2});
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(*s, GridState(room.spec, Cell{3, 2}));
  EXPECT_EQ(*s, 6u);
}

TEST(ResolveStartTest, TheMessagesNameTheFieldAndValue) {
  const Room room = FourByFour();
  EXPECT_EQ(Start(room.automaton, &room.spec, 0, Cell{1, 1}).status().message(),
            "give start_state or start_cell, not both (got 0 and (1,1))");
  EXPECT_EQ(Start(room.automaton, &room.spec, std::nullopt, Cell{5, 1})
                .status()
                .message(),
            "start_cell must lie in the 4x4 room (1-based), got (5,1)");
  EXPECT_EQ(Start(room.automaton, &room.spec, std::nullopt, Cell{2, 2})
                .status()
                .message(),
            "start_cell = (2,2) is an obstacle");
  const Automaton chain = Chain();
  EXPECT_EQ(Start(chain, nullptr, std::nullopt, Cell{1, 1}).status().message(),
            "start_cell = (1,1) needs a grid world (automaton.grid); an "
            "inline automaton takes start_state");
  EXPECT_EQ(Start(room.automaton, &room.spec, 99, std::nullopt).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(ResolveStartsTest, StatesOrCellsInRequestOrder) {
  const Room room = FourByFour();
  const int32_t states[] = {5, 0, 15};
  absl::StatusOr<std::vector<int32_t>> by_state =
      ResolveStarts(room.automaton, &room.spec, states, {});
  ASSERT_TRUE(by_state.ok());
  EXPECT_EQ(*by_state, (std::vector<int32_t>{5, 0, 15}));
  const Cell cells[] = {Cell{4, 4}, Cell{1, 2}};
  absl::StatusOr<std::vector<int32_t>> by_cell =
      ResolveStarts(room.automaton, &room.spec, {}, cells);
  ASSERT_TRUE(by_cell.ok());
  EXPECT_EQ(*by_cell, (std::vector<int32_t>{15, 4}));
  absl::StatusOr<std::vector<int32_t>> neither =
      ResolveStarts(room.automaton, &room.spec, {}, {});
  ASSERT_TRUE(neither.ok());
  EXPECT_EQ(*neither, std::vector<int32_t>{0});
}

TEST(ResolveStartsTest, TheMessagesNameTheEntry) {
  const Room room = FourByFour();
  const int32_t states[] = {0, 16};
  const Cell cells[] = {Cell{1, 1}, Cell{1, 2}, Cell{2, 2}};
  EXPECT_EQ(ResolveStarts(room.automaton, &room.spec, states, cells)
                .status()
                .message(),
            "give start_states or start_cells, not both (got 2 and 3)");
  EXPECT_EQ(
      ResolveStarts(room.automaton, &room.spec, states, {}).status().message(),
      "start_states[1] must be in 0..15, got 16");
  EXPECT_EQ(
      ResolveStarts(room.automaton, &room.spec, {}, cells).status().message(),
      "start_cells[2] = (2,2) is an obstacle");
  const Automaton chain = Chain();
  EXPECT_THAT(ResolveStarts(chain, nullptr, {}, cells).status().message(),
              HasSubstr("start_cells[0] = (1,1) needs a grid world"));
}

}  // namespace
}  // namespace kplan

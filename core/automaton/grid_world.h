// Grid worlds: the paper's test environment (Section V-A) as an Automaton.
//
// A width x height room of cells (x, y), 1 <= x <= width, 1 <= y <= height
// (1-based, as in the paper), numbered state = (y - 1) * width + (x - 1).
// "right" is x + 1 and "down" is y + 1. A move that would leave the room or
// enter an obstacle keeps the robot in place. The reward is 1 for every
// (s, a) whose successor f(s, a) is a goal (staying on a goal included) and 0
// elsewhere; the tables are stationary.
//
// Action sets, in symbol order:
//   kFour:  right, down, left, up
//   kFive:  right, down, left, up, stay
//   kEight: right, down, left, up, down-right, down-left, up-left, up-right
//   kNine:  right, down, left, up, stay, down-right, down-left, up-left,
//           up-right
//
// Plain functions and values; thread-compatible.
#ifndef KPLAN_CORE_AUTOMATON_GRID_WORLD_H_
#define KPLAN_CORE_AUTOMATON_GRID_WORLD_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/automaton/automaton.h"

namespace kplan {

enum class GridActions { kFour, kFive, kEight, kNine };

// Accepts "4", "5", "8", "9".
absl::StatusOr<GridActions> ParseGridActions(absl::string_view name);
int GridActionCount(GridActions actions);

struct Cell {
  int x = 1;
  int y = 1;
  friend bool operator==(const Cell&, const Cell&) = default;
};

struct GridSpec {
  int width = 10;
  int height = 10;
  GridActions actions = GridActions::kFive;
  Cell start{1, 1};
  std::vector<Cell> goals{{10, 10}};
  std::vector<Cell> obstacles;
  int horizon = 17;
};

// The paper's Evaluation 1 room: n x n, start (1,1), goal (n,n),
// T = 2(n-1) - 1, so that an optimal run reaches the goal exactly at its last
// step. REQUIRES: n >= 2.
GridSpec Eval1(int n, GridActions actions = GridActions::kFive);
// Evaluation 2: n = 60, T = 119, goal in the corner (60,60) or in the middle
// (30,30); start (1,1) (SCAP computes V_0 for every state anyway).
GridSpec Eval2Corner(GridActions actions = GridActions::kFive);
GridSpec Eval2Center(GridActions actions = GridActions::kFive);

// INVALID_ARGUMENT naming the field and value: width/height < 1, a cell out
// of the room, start or a goal on an obstacle, no goal, and everything
// Automaton::Create() checks.
absl::StatusOr<Automaton> MakeGridWorld(const GridSpec& spec);

// State of a cell and back. REQUIRES: the cell is in the room / state < w*h.
inline StateId GridState(const GridSpec& spec, Cell c) {
  return static_cast<StateId>((c.y - 1) * spec.width + (c.x - 1));
}
inline Cell GridCell(const GridSpec& spec, StateId s) {
  return Cell{static_cast<int>(s % spec.width) + 1,
              static_cast<int>(s / spec.width) + 1};
}

}  // namespace kplan

#endif  // KPLAN_CORE_AUTOMATON_GRID_WORLD_H_

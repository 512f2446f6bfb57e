// Grid worlds: the paper's test environment (Section V-A) as an Automaton.
//
// A width x height room of cells (x, y), 1 <= x <= width, 1 <= y <= height
// (1-based, as in the paper), numbered state = (y - 1) * width + (x - 1).
// "right" is x + 1 and "down" is y + 1. A move that would leave the room or
// enter an obstacle keeps the robot in place, and so does a diagonal move
// (dx, dy) unless both cells it passes, (x + dx, y) and (x, y + dy), are in
// the room and free: no cutting corners, the MovingAI benchmarks' rule
// (core/maps/movingai.h), so a diagonal never squeezes between two
// obstacles or brushes an obstacle's corner. A room without obstacles has
// no corner to cut, so the paper's rooms are unaffected. GridMoveTarget() is
// the rule; core/maps/grid_paths.h's searches use it too. The reward is 1
// for every (s, a) whose successor f(s, a) is a goal (staying on a goal
// included) and 0 elsewhere. The tables are stationary (one layer), so the
// size cap is |S| * |A| <= Automaton::kMaxSize whatever the horizon.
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
// Automaton::Create() checks; the horizon and the size |S| * |A| are checked
// before any table is filled.
absl::StatusOr<Automaton> MakeGridWorld(const GridSpec& spec);

// One action of a grid world: its name and the step it tries.
struct GridMove {
  const char* name;
  int dx;
  int dy;
};

// The moves of an action set, in symbol order (see the table above).
std::vector<GridMove> GridMoves(GridActions actions);

// Checks everything MakeGridWorld() checks except the horizon (same errors,
// in the same order) and returns the obstacles as one flag per state
// (GridState() order), the bitmap GridMoveTarget() takes.
absl::StatusOr<std::vector<bool>> GridBlockedCells(const GridSpec& spec);

// The cell a move from c leads to: c + (dx, dy) if that cell is in the room
// and not blocked and, for a diagonal, (x + dx, y) and (x, y + dy) are too;
// otherwise c (stay, a wall, an obstacle or a cut corner). The one place the
// move rule lives: MakeGridWorld() and core/maps/grid_paths.h call it.
// REQUIRES: c in the room, blocked.size() == width * height,
// |dx| <= 1, |dy| <= 1.
Cell GridMoveTarget(const GridSpec& spec, const std::vector<bool>& blocked,
                    Cell c, GridMove move);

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

// Shortest paths on grid worlds by breadth-first search, with the moves of
// MakeGridWorld (core/automaton/grid_world.h): a move into a wall, off the
// room or cutting a corner does not count as a move; "stay" is never used.
// A path's length is its number of moves (a diagonal counts as one).
//
// These give a map request its default horizon (T = d - 1 for d moves, so
// that the optimal runs are exactly the shortest paths) and the path an
// ordinary planner returns, to compare COPS's simplest paths with.
// Memory: at most five bytes per cell: one byte (the move that first reached
// it), an int32 per discovered cell (the FIFO queue), and two bits (obstacles
// and goals). Plain functions; thread-compatible.
#ifndef KPLAN_CORE_MAPS_GRID_PATHS_H_
#define KPLAN_CORE_MAPS_GRID_PATHS_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/automaton/grid_world.h"

namespace kplan {

// Bytes of memory a search of a room takes at most per cell (above).
inline constexpr int64_t kGridPathBytesPerCell = 5;

// d: the fewest moves from spec.start to any of spec.goals (0 if the start
// is a goal); spec.horizon is ignored. INVALID_ARGUMENT for a spec
// MakeGridWorld would refuse, or when no goal can be reached (naming start
// and goal).
absl::StatusOr<int> ShortestPathMoves(const GridSpec& spec);

// The path of a plain breadth-first search from spec.start: cells are
// expanded first in, first out, each trying the moves in action order
// (right, down, left, up, then the diagonals for 8 and 9), and a cell keeps
// the first parent that reaches it. Returns the d actions (indices into
// the spec's action set) from the start to the first goal reached.
// Errors as ShortestPathMoves.
absl::StatusOr<std::vector<int>> BfsPathActions(const GridSpec& spec);

// Turns of an action sequence: positions t >= 1 with a_t != a_{t-1}.
int CountTurns(const std::vector<int>& actions);

}  // namespace kplan

#endif  // KPLAN_CORE_MAPS_GRID_PATHS_H_

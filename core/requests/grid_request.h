// GridRequest: what a request asks of a grid world (kplan.v1.GridWorld as
// plain C++): a preset of the paper's evaluation and the fields that
// override it, or a MovingAI map; BuildGrid turns it into the grid as built.
//
// The rules: a preset fills what the request leaves unset; without one,
// every field comes from the request (the room's size is required, there is
// no default room); a map gives the size and obstacles and needs a start;
// goal_position places the goal in the room as sized; without a horizon and
// a preset the horizon is T = d - 1 for the fewest moves d from start to a
// goal. Every error is INVALID_ARGUMENT naming the field under
// "automaton.grid" and its value. What is stored is checked against the size
// cap, and the build's bytes are reserved, before anything that grows with
// the room is built (the map's rows are bounded by the cap before they are
// read).
//
// Plain values and functions; thread-compatible.
#ifndef KPLAN_CORE_REQUESTS_GRID_REQUEST_H_
#define KPLAN_CORE_REQUESTS_GRID_REQUEST_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/automaton/automaton.h"
#include "core/automaton/grid_world.h"
#include "core/requests/build_cost.h"

namespace kplan {

enum class GridPreset { kNone, kEval1, kEval2Corner, kEval2Center };

// Where the single goal goes, relative to the room as sized.
enum class GridGoalPosition {
  kAsGiven,  // the goals as given (or the preset's)
  kCorner,   // (width, height)
  kCenter,   // ((width + 1) / 2, (height + 1) / 2)
};

struct GridRequest {
  GridPreset preset = GridPreset::kNone;
  std::optional<int> size;  // sets width and height; EVAL1's n
  std::optional<int> width;
  std::optional<int> height;
  GridActions actions = GridActions::kFive;
  std::optional<Cell> start;  // default (1,1)
  std::vector<Cell> goals;
  GridGoalPosition goal_position = GridGoalPosition::kAsGiven;
  std::vector<Cell> obstacles;
  std::optional<int> horizon;
  // The text of a MovingAI .map file; empty: no map. Not owned: it must
  // outlive SizeGrid.
  absl::string_view map;
};

// A request checked and sized, nothing that grows with the room built yet.
struct SizedGrid {
  // The room; its horizon is final unless default_horizon.
  GridSpec spec;
  // Without a horizon and a preset: BuildGrid sets T = d - 1.
  bool default_horizon = false;
  // What BuildGrid takes at most: the room's tables (12 bytes per
  // state-action), one byte per cell for its obstacles and, for a default
  // horizon, the shortest-path search's kGridPathBytesPerCell.
  int64_t build_bytes = 0;
};

// The rules above up to the size cap: `max_automaton_size` bounds |S| * |A|
// (a grid stores one layer), and a map's cells before its rows are read.
absl::StatusOr<SizedGrid> SizeGrid(const GridRequest& request,
                                   int64_t max_automaton_size);

struct BuiltGrid {
  GridSpec spec;  // as built: every field explicit
  std::shared_ptr<const Automaton> automaton;
  // d, the fewest moves from start to a goal, when the default horizon was
  // computed from it; -1 otherwise.
  int shortest_moves = -1;
};

// Calls `reserve(sized.build_bytes)` once, then sets the default horizon
// (checking the room first, with MakeGridWorld's messages) and builds the
// grid world.
absl::StatusOr<BuiltGrid> BuildGrid(SizedGrid sized, BuildReservation reserve);

// SizeGrid, then BuildGrid.
absl::StatusOr<BuiltGrid> BuildGrid(const GridRequest& request,
                                    int64_t max_automaton_size,
                                    BuildReservation reserve);

}  // namespace kplan

#endif  // KPLAN_CORE_REQUESTS_GRID_REQUEST_H_

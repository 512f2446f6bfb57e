#include "core/requests/grid_request.h"

#include <algorithm>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/maps/grid_paths.h"
#include "core/maps/movingai.h"

namespace kplan {
namespace {

absl::Status Prefixed(const absl::Status& s, absl::string_view prefix) {
  return absl::Status(s.code(), absl::StrCat(prefix, s.message()));
}

// The API's names of the positions, for messages.
const char* GoalPositionName(GridGoalPosition position) {
  switch (position) {
    case GridGoalPosition::kAsGiven:
      break;
    case GridGoalPosition::kCorner:
      return "GRID_GOAL_POSITION_CORNER";
    case GridGoalPosition::kCenter:
      return "GRID_GOAL_POSITION_CENTER";
  }
  return "GRID_GOAL_POSITION_UNSPECIFIED";
}

// A map gives the room's size and its obstacles; nothing else may.
absl::Status CheckMapFields(const GridRequest& request) {
  std::vector<std::string> also;
  if (request.preset != GridPreset::kNone) also.push_back("preset");
  if (request.size.has_value()) also.push_back("size");
  if (request.width.has_value()) also.push_back("width");
  if (request.height.has_value()) also.push_back("height");
  if (!request.obstacles.empty()) also.push_back("obstacles");
  if (also.empty()) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrFormat(
      "automaton.grid.map gives the room's size and obstacles; do not set "
      "automaton.grid.%s too",
      absl::StrJoin(also, ", automaton.grid.")));
}

// Without a preset or a map the request sizes the room: no default room.
absl::Status CheckRoomSized(const GridRequest& request) {
  if (request.preset != GridPreset::kNone || !request.map.empty() ||
      request.size.has_value()) {
    return absl::OkStatus();
  }
  if (request.width.has_value() && request.height.has_value()) {
    return absl::OkStatus();
  }
  if (!request.width.has_value() && !request.height.has_value()) {
    return absl::InvalidArgumentError(
        "automaton.grid.width and automaton.grid.height (or size, map or "
        "preset) are required without a preset, got none");
  }
  const bool has_width = request.width.has_value();
  return absl::InvalidArgumentError(absl::StrFormat(
      "automaton.grid.%s (or size, map or preset) is required without a "
      "preset, got only automaton.grid.%s = %d",
      has_width ? "height" : "width", has_width ? "width" : "height",
      has_width ? *request.width : *request.height));
}

// The preset's room, or the default GridSpec to be overridden field by
// field.
absl::StatusOr<GridSpec> PresetRoom(const GridRequest& request) {
  switch (request.preset) {
    case GridPreset::kNone:
      break;
    case GridPreset::kEval1:
      if (!request.size.has_value() || *request.size < 2) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "automaton.grid.size must be >= 2 for preset EVAL1, got %s",
            request.size.has_value() ? absl::StrCat(*request.size) : "none"));
      }
      return Eval1(*request.size, request.actions);
    case GridPreset::kEval2Corner:
      return Eval2Corner(request.actions);
    case GridPreset::kEval2Center:
      return Eval2Center(request.actions);
  }
  return GridSpec{};
}

// T = d - 1 for the fewest moves d from the start to a goal.
absl::Status SetShortestHorizon(GridSpec& spec, int* shortest_moves) {
  absl::StatusOr<int> d = ShortestPathMoves(spec);
  if (!d.ok()) return Prefixed(d.status(), "automaton.grid: ");
  if (*d == 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "automaton.grid.start (%d,%d) is a goal, so a shortest path has no "
        "moves and there is no default horizon; set automaton.grid.horizon",
        spec.start.x, spec.start.y));
  }
  spec.horizon = *d - 1;
  *shortest_moves = *d;
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<SizedGrid> SizeGrid(const GridRequest& request,
                                   int64_t max_automaton_size) {
  if (!request.map.empty()) {
    if (absl::Status s = CheckMapFields(request); !s.ok()) return s;
    if (!request.start.has_value()) {
      return absl::InvalidArgumentError(
          "automaton.grid.start is required with automaton.grid.map");
    }
  }
  absl::StatusOr<GridSpec> room = PresetRoom(request);
  if (!room.ok()) return room.status();
  SizedGrid out;
  GridSpec& spec = out.spec;
  spec = *std::move(room);
  spec.actions = request.actions;
  const int moves = GridActionCount(request.actions);
  if (!request.map.empty()) {
    // The stored-size cap bounds the cells before a row is read.
    absl::StatusOr<GridMap> map = ParseMovingAiMap(
        request.map, max_automaton_size / moves,
        absl::StrFormat("this server's --max_automaton_size = %d over %d "
                        "actions",
                        max_automaton_size, moves));
    if (!map.ok()) return Prefixed(map.status(), "automaton.grid.");
    spec.width = map->width;
    spec.height = map->height;
    spec.obstacles = std::move(map->obstacles);
  }
  if (absl::Status s = CheckRoomSized(request); !s.ok()) return s;
  if (request.size.has_value()) spec.width = spec.height = *request.size;
  if (request.width.has_value()) spec.width = *request.width;
  if (request.height.has_value()) spec.height = *request.height;
  if (request.start.has_value()) spec.start = *request.start;
  if (request.goal_position != GridGoalPosition::kAsGiven) {
    if (!request.goals.empty()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "automaton.grid: give goals or goal_position, not both (got %d "
          "goals and goal_position %s)",
          request.goals.size(), GoalPositionName(request.goal_position)));
    }
    // Of the room as sized above: a preset's, or the request's overrides.
    spec.goals = {request.goal_position == GridGoalPosition::kCorner
                      ? Cell{spec.width, spec.height}
                      : Cell{(spec.width + 1) / 2, (spec.height + 1) / 2}};
  } else if (!request.goals.empty()) {
    spec.goals = request.goals;
  } else if (request.preset == GridPreset::kNone) {
    spec.goals.clear();  // no silent default goal without a preset
  }
  spec.obstacles.insert(spec.obstacles.end(), request.obstacles.begin(),
                        request.obstacles.end());
  const int64_t cells = int64_t{spec.width} * spec.height;
  if (absl::Status s = CheckStoredSize(cells, moves, /*layers=*/1,
                                       max_automaton_size, "automaton.grid");
      !s.ok()) {
    return s;
  }
  if (request.horizon.has_value()) {
    spec.horizon = *request.horizon;
  } else {
    out.default_horizon = request.preset == GridPreset::kNone;
  }
  // The room's tables, its blocked cells and (for a default horizon) the
  // search for its shortest path all grow with the cells.
  out.build_bytes =
      std::max<int64_t>(cells, 0) *
      (moves * static_cast<int64_t>(sizeof(StateId) + sizeof(double)) + 1 +
       (out.default_horizon ? kGridPathBytesPerCell : 0));
  return out;
}

absl::StatusOr<BuiltGrid> BuildGrid(SizedGrid sized, BuildReservation reserve) {
  if (absl::Status s = reserve(sized.build_bytes); !s.ok()) return s;
  BuiltGrid out;
  out.spec = std::move(sized.spec);
  if (sized.default_horizon) {
    // The room must be valid before it is searched: the same checks, and
    // messages, as building it.
    if (absl::Status s = GridBlockedCells(out.spec).status(); !s.ok()) {
      return Prefixed(s, "automaton.grid.");
    }
    if (absl::Status s = SetShortestHorizon(out.spec, &out.shortest_moves);
        !s.ok()) {
      return s;
    }
  }
  absl::StatusOr<Automaton> automaton = MakeGridWorld(out.spec);
  if (!automaton.ok()) return Prefixed(automaton.status(), "automaton.grid.");
  out.automaton = std::make_shared<const Automaton>(*std::move(automaton));
  return out;
}

absl::StatusOr<BuiltGrid> BuildGrid(const GridRequest& request,
                                    int64_t max_automaton_size,
                                    BuildReservation reserve) {
  absl::StatusOr<SizedGrid> sized = SizeGrid(request, max_automaton_size);
  if (!sized.ok()) return sized.status();
  return BuildGrid(*std::move(sized), reserve);
}

}  // namespace kplan

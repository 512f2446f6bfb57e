#include "server/automaton_mapping.h"

#include <algorithm>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/maps/grid_paths.h"
#include "core/maps/movingai.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "server/enum_check.h"
#include "server/request_sizes.h"

namespace kplan::server {
namespace {

absl::Status Prefixed(const absl::Status& s, absl::string_view prefix) {
  return absl::Status(s.code(), absl::StrCat(prefix, s.message()));
}

// The cap counts what is stored: |S| * |A| entries per layer, one layer for
// a stationary automaton (every grid world), T + 1 otherwise. (What the
// horizon costs beyond that, the DP's |S| * (T + 2) values, is charged to
// the request's memory budget.)
absl::Status CheckSize(int64_t states, int64_t actions, int64_t layers,
                       const ServerLimits& limits, absl::string_view where) {
  if (states <= 0 || actions <= 0 || layers <= 0) return absl::OkStatus();
  // The product of three request fields can overflow int64: multiply with a
  // check (an overflow is above any cap).
  int64_t size = 0;
  const bool overflow = __builtin_mul_overflow(states, actions, &size) ||
                        __builtin_mul_overflow(size, layers, &size);
  if (overflow || size > limits.max_automaton_size) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s has |S| * |A| * layers = %d * %d * %d = %s; this server's limit "
        "(--max_automaton_size) is %d",
        where, states, actions, layers,
        overflow ? std::string("more than 2^63") : absl::StrCat(size),
        limits.max_automaton_size));
  }
  return absl::OkStatus();
}

// REQUIRES: CheckEnum(set) is OK.
GridActions ToCore(v1::GridActionSet set) {
  switch (set) {
    case v1::GRID_ACTION_SET_FOUR:
      return GridActions::kFour;
    case v1::GRID_ACTION_SET_EIGHT:
      return GridActions::kEight;
    case v1::GRID_ACTION_SET_NINE:
      return GridActions::kNine;
    case v1::GRID_ACTION_SET_UNSPECIFIED:
    case v1::GRID_ACTION_SET_FIVE:
    default:  // the generated sentinels
      return GridActions::kFive;
  }
}

Cell ToCore(const v1::Cell& c) { return Cell{c.x(), c.y()}; }

absl::StatusOr<ResolvedAutomaton> ResolveInline(
    const v1::InlineAutomaton& proto, const ServerLimits& limits,
    BuildReservation reserve) {
  if (absl::Status s = CheckSize(proto.num_states(), proto.action_names_size(),
                                 proto.next_size(), limits, "automaton.inline");
      !s.ok()) {
    return s;
  }
  // The message holds the tables already; the spec and the automaton copy
  // them once each.
  if (absl::Status s =
          reserve(2 * AutomatonTableBytes(std::max(proto.num_states(), 0),
                                          proto.action_names_size(),
                                          proto.next_size()));
      !s.ok()) {
    return s;
  }
  AutomatonSpec spec;
  spec.num_states = proto.num_states();
  spec.action_names.assign(proto.action_names().begin(),
                           proto.action_names().end());
  spec.horizon = proto.horizon();
  spec.start_state = proto.start_state();
  for (const v1::NextLayer& layer : proto.next()) {
    spec.next.emplace_back(layer.states().begin(), layer.states().end());
  }
  for (const v1::RewardLayer& layer : proto.reward()) {
    spec.reward.emplace_back(layer.values().begin(), layer.values().end());
  }
  absl::StatusOr<Automaton> automaton = Automaton::Create(std::move(spec));
  if (!automaton.ok()) return Prefixed(automaton.status(), "automaton.inline.");
  ResolvedAutomaton out;
  out.automaton = std::make_shared<const Automaton>(*std::move(automaton));
  return out;
}

}  // namespace

v1::Cell ToProto(Cell cell) {
  v1::Cell out;
  out.set_x(cell.x);
  out.set_y(cell.y);
  return out;
}

v1::GridWorld ToProto(const GridSpec& spec) {
  v1::GridWorld out;
  out.set_width(spec.width);
  out.set_height(spec.height);
  switch (spec.actions) {
    case GridActions::kFour:
      out.set_actions(v1::GRID_ACTION_SET_FOUR);
      break;
    case GridActions::kFive:
      out.set_actions(v1::GRID_ACTION_SET_FIVE);
      break;
    case GridActions::kEight:
      out.set_actions(v1::GRID_ACTION_SET_EIGHT);
      break;
    case GridActions::kNine:
      out.set_actions(v1::GRID_ACTION_SET_NINE);
      break;
  }
  *out.mutable_start() = ToProto(spec.start);
  for (Cell c : spec.goals) *out.add_goals() = ToProto(c);
  for (Cell c : spec.obstacles) *out.add_obstacles() = ToProto(c);
  out.set_horizon(spec.horizon);
  return out;
}

v1::GridWorld GridAsBuilt(const ResolvedAutomaton& automaton) {
  if (automaton.map == nullptr) return ToProto(*automaton.grid);
  // A map's blocked cells travel as the map: never as a message per cell.
  GridSpec room = *automaton.grid;
  room.obstacles.clear();
  v1::GridWorld out = ToProto(room);
  out.set_map(*automaton.map);
  return out;
}

namespace {

// A map gives the room's size and its obstacles; nothing else may.
absl::Status CheckMapFields(const v1::GridWorld& proto) {
  std::vector<std::string> also;
  if (proto.preset() != v1::GRID_PRESET_UNSPECIFIED) also.push_back("preset");
  if (proto.has_size()) also.push_back("size");
  if (proto.has_width()) also.push_back("width");
  if (proto.has_height()) also.push_back("height");
  if (proto.obstacles_size() > 0) also.push_back("obstacles");
  if (also.empty()) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrFormat(
      "automaton.grid.map gives the room's size and obstacles; do not set "
      "automaton.grid.%s too",
      absl::StrJoin(also, ", automaton.grid.")));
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
  if (shortest_moves != nullptr) *shortest_moves = *d;
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<GridSpec> ToGridSpec(const v1::GridWorld& proto,
                                    const ServerLimits& limits,
                                    int* shortest_moves,
                                    BuildReservation reserve) {
  if (absl::Status s = CheckEnum(proto.preset(), "automaton.grid.preset");
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckEnum(proto.actions(), "automaton.grid.actions");
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          CheckEnum(proto.goal_position(), "automaton.grid.goal_position");
      !s.ok()) {
    return s;
  }
  const GridActions actions = ToCore(proto.actions());
  if (!proto.map().empty()) {
    if (absl::Status s = CheckMapFields(proto); !s.ok()) return s;
    if (!proto.has_start()) {
      return absl::InvalidArgumentError(
          "automaton.grid.start is required with automaton.grid.map");
    }
  }
  GridSpec spec;
  switch (proto.preset()) {
    case v1::GRID_PRESET_UNSPECIFIED:
      break;
    case v1::GRID_PRESET_EVAL1:
      if (!proto.has_size() || proto.size() < 2) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "automaton.grid.size must be >= 2 for preset EVAL1, got %s",
            proto.has_size() ? absl::StrCat(proto.size()) : "none"));
      }
      spec = Eval1(proto.size(), actions);
      break;
    case v1::GRID_PRESET_EVAL2_CORNER:
      spec = Eval2Corner(actions);
      break;
    case v1::GRID_PRESET_EVAL2_CENTER:
      spec = Eval2Center(actions);
      break;
    default:  // the generated sentinels; CheckEnum refused them
      break;
  }
  spec.actions = actions;
  if (!proto.map().empty()) {
    // The stored-size cap bounds the cells before a row is read.
    const int moves = GridActionCount(actions);
    absl::StatusOr<GridMap> map = ParseMovingAiMap(
        proto.map(), limits.max_automaton_size / moves,
        absl::StrFormat("this server's --max_automaton_size = %d over %d "
                        "actions",
                        limits.max_automaton_size, moves));
    if (!map.ok()) return Prefixed(map.status(), "automaton.grid.");
    spec.width = map->width;
    spec.height = map->height;
    spec.obstacles = std::move(map->obstacles);
  }
  if (proto.has_size()) spec.width = spec.height = proto.size();
  if (proto.has_width()) spec.width = proto.width();
  if (proto.has_height()) spec.height = proto.height();
  if (proto.has_start()) spec.start = ToCore(proto.start());
  if (proto.goal_position() != v1::GRID_GOAL_POSITION_UNSPECIFIED) {
    if (proto.goals_size() > 0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "automaton.grid: give goals or goal_position, not both (got %d "
          "goals and goal_position %s)",
          proto.goals_size(),
          v1::GridGoalPosition_Name(proto.goal_position())));
    }
    // Of the room as sized above: a preset's, or the request's overrides.
    spec.goals = {proto.goal_position() == v1::GRID_GOAL_POSITION_CORNER
                      ? Cell{spec.width, spec.height}
                      : Cell{(spec.width + 1) / 2, (spec.height + 1) / 2}};
  } else if (proto.goals_size() > 0) {
    spec.goals.clear();
    for (const v1::Cell& c : proto.goals()) spec.goals.push_back(ToCore(c));
  } else if (proto.preset() == v1::GRID_PRESET_UNSPECIFIED) {
    spec.goals.clear();  // no silent default goal without a preset
  }
  for (const v1::Cell& c : proto.obstacles()) {
    spec.obstacles.push_back(ToCore(c));
  }
  const int64_t cells = int64_t{spec.width} * spec.height;
  if (absl::Status s = CheckSize(cells, GridActionCount(spec.actions),
                                 /*layers=*/1, limits, "automaton.grid");
      !s.ok()) {
    return s;
  }
  // The room's tables, its blocked cells and (without a horizon) the
  // search for its shortest path, all grow with the cells: reserved before
  // any of them is built.
  const bool search =
      !proto.has_horizon() && proto.preset() == v1::GRID_PRESET_UNSPECIFIED;
  if (absl::Status s =
          reserve(std::max<int64_t>(cells, 0) *
                  (GridActionCount(spec.actions) *
                       static_cast<int64_t>(sizeof(StateId) + sizeof(double)) +
                   1 + (search ? kGridPathBytesPerCell : 0)));
      !s.ok()) {
    return s;
  }
  if (proto.has_horizon()) {
    spec.horizon = proto.horizon();
  } else if (proto.preset() == v1::GRID_PRESET_UNSPECIFIED) {
    // The room must be valid before it is searched: the same checks, and
    // messages, as building it.
    if (absl::Status s = GridBlockedCells(spec).status(); !s.ok()) {
      return Prefixed(s, "automaton.grid.");
    }
    if (absl::Status s = SetShortestHorizon(spec, shortest_moves); !s.ok()) {
      return s;
    }
  }
  return spec;
}

namespace {

// Cells of the room that are obstacles, index = state. REQUIRES: the grid
// was built (so it is valid).
std::vector<bool> BlockedCells(const GridSpec& grid) {
  return GridBlockedCells(grid).value_or(std::vector<bool>());
}

absl::StatusOr<int64_t> CellState(const ResolvedAutomaton& automaton,
                                  const std::vector<bool>& blocked,
                                  const v1::Cell& cell, absl::string_view field,
                                  absl::string_view state_field) {
  if (!automaton.grid.has_value()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s = (%d,%d) needs a grid world (automaton.grid); an inline "
        "automaton takes %s",
        field, cell.x(), cell.y(), state_field));
  }
  const GridSpec& grid = *automaton.grid;
  if (cell.x() < 1 || cell.x() > grid.width || cell.y() < 1 ||
      cell.y() > grid.height) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s must lie in the %dx%d room (1-based), got (%d,%d)",
                        field, grid.width, grid.height, cell.x(), cell.y()));
  }
  const StateId state = GridState(grid, ToCore(cell));
  if (blocked[state]) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s = (%d,%d) is an obstacle", field, cell.x(), cell.y()));
  }
  return state;
}

}  // namespace

absl::StatusOr<int64_t> ResolveStart(const ResolvedAutomaton& automaton,
                                     std::optional<int32_t> state,
                                     const v1::Cell* cell,
                                     absl::string_view state_field,
                                     absl::string_view cell_field) {
  if (state.has_value() && cell != nullptr) {
    return absl::InvalidArgumentError(
        absl::StrFormat("give %s or %s, not both (got %d and (%d,%d))",
                        state_field, cell_field, *state, cell->x(), cell->y()));
  }
  if (cell != nullptr) {
    const std::vector<bool> blocked = automaton.grid.has_value()
                                          ? BlockedCells(*automaton.grid)
                                          : std::vector<bool>();
    return CellState(automaton, blocked, *cell, cell_field, state_field);
  }
  const Automaton& m = *automaton.automaton;
  if (!state.has_value()) return m.start_state();
  if (absl::Status s = m.CheckStart(*state, std::string(state_field).c_str());
      !s.ok()) {
    return s;
  }
  return *state;
}

absl::StatusOr<std::vector<int32_t>> ResolveStarts(
    const ResolvedAutomaton& automaton,
    const google::protobuf::RepeatedField<int32_t>& states,
    const google::protobuf::RepeatedPtrField<v1::Cell>& cells) {
  if (!states.empty() && !cells.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "give start_states or start_cells, not both (got %d and %d)",
        states.size(), cells.size()));
  }
  const Automaton& m = *automaton.automaton;
  std::vector<int32_t> out;
  out.reserve(states.size() + cells.size());
  for (int i = 0; i < states.size(); ++i) {
    if (absl::Status s = m.CheckStart(
            states[i], absl::StrFormat("start_states[%d]", i).c_str());
        !s.ok()) {
      return s;
    }
    out.push_back(states[i]);
  }
  // One obstacle map for all cells: a request may carry many.
  const std::vector<bool> blocked = automaton.grid.has_value() && !cells.empty()
                                        ? BlockedCells(*automaton.grid)
                                        : std::vector<bool>();
  for (int i = 0; i < cells.size(); ++i) {
    absl::StatusOr<int64_t> state =
        CellState(automaton, blocked, cells[i],
                  absl::StrFormat("start_cells[%d]", i), "start_states");
    if (!state.ok()) return state.status();
    out.push_back(static_cast<int32_t>(*state));
  }
  if (out.empty()) out.push_back(static_cast<int32_t>(m.start_state()));
  return out;
}

void AppendStateCells(const GridSpec& grid,
                      google::protobuf::RepeatedPtrField<v1::Cell>* out) {
  const int64_t states = int64_t{grid.width} * grid.height;
  out->Reserve(static_cast<int>(states));
  for (int64_t s = 0; s < states; ++s) {
    *out->Add() = ToProto(GridCell(grid, static_cast<StateId>(s)));
  }
}

absl::StatusOr<ResolvedAutomaton> ResolveAutomaton(const v1::Automaton& proto,
                                                   const ServerLimits& limits,
                                                   BuildReservation reserve) {
  absl::StatusOr<ResolvedAutomaton> out;
  switch (proto.kind_case()) {
    case v1::Automaton::kInline:
      out = ResolveInline(proto.inline_(), limits, reserve);
      break;
    case v1::Automaton::kGrid: {
      int shortest_moves = -1;
      absl::StatusOr<GridSpec> spec =
          ToGridSpec(proto.grid(), limits, &shortest_moves, reserve);
      if (!spec.ok()) return spec.status();
      absl::StatusOr<Automaton> automaton = MakeGridWorld(*spec);
      if (!automaton.ok()) {
        return Prefixed(automaton.status(), "automaton.grid.");
      }
      ResolvedAutomaton resolved;
      resolved.automaton =
          std::make_shared<const Automaton>(*std::move(automaton));
      resolved.grid = *std::move(spec);
      if (!proto.grid().map().empty()) {
        resolved.map = std::make_shared<const std::string>(proto.grid().map());
      }
      resolved.shortest_moves = shortest_moves;
      out = std::move(resolved);
      break;
    }
    case v1::Automaton::KIND_NOT_SET:
      return absl::InvalidArgumentError(
          "automaton must be set: give automaton.inline or automaton.grid");
  }
  if (!out.ok()) return out.status();
  std::string key;
  google::protobuf::io::StringOutputStream stream(&key);
  {
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    proto.SerializeToCodedStream(&coded);
  }
  out->content_key = std::move(key);
  return out;
}

}  // namespace kplan::server

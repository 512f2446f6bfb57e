#include "server/automaton_mapping.h"

#include <algorithm>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/requests/grid_request.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "server/enum_check.h"

namespace kplan::server {
namespace {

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

GridPreset ToCore(v1::GridPreset preset) {
  switch (preset) {
    case v1::GRID_PRESET_EVAL1:
      return GridPreset::kEval1;
    case v1::GRID_PRESET_EVAL2_CORNER:
      return GridPreset::kEval2Corner;
    case v1::GRID_PRESET_EVAL2_CENTER:
      return GridPreset::kEval2Center;
    case v1::GRID_PRESET_UNSPECIFIED:
    default:  // the generated sentinels; CheckEnum refused them
      return GridPreset::kNone;
  }
}

GridGoalPosition ToCore(v1::GridGoalPosition position) {
  switch (position) {
    case v1::GRID_GOAL_POSITION_CORNER:
      return GridGoalPosition::kCorner;
    case v1::GRID_GOAL_POSITION_CENTER:
      return GridGoalPosition::kCenter;
    case v1::GRID_GOAL_POSITION_UNSPECIFIED:
    default:  // the generated sentinels; CheckEnum refused them
      return GridGoalPosition::kAsGiven;
  }
}

absl::StatusOr<ResolvedAutomaton> ResolveInline(
    const v1::InlineAutomaton& proto, const ServerLimits& limits,
    BuildReservation reserve) {
  if (absl::Status s = CheckStoredSize(
          proto.num_states(), proto.action_names_size(), proto.next_size(),
          limits.max_automaton_size, "automaton.inline");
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
  if (!automaton.ok()) {
    return absl::Status(
        automaton.status().code(),
        absl::StrCat("automaton.inline.", automaton.status().message()));
  }
  ResolvedAutomaton out;
  out.automaton = std::make_shared<const Automaton>(*std::move(automaton));
  return out;
}

using ::kplan::server::ToCore;  // the cells' (automaton_mapping.h)

// The plain request a GridWorld message is (enum values checked). The map
// is not copied: the request points into `proto`.
absl::StatusOr<GridRequest> ToGridRequest(const v1::GridWorld& proto) {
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
  GridRequest out;
  out.preset = ToCore(proto.preset());
  if (proto.has_size()) out.size = proto.size();
  if (proto.has_width()) out.width = proto.width();
  if (proto.has_height()) out.height = proto.height();
  out.actions = ToCore(proto.actions());
  if (proto.has_start()) out.start = ToCore(proto.start());
  out.goals = ToCore(proto.goals());
  out.goal_position = ToCore(proto.goal_position());
  out.obstacles = ToCore(proto.obstacles());
  if (proto.has_horizon()) out.horizon = proto.horizon();
  out.map = proto.map();
  return out;
}

absl::StatusOr<ResolvedAutomaton> ResolveGrid(const v1::GridWorld& proto,
                                              const ServerLimits& limits,
                                              BuildReservation reserve) {
  absl::StatusOr<GridRequest> request = ToGridRequest(proto);
  if (!request.ok()) return request.status();
  absl::StatusOr<BuiltGrid> built =
      BuildGrid(*request, limits.max_automaton_size, reserve);
  if (!built.ok()) return built.status();
  ResolvedAutomaton out;
  out.automaton = std::move(built->automaton);
  out.grid = std::move(built->spec);
  if (!proto.map().empty()) {
    out.map = std::make_shared<const std::string>(proto.map());
  }
  out.shortest_moves = built->shortest_moves;
  return out;
}

}  // namespace

Cell ToCore(const v1::Cell& cell) { return Cell{cell.x(), cell.y()}; }

std::vector<Cell> ToCore(
    const google::protobuf::RepeatedPtrField<v1::Cell>& cells) {
  std::vector<Cell> out;
  out.reserve(cells.size());
  for (const v1::Cell& c : cells) out.push_back(ToCore(c));
  return out;
}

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
    case v1::Automaton::kGrid:
      out = ResolveGrid(proto.grid(), limits, reserve);
      break;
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

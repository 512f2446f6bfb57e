// Maps a kplan.v1.Automaton message to a core Automaton, and the grid as
// built back to messages.
//
// A message mapper only: the rules (presets, goal positions, the default
// horizon, the size cap, the build's reservation) are core's
// (core/requests/grid_request.h, build_cost.h); enum values are checked here
// (CheckEnum). Every error is INVALID_ARGUMENT naming the field under
// "automaton." (e.g. "automaton.grid.goals[0] must lie in the 10x10 room
// (1-based), got (11,3)").
#ifndef KPLAN_SERVER_AUTOMATON_MAPPING_H_
#define KPLAN_SERVER_AUTOMATON_MAPPING_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/automaton/automaton.h"
#include "core/automaton/grid_world.h"
#include "core/requests/build_cost.h"
#include "kplan/v1/automaton.pb.h"
#include "server/server_limits.h"

namespace kplan::server {

struct ResolvedAutomaton {
  std::shared_ptr<const Automaton> automaton;
  // Set for grid worlds, to report cells.
  std::optional<GridSpec> grid;
  // For grid worlds given as a MovingAI map: the map text as given, echoed
  // in responses instead of the obstacle list.
  std::shared_ptr<const std::string> map;
  // For grid worlds: d, the fewest moves from the grid's start to a goal,
  // when it was computed (the default horizon is d - 1); -1 otherwise.
  int shortest_moves = -1;
  // Identifies the automaton's content (deterministic serialization of the
  // request message), for caches.
  std::string content_key;

  // The room, null unless a grid world (what core's start and path
  // functions take).
  const GridSpec* room() const { return grid.has_value() ? &*grid : nullptr; }
};

// Checks the request against limits.max_automaton_size, then calls
// `reserve` (a BuildReservation, core/requests/build_cost.h: the server
// reserves the memory, see ReserveBuild in admission.h) once with what
// building takes, then builds.
absl::StatusOr<ResolvedAutomaton> ResolveAutomaton(const v1::Automaton& proto,
                                                   const ServerLimits& limits,
                                                   BuildReservation reserve);

Cell ToCore(const v1::Cell& cell);
std::vector<Cell> ToCore(
    const google::protobuf::RepeatedPtrField<v1::Cell>& cells);

// Cells of states 0..width*height-1, index = state (for drawing values).
void AppendStateCells(const GridSpec& grid,
                      google::protobuf::RepeatedPtrField<v1::Cell>* out);

v1::Cell ToProto(Cell cell);
// The grid as built: every field explicit, no preset.
v1::GridWorld ToProto(const GridSpec& spec);
// The grid as built for a response: ToProto(*automaton.grid), with the map
// as given instead of the obstacles for a map. REQUIRES: automaton.grid.
v1::GridWorld GridAsBuilt(const ResolvedAutomaton& automaton);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_AUTOMATON_MAPPING_H_

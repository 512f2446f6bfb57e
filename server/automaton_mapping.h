// Maps a kplan.v1.Automaton message to a core Automaton.
//
// Checks the request against the server's size cap before building anything,
// then lets core validate; every error is INVALID_ARGUMENT naming the field
// under "automaton." (e.g. "automaton.grid.goals[0] must lie in the 10x10
// room (1-based), got (11,3)").
#ifndef KPLAN_SERVER_AUTOMATON_MAPPING_H_
#define KPLAN_SERVER_AUTOMATON_MAPPING_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/automaton/automaton.h"
#include "core/automaton/grid_world.h"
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
};

// Called once, after the request's sizes are checked and before anything
// that grows with them is built (the tables, and for a grid world without a
// horizon the shortest-path search), with the bytes that building takes at
// most. A status other than OK is returned as is and nothing is built: the
// server reserves the memory (see ReserveBuild in admission.h).
using BuildReservation = absl::FunctionRef<absl::Status(int64_t bytes)>;

absl::StatusOr<ResolvedAutomaton> ResolveAutomaton(const v1::Automaton& proto,
                                                   const ServerLimits& limits,
                                                   BuildReservation reserve);

// The grid spec a GridWorld message describes (preset plus overrides, or a
// map), checked against the server's size cap before it is built; without
// a horizon and a preset, T = d - 1 (d is stored in *shortest_moves).
// Calls `reserve` as ResolveAutomaton does, for the spec's search and the
// grid world's tables.
absl::StatusOr<GridSpec> ToGridSpec(const v1::GridWorld& proto,
                                    const ServerLimits& limits,
                                    int* shortest_moves,
                                    BuildReservation reserve);

// The start state a request asks for: `state` (a state index, when set) or,
// for grid worlds, `cell` (when set); neither: the automaton's start. The
// server owns the numbering of cells, so callers never compute it.
// INVALID_ARGUMENT naming the field and value when both are set, when a cell
// is given for an automaton that is not a grid world, when the cell lies
// outside the room or on an obstacle, or when the state is out of range.
absl::StatusOr<int64_t> ResolveStart(const ResolvedAutomaton& automaton,
                                     std::optional<int32_t> state,
                                     const v1::Cell* cell,
                                     absl::string_view state_field,
                                     absl::string_view cell_field);

// SCAP's start states: `states`, or `cells` mapped as above (not both);
// neither: the automaton's start alone.
absl::StatusOr<std::vector<int32_t>> ResolveStarts(
    const ResolvedAutomaton& automaton,
    const google::protobuf::RepeatedField<int32_t>& states,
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

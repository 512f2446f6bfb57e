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

#include "absl/status/statusor.h"
#include "core/automaton/automaton.h"
#include "core/automaton/grid_world.h"
#include "kplan/v1/automaton.pb.h"
#include "server/server_limits.h"

namespace kplan::server {

struct ResolvedAutomaton {
  std::shared_ptr<const Automaton> automaton;
  // Set for grid worlds, to report cells.
  std::optional<GridSpec> grid;
  // Identifies the automaton's content (deterministic serialization of the
  // request message), for caches.
  std::string content_key;
};

absl::StatusOr<ResolvedAutomaton> ResolveAutomaton(const v1::Automaton& proto,
                                                   const ServerLimits& limits);

// The grid spec a GridWorld message describes (preset plus overrides).
absl::StatusOr<GridSpec> ToGridSpec(const v1::GridWorld& proto);

v1::Cell ToProto(Cell cell);
// The grid as built: every field explicit, no preset.
v1::GridWorld ToProto(const GridSpec& spec);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_AUTOMATON_MAPPING_H_

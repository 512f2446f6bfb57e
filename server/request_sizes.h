// Sizes of a request's work and answer, known before any work starts: the
// memory a request reserves at admission and the size of its largest
// response message (checked against --max_response_bytes). Estimates err
// on the large side.
#ifndef KPLAN_SERVER_REQUEST_SIZES_H_
#define KPLAN_SERVER_REQUEST_SIZES_H_

#include <cstdint>
#include <optional>

#include "absl/status/status.h"
#include "core/automaton/automaton.h"
#include "core/automaton/grid_world.h"
#include "server/automaton_mapping.h"
#include "server/server_limits.h"

namespace kplan::server {

// Upper bound of one Cell in a repeated field: tag, length, two varints.
inline constexpr int64_t kCellBytes = 2 + 2 * (1 + 5);

// Bytes the automaton's transition and reward tables hold.
int64_t AutomatonBytes(const Automaton& automaton);
// The same for |S| = states, |A| = actions and `layers` tables (1 if
// stationary, T + 1 otherwise), before the automaton is built. REQUIRES:
// the product is within --max_automaton_size (CheckSize).
int64_t AutomatonTableBytes(int64_t states, int64_t actions, int64_t layers);

// Bytes of the action names as a repeated string field.
int64_t ActionNamesBytes(const Automaton& automaton);

// Serialized size of one run (a Solution or a ScapPlan): T + 1 actions
// (indices, digits, names if asked), T + 2 states and cells for grids.
int64_t RunBytes(const Automaton& automaton, bool grid, bool names);

// Bytes of the grid message (the room as built), 0 without a grid.
int64_t GridBytes(const ResolvedAutomaton& automaton);

// INVALID_ARGUMENT if `bytes` exceeds limits.max_response_bytes: the
// response `what` would be too large ("..., reduce <remedy>").
absl::Status CheckResponseBytes(int64_t bytes, const ServerLimits& limits,
                                const char* what, const char* remedy);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_REQUEST_SIZES_H_

// Sizes of a request's answer, known before any work starts: the size of
// its largest response message, checked against --max_response_bytes.
// Estimates err on the large side; the bounds of protobuf's encoding they
// use are named in request_sizes.cc, the one place they live. (What
// building an automaton takes is core's: core/requests/build_cost.h.)
#ifndef KPLAN_SERVER_REQUEST_SIZES_H_
#define KPLAN_SERVER_REQUEST_SIZES_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "core/automaton/automaton.h"
#include "core/requests/build_cost.h"
#include "google/protobuf/repeated_ptr_field.h"
#include "server/automaton_mapping.h"
#include "server/server_limits.h"

namespace kplan::server {

// Upper bound of one Cell in a repeated field: tag, length, two varints.
inline constexpr int64_t kCellBytes = 2 + 2 * (1 + 5);

// Bytes of the action names as a repeated string field.
int64_t ActionNamesBytes(const Automaton& automaton);

// Serialized size of one run (a Solution or a ScapPlan): T + 1 actions
// (indices, digits, names if asked), T + 2 states and cells for grids.
int64_t RunBytes(const Automaton& automaton, bool grid, bool names);

// Bytes of the grid message (the room as built), 0 without a grid.
int64_t GridBytes(const ResolvedAutomaton& automaton);

// A search's Summary: its fixed fields, the action names and the room, and
// with `bfs_path` one run more.
int64_t SummaryBytes(const ResolvedAutomaton& automaton, bool bfs_path,
                     bool include_action_names);

// A SolveOptimalResponse: V_0 of every state (with its cell) if asked, the
// masks of every (t, s) if asked, the room.
int64_t SolveOptimalResponseBytes(const ResolvedAutomaton& automaton,
                                  bool include_values,
                                  bool include_optimal_actions);

// A ScapResult of `stages` stages and one plan per start.
int64_t ScapResultBytes(const ResolvedAutomaton& automaton, int stages,
                        int64_t starts, bool include_values,
                        bool include_action_names);

// An EstimateComplexityResponse: a value per sequence and, for `block` > 0
// (include_blocks), at most one block term per symbol.
int64_t EstimateResponseBytes(
    const google::protobuf::RepeatedPtrField<std::string>& sequences,
    int block);

// INVALID_ARGUMENT if `bytes` exceeds limits.max_response_bytes: the
// response `what` would be too large ("..., reduce <remedy>").
absl::Status CheckResponseBytes(int64_t bytes, const ServerLimits& limits,
                                const char* what, const char* remedy);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_REQUEST_SIZES_H_

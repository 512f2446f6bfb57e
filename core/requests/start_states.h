// The start states a request asks for: a state index or, for a grid world,
// a cell (never both), mapped to the automaton's states. Callers never number
// a grid's cells themselves: this is where a cell becomes a state.
//
// Every error is INVALID_ARGUMENT naming the request's field and value: both
// forms given, a cell for an automaton that is not a grid world, a cell
// outside the room or on an obstacle, a state out of range.
//
// Plain functions; thread-compatible.
#ifndef KPLAN_CORE_REQUESTS_START_STATES_H_
#define KPLAN_CORE_REQUESTS_START_STATES_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "core/automaton/automaton.h"
#include "core/automaton/grid_world.h"

namespace kplan {

// `state` (when set) or `cell` (when set; `grid` is the automaton's room,
// null for an automaton that is not a grid world); neither: the automaton's
// start. `state_field` and `cell_field` name the request's fields.
// REQUIRES: grid, when set, is the spec `automaton` was built from.
absl::StatusOr<StateId> ResolveStart(const Automaton& automaton,
                                     const GridSpec* grid,
                                     std::optional<int64_t> state,
                                     std::optional<Cell> cell,
                                     absl::string_view state_field,
                                     absl::string_view cell_field);

// SCAP's start states: `states` (field start_states), or `cells` (field
// start_cells) mapped as above, not both; neither: the automaton's start
// alone. In request order.
absl::StatusOr<std::vector<int32_t>> ResolveStarts(
    const Automaton& automaton, const GridSpec* grid,
    absl::Span<const int32_t> states, absl::Span<const Cell> cells);

}  // namespace kplan

#endif  // KPLAN_CORE_REQUESTS_START_STATES_H_

#include "core/requests/start_states.h"

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace kplan {
namespace {

// Cells of the room that are obstacles, index = state. REQUIRES: the grid
// was built (so it is valid).
std::vector<bool> BlockedCells(const GridSpec* grid) {
  if (grid == nullptr) return {};
  return GridBlockedCells(*grid).value_or(std::vector<bool>());
}

absl::StatusOr<StateId> CellState(const GridSpec* grid,
                                  const std::vector<bool>& blocked, Cell cell,
                                  absl::string_view field,
                                  absl::string_view state_field) {
  if (grid == nullptr) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s = (%d,%d) needs a grid world (automaton.grid); an inline "
        "automaton takes %s",
        field, cell.x, cell.y, state_field));
  }
  if (cell.x < 1 || cell.x > grid->width || cell.y < 1 ||
      cell.y > grid->height) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s must lie in the %dx%d room (1-based), got (%d,%d)",
                        field, grid->width, grid->height, cell.x, cell.y));
  }
  const StateId state = GridState(*grid, cell);
  if (blocked[state]) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s = (%d,%d) is an obstacle", field, cell.x, cell.y));
  }
  return state;
}

}  // namespace

absl::StatusOr<StateId> ResolveStart(const Automaton& automaton,
                                     const GridSpec* grid,
                                     std::optional<int64_t> state,
                                     std::optional<Cell> cell,
                                     absl::string_view state_field,
                                     absl::string_view cell_field) {
  if (state.has_value() && cell.has_value()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("give %s or %s, not both (got %d and (%d,%d))",
                        state_field, cell_field, *state, cell->x, cell->y));
  }
  if (cell.has_value()) {
    return CellState(grid, BlockedCells(grid), *cell, cell_field, state_field);
  }
  if (!state.has_value()) return automaton.start_state();
  if (absl::Status s =
          automaton.CheckStart(*state, std::string(state_field).c_str());
      !s.ok()) {
    return s;
  }
  return static_cast<StateId>(*state);
}

absl::StatusOr<std::vector<int32_t>> ResolveStarts(
    const Automaton& automaton, const GridSpec* grid,
    absl::Span<const int32_t> states, absl::Span<const Cell> cells) {
  if (!states.empty() && !cells.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "give start_states or start_cells, not both (got %d and %d)",
        states.size(), cells.size()));
  }
  std::vector<int32_t> out;
  out.reserve(states.size() + cells.size());
  for (size_t i = 0; i < states.size(); ++i) {
    if (absl::Status s = automaton.CheckStart(
            states[i], absl::StrFormat("start_states[%d]", i).c_str());
        !s.ok()) {
      return s;
    }
    out.push_back(states[i]);
  }
  // One obstacle map for all cells: a request may carry many.
  const std::vector<bool> blocked =
      cells.empty() ? std::vector<bool>() : BlockedCells(grid);
  for (size_t i = 0; i < cells.size(); ++i) {
    absl::StatusOr<StateId> state =
        CellState(grid, blocked, cells[i],
                  absl::StrFormat("start_cells[%d]", i), "start_states");
    if (!state.ok()) return state.status();
    out.push_back(static_cast<int32_t>(*state));
  }
  if (out.empty()) out.push_back(static_cast<int32_t>(automaton.start_state()));
  return out;
}

}  // namespace kplan

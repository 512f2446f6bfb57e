#include "core/requests/bfs_path.h"

#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/complexity/symbols.h"
#include "core/maps/grid_paths.h"

namespace kplan {

absl::StatusOr<PlanResult> BfsPath(const Automaton& automaton,
                                   const GridSpec* grid, StateId start,
                                   const ComplexityEstimator& estimator) {
  if (grid == nullptr) {
    return absl::InvalidArgumentError(
        "include_bfs_path needs a grid world (automaton.grid), got an inline "
        "automaton");
  }
  GridSpec from = *grid;
  from.start = GridCell(from, start);
  absl::StatusOr<std::vector<int>> actions = BfsPathActions(from);
  if (!actions.ok()) return actions.status();
  if (static_cast<int>(actions->size()) != automaton.steps()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "include_bfs_path needs runs as long as a shortest path: from "
        "(%d,%d) a shortest path has %d moves, but automaton.grid.horizon = "
        "%d gives runs of %d actions; leave the horizon unset (it is then "
        "d - 1)",
        from.start.x, from.start.y, actions->size(), automaton.horizon(),
        automaton.steps()));
  }
  PlanResult out;
  out.actions = *std::move(actions);
  absl::StatusOr<double> reward =
      automaton.Run(start, out.actions, &out.states);
  if (!reward.ok()) return reward.status();
  out.reward = *reward;
  out.objective = *reward;
  const std::vector<Symbol> symbols(out.actions.begin(), out.actions.end());
  absl::StatusOr<double> bits = estimator.Estimate(symbols);
  if (!bits.ok()) return bits.status();
  out.complexity = *bits;
  return out;
}

}  // namespace kplan

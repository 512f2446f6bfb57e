// BfsPath: the path a plain breadth-first search finds in a grid world, as a
// run of its automaton with the run's reward and complexity, so that it can
// be shown beside the sequences COPS ranks. Only where the optimal runs are
// the shortest paths (runs of exactly d actions, the default horizon
// T = d - 1) is it one of them; any other horizon is INVALID_ARGUMENT.
//
// Plain function; thread-compatible.
#ifndef KPLAN_CORE_REQUESTS_BFS_PATH_H_
#define KPLAN_CORE_REQUESTS_BFS_PATH_H_

#include "absl/status/statusor.h"
#include "core/automaton/automaton.h"
#include "core/automaton/grid_world.h"
#include "core/complexity/estimator.h"
#include "core/planning/search_types.h"

namespace kplan {

// From `start`; `grid` is the room `automaton` was built from, null for an
// automaton that is not a grid world (INVALID_ARGUMENT). The result's rank,
// nodes and elapsed stay 0; its objective is its reward.
absl::StatusOr<PlanResult> BfsPath(const Automaton& automaton,
                                   const GridSpec* grid, StateId start,
                                   const ComplexityEstimator& estimator);

}  // namespace kplan

#endif  // KPLAN_CORE_REQUESTS_BFS_PATH_H_

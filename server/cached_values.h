// The shared precomputed values of the planning RPCs, each from its
// SharedCache with a key built by CacheKey: DP solutions, completion bounds,
// sorted stage classes and admissible sets. Each computation runs under the
// caller's WorkBudget (see SharedCache) and is bounded by the server's caps.
#ifndef KPLAN_SERVER_CACHED_VALUES_H_
#define KPLAN_SERVER_CACHED_VALUES_H_

#include <cstdint>
#include <memory>

#include "absl/status/statusor.h"
#include "core/budget/work_budget.h"
#include "core/planning/admissible_set.h"
#include "core/planning/completion_bound.h"
#include "core/planning/dynamic_programming.h"
#include "core/planning/stage_classes.h"
#include "core/requests/scap_request.h"
#include "server/automaton_mapping.h"
#include "server/estimator_mapping.h"
#include "server/server_state.h"

namespace kplan::server {

// keep_all_values as in DpOptions, and part of the key: a DP without V_t for
// t >= 1 (Cops, SolveOptimal) never reaches a caller that needs them (Plan).
absl::StatusOr<std::shared_ptr<const DpSolution>> CachedDp(
    ServerState& state, const ResolvedAutomaton& automaton,
    bool keep_all_values, WorkBudget& budget);

absl::StatusOr<std::shared_ptr<const CompletionBound>> CachedBound(
    ServerState& state, const ResolvedEstimator& estimator, uint32_t length,
    WorkBudget& budget);

absl::StatusOr<std::shared_ptr<const StageClasses>> CachedClasses(
    ServerState& state, const ResolvedEstimator& estimator, int actions,
    int length, WorkBudget& budget);

// `method`: AdmissibleMethod (core/requests/scap_request.h).
absl::StatusOr<std::shared_ptr<const AdmissibleSet>> CachedAdmissible(
    ServerState& state, const ResolvedEstimator& estimator, int actions,
    int length, double limit, AdmissibleMethod method, WorkBudget& budget);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_CACHED_VALUES_H_

// Conversions between kplan.v1 search messages and core planning types:
// budgets (checked against the server's caps), solutions, progress, stop
// reasons and the final status of a search stream.
#ifndef KPLAN_SERVER_SEARCH_MAPPING_H_
#define KPLAN_SERVER_SEARCH_MAPPING_H_

#include <atomic>
#include <optional>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/automaton/automaton.h"
#include "core/automaton/grid_world.h"
#include "core/budget/work_budget.h"
#include "core/planning/search_types.h"
#include "grpcpp/grpcpp.h"
#include "kplan/v1/planning.pb.h"
#include "server/server_limits.h"

namespace kplan::server {

// A request's SearchBudget, checked: the limits of the WorkBudget its work
// runs under (the deadline is the call's, set at admission) and k, a plain
// search option.
struct CheckedBudget {
  WorkLimits limits;
  int64_t max_results = 0;
};

// Unset fields take the caps (max_results: `default_results`, at most the
// cap); values <= 0 or above a cap are INVALID_ARGUMENT naming
// "budget.<field>".
absl::StatusOr<CheckedBudget> ToCoreBudget(const v1::SearchBudget& proto,
                                           const ServerLimits& limits,
                                           int64_t default_results);

// Milliseconds between progress events: default 500, at least 10.
absl::StatusOr<absl::Duration> ProgressInterval(bool has, int32_t ms);

// Solution.action_names only when `include_action_names` (the request asked
// for them; otherwise the Summary carries the names once).
void FillSolution(const PlanResult& result, const Automaton& automaton,
                  const std::optional<GridSpec>& grid,
                  bool include_action_names, v1::Solution* out);
void FillProgress(const SearchStats& stats, v1::Progress* out);
v1::StopReason ToProto(StopReason reason);

// The status that ends a search stream after its Summary. An anytime search
// that stops on a budget it was given (or took from the server's caps) ends
// normally: OK for kFoundK, kExhausted, kNodeLimit and kMemoryLimit, with
// Summary.stop_reason saying which. DEADLINE_EXCEEDED for kDeadline and
// CANCELLED for kCancelled, which the caller asked for. (RESOURCE_EXHAUSTED
// is for refusals before a search starts: slots, server memory, message
// size.)
grpc::Status FinalStatus(StopReason reason, int64_t solutions);

// Cells of a state sequence in a grid world.
void AppendCells(const GridSpec& grid, const std::vector<StateId>& states,
                 google::protobuf::RepeatedPtrField<v1::Cell>* out);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SEARCH_MAPPING_H_

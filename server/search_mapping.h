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
#include "core/planning/search_types.h"
#include "grpcpp/grpcpp.h"
#include "kplan/v1/planning.pb.h"
#include "server/server_limits.h"

namespace kplan::server {

// Unset fields take the caps (max_results: `default_results`, at most the
// cap); values <= 0 or above a cap are INVALID_ARGUMENT naming
// "budget.<field>".
absl::StatusOr<SearchBudget> ToCoreBudget(const v1::SearchBudget& proto,
                                          const ServerLimits& limits,
                                          int64_t default_results);

// Milliseconds between progress events: default 500, at least 10.
absl::StatusOr<absl::Duration> ProgressInterval(bool has, int32_t ms);

void FillSolution(const PlanResult& result, const Automaton& automaton,
                  const std::optional<GridSpec>& grid, v1::Solution* out);
void FillProgress(const SearchStats& stats, v1::Progress* out);
v1::StopReason ToProto(StopReason reason);

// OK for kFoundK and kExhausted; RESOURCE_EXHAUSTED naming the budget for
// node and memory limits; DEADLINE_EXCEEDED; CANCELLED.
grpc::Status FinalStatus(StopReason reason, const SearchBudget& budget,
                         int64_t solutions);

// Cells of a state sequence in a grid world.
void AppendCells(const GridSpec& grid, const std::vector<StateId>& states,
                 google::protobuf::RepeatedPtrField<v1::Cell>* out);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SEARCH_MAPPING_H_

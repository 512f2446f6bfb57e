// The rules of a search request (Cops, Plan) and of the budget every
// planning request (Cops, Plan, Scap) runs under, as plain C++:
//
//  * BudgetRequest (kplan.v1.SearchBudget): unset fields take the server's
//    caps (k: a default, at most the cap); values <= 0 or above a cap are
//    INVALID_ARGUMENT naming "budget.<field>" and the flag of the cap.
//  * SearchRequest: the mode, beta (Plan only), the start and the progress
//    interval (default kDefaultProgressInterval, at least
//    kMinProgressInterval), checked by CheckSearch into SearchOptions and
//    the WorkLimits of the request's one WorkBudget.
//  * BuildPlanningEstimator: searches and SCAP need BDM, and a table with a
//    symbol for each of the automaton's actions.
//  * DriveSearch: steps a PlanSearch to its end, handing what it finds and
//    its progress to a SearchSink; SearchStatus: how a search's stop ends
//    its request.
//
// Plain values and functions; thread-compatible.
#ifndef KPLAN_CORE_REQUESTS_SEARCH_REQUEST_H_
#define KPLAN_CORE_REQUESTS_SEARCH_REQUEST_H_

#include <cstdint>
#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "core/automaton/automaton.h"
#include "core/automaton/grid_world.h"
#include "core/budget/work_budget.h"
#include "core/complexity/ctm_table_set.h"
#include "core/planning/plan_search.h"
#include "core/planning/search_types.h"
#include "core/requests/estimator_request.h"

namespace kplan {

// k of a search request that leaves budget.max_results unset (at most the
// cap); a Scap request hands out no sequences.
inline constexpr int64_t kDefaultSearchResults = 30;
inline constexpr absl::Duration kDefaultProgressInterval =
    absl::Milliseconds(500);
inline constexpr absl::Duration kMinProgressInterval = absl::Milliseconds(10);

struct BudgetRequest {
  std::optional<int64_t> max_results;
  std::optional<int64_t> max_nodes;
  std::optional<int64_t> max_memory_bytes;
};

// The server's caps (--max_results, --max_nodes, --max_memory_bytes).
struct BudgetCaps {
  int64_t max_results = 0;
  int64_t max_nodes = 0;
  int64_t max_memory_bytes = 0;
};

// A request's budget, checked: the limits of the WorkBudget its work runs
// under (the deadline is the call's, set when it is admitted) and k, a
// plain search option.
struct CheckedBudget {
  WorkLimits limits;
  int64_t max_results = 0;
};

absl::StatusOr<CheckedBudget> CheckBudget(const BudgetRequest& request,
                                          const BudgetCaps& caps,
                                          int64_t default_results);

// BuildEstimator for a search or SCAP (`who`, e.g. "Scap needs BDM"):
// LZ76 is refused before anything is built ("estimator.kind: <who>, got
// LZ76"), and the table must have a symbol for each of `num_actions`.
absl::StatusOr<BuiltEstimator> BuildPlanningEstimator(
    const EstimatorRequest& request, const CtmTableSet& tables, int num_actions,
    absl::string_view who);

struct SearchRequest {
  SearchMode mode = SearchMode::kCopsPaper;
  double beta = 0;  // kPsi only
  std::optional<int64_t> start_state;
  std::optional<Cell> start_cell;
  BudgetRequest budget;
  std::optional<int64_t> progress_interval_ms;
};

struct CheckedSearch {
  SearchOptions options;
  WorkLimits limits;  // its memory covers automaton + DP + search
  absl::Duration progress_interval;
};

// The budget, the progress interval, the start (ResolveStart) and beta, in
// this order. `grid` is the automaton's room (null unless a grid world).
absl::StatusOr<CheckedSearch> CheckSearch(const SearchRequest& request,
                                          const Automaton& automaton,
                                          const GridSpec* grid,
                                          const BuiltEstimator& estimator,
                                          const BudgetCaps& caps);

// Where DriveSearch hands what a search finds, as it finds it. A method
// that returns false (the receiver is gone) cancels the search; nothing is
// handed over after that.
class SearchSink {
 public:
  virtual ~SearchSink() = default;
  virtual bool Solution(const PlanResult& result) = 0;
  // Every `interval` while the search runs.
  virtual bool Progress(const SearchStats& stats) = 0;
};

// Steps `search` until it stops (its WorkBudget stops it at the deadline,
// on cancellation and at the memory budget); returns its final stats.
SearchStats DriveSearch(PlanSearch& search, absl::Duration interval,
                        SearchSink& sink);

// How a search's stop ends its request: an anytime search that stops on a
// budget it was given (or took from the server's caps) ends normally, OK
// for kFoundK, kExhausted, kNodeLimit and kMemoryLimit; DEADLINE_EXCEEDED
// for kDeadline and CANCELLED for kCancelled, which the caller asked for.
absl::Status SearchStatus(StopReason reason, int64_t solutions);

}  // namespace kplan

#endif  // KPLAN_CORE_REQUESTS_SEARCH_REQUEST_H_

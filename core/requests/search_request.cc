#include "core/requests/search_request.h"

#include <algorithm>

#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "core/planning/objective_bounds.h"
#include "core/requests/start_states.h"

namespace kplan {
namespace {

// An asked value of budget.<field>, at most its cap (the server's --<flag>).
absl::StatusOr<int64_t> Capped(const char* field, std::optional<int64_t> asked,
                               int64_t fallback, int64_t cap,
                               const char* flag) {
  if (!asked.has_value()) return fallback;
  if (*asked <= 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("budget.%s must be > 0 (leave it unset for the "
                        "server's cap %d), got %d",
                        field, cap, *asked));
  }
  if (*asked > cap) {
    return absl::InvalidArgumentError(
        absl::StrFormat("budget.%s must be <= %d (the server's --%s), got %d",
                        field, cap, flag, *asked));
  }
  return *asked;
}

}  // namespace

absl::StatusOr<CheckedBudget> CheckBudget(const BudgetRequest& request,
                                          const BudgetCaps& caps,
                                          int64_t default_results) {
  CheckedBudget out;
  absl::StatusOr<int64_t> results =
      Capped("max_results", request.max_results,
             std::min(default_results, caps.max_results), caps.max_results,
             "max_results");
  if (!results.ok()) return results.status();
  out.max_results = *results;
  absl::StatusOr<int64_t> nodes =
      Capped("max_nodes", request.max_nodes, caps.max_nodes, caps.max_nodes,
             "max_nodes");
  if (!nodes.ok()) return nodes.status();
  out.limits.max_nodes = *nodes;
  absl::StatusOr<int64_t> memory =
      Capped("max_memory_bytes", request.max_memory_bytes,
             caps.max_memory_bytes, caps.max_memory_bytes, "max_memory_bytes");
  if (!memory.ok()) return memory.status();
  out.limits.max_memory_bytes = *memory;
  return out;
}

absl::StatusOr<BuiltEstimator> BuildPlanningEstimator(
    const EstimatorRequest& request, const CtmTableSet& tables, int num_actions,
    absl::string_view who) {
  if (request.kind == EstimatorKind::kLz76) {
    return absl::InvalidArgumentError(
        absl::StrFormat("estimator.kind: %s, got LZ76", who));
  }
  absl::StatusOr<BuiltEstimator> built = BuildEstimator(request, tables);
  if (!built.ok()) return built.status();
  if (built->table->alphabet() < num_actions) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "estimator.table %s has alphabet %d, fewer symbols than the "
        "automaton's %d actions",
        built->table->name(), built->table->alphabet(), num_actions));
  }
  return built;
}

absl::StatusOr<CheckedSearch> CheckSearch(const SearchRequest& request,
                                          const Automaton& automaton,
                                          const GridSpec* grid,
                                          const BuiltEstimator& estimator,
                                          const BudgetCaps& caps) {
  CheckedSearch out;
  absl::StatusOr<CheckedBudget> budget =
      CheckBudget(request.budget, caps, kDefaultSearchResults);
  if (!budget.ok()) return budget.status();
  out.limits = budget->limits;
  out.progress_interval = kDefaultProgressInterval;
  if (request.progress_interval_ms.has_value()) {
    out.progress_interval = absl::Milliseconds(*request.progress_interval_ms);
    if (out.progress_interval < kMinProgressInterval) {
      return absl::InvalidArgumentError(
          absl::StrFormat("progress_interval_ms must be >= %d, got %d",
                          absl::ToInt64Milliseconds(kMinProgressInterval),
                          *request.progress_interval_ms));
    }
  }
  absl::StatusOr<StateId> start =
      ResolveStart(automaton, grid, request.start_state, request.start_cell,
                   "start_state", "start_cell");
  if (!start.ok()) return start.status();
  if (request.mode == SearchMode::kPsi) {
    if (absl::Status s = CheckBeta(
            request.beta,
            MaxComplexityBits(*estimator.table, estimator.bdm->config(),
                              automaton.steps()),
            automaton.reward_bound(), "beta");
        !s.ok()) {
      return s;
    }
  }
  out.options.mode = request.mode;
  out.options.start_state = *start;
  out.options.bdm = estimator.bdm->config();
  out.options.beta = request.beta;
  out.options.max_results = budget->max_results;
  return out;
}

SearchStats DriveSearch(PlanSearch& search, absl::Duration interval,
                        SearchSink& sink) {
  absl::Time next_progress = absl::Now() + interval;
  bool gone = false;
  auto hand = [&](bool delivered) {
    if (!delivered) {
      gone = true;
      search.Cancel();
    }
  };
  while (true) {
    const PlanSearch::StepStatus step = search.Step();
    if (step == PlanSearch::StepStatus::kStopped) break;
    if (step == PlanSearch::StepStatus::kSolution && !gone) {
      hand(sink.Solution(search.solution()));
    }
    const absl::Time now = absl::Now();
    if (now >= next_progress) {
      if (!gone) hand(sink.Progress(search.stats()));
      next_progress = now + interval;
    }
  }
  return search.stats();
}

absl::Status SearchStatus(StopReason reason, int64_t solutions) {
  switch (reason) {
    case StopReason::kFoundK:
    case StopReason::kExhausted:
    case StopReason::kNodeLimit:
    case StopReason::kMemoryLimit:
      return absl::OkStatus();
    case StopReason::kDeadline:
      return absl::DeadlineExceededError(
          absl::StrFormat("deadline passed after %d solutions", solutions));
    case StopReason::kCancelled:
    case StopReason::kNone:
      break;
  }
  return absl::CancelledError(
      absl::StrFormat("cancelled after %d solutions", solutions));
}

}  // namespace kplan

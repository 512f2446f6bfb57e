// Vocabulary shared by the plan searches (COPS paper and exact modes, the
// exact R - beta*K solver): why a search stopped, and the result handed out
// for every sequence found. The limits a search runs under are its
// request's WorkBudget (core/budget/work_budget.h).
//
// Plain values; thread-compatible.
#ifndef KPLAN_CORE_PLANNING_SEARCH_TYPES_H_
#define KPLAN_CORE_PLANNING_SEARCH_TYPES_H_

#include <cstdint>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "core/automaton/automaton.h"

namespace kplan {

enum class StopReason {
  kNone,         // still running
  kFoundK,       // max_results sequences were handed out
  kExhausted,    // every candidate sequence was handed out
  kNodeLimit,    // max_nodes nodes were expanded
  kMemoryLimit,  // the search would exceed the budget's memory
  kDeadline,     // the deadline passed
  kCancelled,    // the budget was cancelled or Cancel() was called
};

std::string_view StopReasonName(StopReason reason);

// Why a search stops when its WorkBudget says `status` (not OK):
// DEADLINE_EXCEEDED is kDeadline, RESOURCE_EXHAUSTED (a charge beyond the
// memory budget) kMemoryLimit, anything else kCancelled.
StopReason StopReasonOf(const absl::Status& status);

// How often (in node expansions) a search polls its WorkBudget at least.
inline constexpr int kCheckInterval = 1024;

// One sequence as handed out by a search.
struct PlanResult {
  int64_t rank = 0;             // 1 for the first sequence found
  std::vector<int> actions;     // a_0..a_T
  std::vector<StateId> states;  // s_0..s_{T+1}
  double reward = 0;            // sum of r_t(s_t, a_t)
  double complexity = 0;        // BDM of the whole sequence, bits
  double objective = 0;         // reward - beta * complexity (beta = 0: reward)
  int64_t nodes_expanded = 0;   // at the moment it was found
  absl::Duration elapsed;       // since the search was created
};

struct SearchStats {
  int64_t nodes_expanded = 0;   // nodes taken from the open list
  int64_t nodes_generated = 0;  // the root and every child pushed
  int64_t results = 0;
  int64_t open = 0;          // nodes still in the open list
  int64_t memory_bytes = 0;  // reserved by arena, open list, BDM chain
  absl::Duration elapsed;
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_SEARCH_TYPES_H_

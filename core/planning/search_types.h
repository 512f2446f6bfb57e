// Vocabulary shared by the plan searches (COPS paper and exact modes, the
// exact R - beta*K solver): budgets, why a search stopped, and the result
// handed out for every sequence found.
//
// Plain values; thread-compatible. SearchBudget::cancel points to a flag the
// caller owns and may set from any thread.
#ifndef KPLAN_CORE_PLANNING_SEARCH_TYPES_H_
#define KPLAN_CORE_PLANNING_SEARCH_TYPES_H_

#include <atomic>
#include <cstdint>
#include <string_view>
#include <vector>

#include "absl/time/time.h"
#include "core/automaton/automaton.h"

namespace kplan {

enum class StopReason {
  kNone,         // still running
  kFoundK,       // max_results sequences were handed out
  kExhausted,    // every candidate sequence was handed out
  kNodeLimit,    // max_nodes nodes were expanded
  kMemoryLimit,  // the search would exceed max_memory_bytes
  kDeadline,     // the deadline passed
  kCancelled,    // the cancel flag was set or Cancel() was called
};

std::string_view StopReasonName(StopReason reason);

struct SearchBudget {
  int64_t max_results = 30;      // k; 0 = no limit
  int64_t max_nodes = 0;         // node expansions; 0 = no limit
  int64_t max_memory_bytes = 0;  // arena + open list + BDM chain; 0 = none
  absl::Time deadline = absl::InfiniteFuture();
  // Polled at least every kCheckInterval expansions (well under 10 ms).
  const std::atomic<bool>* cancel = nullptr;
};

// How often (in node expansions) a search polls the cancel flag and clock.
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

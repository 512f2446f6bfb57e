// PlanSearch: one best-first engine for the three sequence searches.
//
//  * kCopsPaper (Algorithm 1): expands only optimal actions (Pi from the DP);
//    priority = BDM of the prefix. Hands out complete sequences in the order
//    the paper's uniform-cost search pops them (only heuristically sorted by
//    complexity).
//  * kCopsExact: optimal actions only; priority = the incremental BDM's
//    admissible bound for extensions to T + 1 symbols (the exact BDM for a
//    complete sequence), never below the parent's. Sequences come out in
//    certified non-decreasing BDM.
//  * kPsi: every action; priority = reward lost so far
//    (V_0(s_0) - R_{0:t-1} - V_t(s_t) >= 0) + beta * the same bound, so
//    sequences come out in non-increasing Psi = R - beta * BDM.
// Each mode's priority is a class in search_order.h; Step() is compiled once
// per order.
//
// The search is a Fast-Downward-style engine: Step() advances by at most
// kCheckInterval expansions and returns whether a sequence was found or the
// search stopped, so a driver can stream results and cancel.
// A generated child is only an open-list entry (its parent's index, its
// state and action: 17.1 bytes in a far bin, 8.5 in a bucket); its priority
// is computed then from a copy of the parent's BDM prefix, and the node is
// made again from the parent when it is popped. Only expanded nodes live in
// the NodeArena (40 bytes each, + 8 in kPsi mode), addressed by uint32 index
// with parent indices (no copied sequences); about half of the children a
// search generates are never popped, so they never take a node. Completed
// BDM blocks take 24 bytes each in the shared chain (a popped child that
// completes one adds it a second time). The tie rule among equal priorities
// is OpenList's: the child generated last first, and siblings in increasing
// action order (depth-first, lexicographic among ties).
//
// Budget: the search runs under a WorkBudget (its request's; none given: an
// unlimited one of its own). It polls WorkBudget::Check() at least every
// kCheckInterval expansions (deadline, cancellation, the budget's poll
// hook), stops after limits().max_nodes expansions, and charges the budget
// for its memory before it grows: before an expansion for which a container
// lacks room it charges what the expansion may add at most (a new arena
// chunk, a new chain chunk, OpenList::growth_bound of the children), so the
// bytes charged never fall below what the search holds; it stops with
// kMemoryLimit rather than exceed the budget. An expansion for which every
// container already has room (most of them) adds no bytes and charges
// nothing. What it charged (and the DP it solved itself, if any) is
// released when it is destroyed.
//
// Thread-safety: a PlanSearch is used by one thread at a time, except
// Cancel(), which any thread may call at any time; the search stops at its
// next Step() with StopReason::kCancelled.
#ifndef KPLAN_CORE_PLANNING_PLAN_SEARCH_H_
#define KPLAN_CORE_PLANNING_PLAN_SEARCH_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/automaton/automaton.h"
#include "core/budget/work_budget.h"
#include "core/complexity/bdm.h"
#include "core/complexity/ctm_table.h"
#include "core/complexity/incremental_bdm.h"
#include "core/memory/chunk_pool.h"
#include "core/planning/completion_bound.h"
#include "core/planning/dynamic_programming.h"
#include "core/planning/node_arena.h"
#include "core/planning/open_list.h"
#include "core/planning/search_order.h"
#include "core/planning/search_types.h"

namespace kplan {

struct SearchOptions {
  SearchMode mode = SearchMode::kCopsPaper;
  int64_t start_state = -1;  // -1: the automaton's start state
  BdmConfig bdm;             // recursive, block 12, min length 2
  double beta = 0;           // kPsi only; must be finite and >= 0
  int64_t max_results = 30;  // k: stop after k sequences; 0 = no limit
  DpOptions dp;              // used when no DpSolution is given
};

// Precomputed objects a caller (the server) may share between searches; null
// members are computed by Create().
struct SearchCaches {
  std::shared_ptr<const DpSolution> dp;
  // kCopsExact and kPsi; must match the table, config and T + 1.
  std::shared_ptr<const CompletionBound> bound;
  // Where the node arena's chunks come from and return to (null: the heap).
  std::shared_ptr<ChunkPool> chunk_pool;
};

class PlanSearch {
 public:
  enum class StepStatus { kInProgress, kSolution, kStopped };

  // `budget` (null: unlimited) must outlive the search; a DP solved here
  // is charged to it. INVALID_ARGUMENT for: an invalid BDM config, a table
  // whose alphabet is smaller than the number of actions, a bad start state
  // or beta, a negative max_results or max_nodes, or cached objects of
  // another shape; the budget's status if solving the DP stops on it.
  static absl::StatusOr<std::unique_ptr<PlanSearch>> Create(
      std::shared_ptr<const Automaton> automaton,
      std::shared_ptr<const CtmTable> table, SearchOptions options,
      SearchCaches caches = {}, WorkBudget* budget = nullptr);

  ~PlanSearch();
  PlanSearch(const PlanSearch&) = delete;
  PlanSearch& operator=(const PlanSearch&) = delete;

  // Expands up to kCheckInterval nodes. kSolution: solution() holds the next
  // sequence. kStopped: stop_reason() says why; further calls return
  // kStopped.
  StepStatus Step();
  // REQUIRES: the last Step() returned kSolution.
  const PlanResult& solution() const { return solution_; }

  // Pull iterator: the next sequence, or nullopt once stopped.
  std::optional<PlanResult> Next();
  // Calls on_result for every sequence until the search stops or on_result
  // returns false (then the stop reason is kCancelled).
  StopReason Run(const std::function<bool(const PlanResult&)>& on_result);

  // Any thread, any time.
  void Cancel() { cancelled_.store(true, std::memory_order_relaxed); }

  StopReason stop_reason() const { return stop_reason_; }
  SearchStats stats() const;
  const DpSolution& dp() const { return *dp_; }
  StateId start_state() const { return start_; }
  // Bytes a node takes at most in this mode: as an open-list entry in a far
  // bin while it waits, or as an arena node once expanded (never both).
  size_t bytes_per_node() const;

 private:
  PlanSearch(std::shared_ptr<const Automaton> automaton, SearchCaches caches,
             IncrementalBdm bdm, SearchOptions options, StateId start,
             WorkBudget* budget, int64_t dp_charge);

  // Step() under the mode's order (search_order.h).
  template <typename Order>
  StepStatus StepWith();
  void Stop(StopReason reason) { stop_reason_ = reason; }
  // False (and stopped) if the search must stop before its next expansion.
  bool CheckLimits();
  // False (and stopped) if room for an expansion with `extra` children does
  // not fit in the budget. Inline for the common case, in which every
  // container has room and nothing is charged (forced: with one Step() per
  // order the compiler's unit-growth limit would keep it out of line).
  [[gnu::always_inline]] bool Reserve(size_t extra) {
    if (reserved_ && nodes_.HasRoom(1) && bdm_.HasRoom(extra + 1) &&
        open_.HasRoom(extra)) {
      return true;
    }
    return ChargeAndReserve(extra);
  }
  bool ChargeAndReserve(size_t extra);
  size_t MemoryBytes() const;
  void Emit(uint32_t node);

  // Declared first: outlives the chain in bdm_ and nodes_, whose blocks it
  // takes back.
  std::shared_ptr<ChunkPool> chunk_pool_;
  std::shared_ptr<const Automaton> automaton_;
  std::shared_ptr<const DpSolution> dp_;
  std::shared_ptr<const CompletionBound> bound_;  // kCopsExact, kPsi
  IncrementalBdm bdm_;
  SearchOptions options_;
  StateId start_;
  uint32_t steps_;  // T + 1
  double beta_;
  OrderInputs order_inputs_;
  // The budget given, or own_budget_ (unlimited, charged nothing).
  WorkBudget own_budget_;
  WorkBudget* const budget_;
  const int64_t max_nodes_;  // budget_->limits().max_nodes
  const int64_t dp_charge_;  // what solving the DP here charged budget_

  NodeArena nodes_;  // kPsi: payload = reward lost so far
  OpenList open_;
  PlanResult solution_;

  absl::Time start_time_;
  int64_t expanded_ = 0;
  int64_t generated_ = 0;  // open entries ever pushed
  int64_t results_ = 0;
  // expanded_ at which CheckLimits() next polls the budget.
  int64_t next_check_ = 0;
  // Charged to budget_ for the containers: at least MemoryBytes().
  int64_t charged_ = 0;
  StopReason stop_reason_ = StopReason::kNone;
  // Whether a ChargeAndReserve() charged and reserved in full: from then on
  // the memory is within the budget until something has to grow.
  bool reserved_ = false;
  std::atomic<bool> cancelled_{false};
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_PLAN_SEARCH_H_

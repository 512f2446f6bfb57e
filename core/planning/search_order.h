// Search orders: the priority PlanSearch gives a child, one class per mode.
//
// An order says which actions a node expands (Actions), whether each node
// carries a value and what a child's is (ChildValue; the Psi order's reward
// lost so far, kept in the NodeArena's payload), and the child's priority
// (Priority). PlanSearch::Step() is a template over the order, dispatched
// once per call by WithSearchOrder(), so each child's priority is an inlined
// call, not a virtual one. A new mode is a new class here plus its case in
// WithSearchOrder() (and its SearchMode value).
//
// Orders hold references to the search's fixed inputs (OrderInputs) and are
// made afresh for every Step(); Priority may add completed blocks to the
// search's BDM chain (IncrementalBdm::ExtendInPlace), which the search has
// reserved room for. Not thread-safe.
#ifndef KPLAN_CORE_PLANNING_SEARCH_ORDER_H_
#define KPLAN_CORE_PLANNING_SEARCH_ORDER_H_

#include <algorithm>
#include <cstdint>
#include <string_view>
#include <type_traits>

#include "core/automaton/automaton.h"
#include "core/complexity/incremental_bdm.h"
#include "core/planning/completion_bound.h"
#include "core/planning/dynamic_programming.h"

namespace kplan {

enum class SearchMode { kCopsPaper, kCopsExact, kPsi };

// What a search must provide for an order, checked by PlanSearch::Create.
struct OrderTraits {
  std::string_view name;         // SearchModeName
  std::string_view description;  // in error messages
  bool needs_bound;              // OrderInputs::bound is set
  bool node_value;               // nodes carry ChildValue()
  bool needs_all_values;         // reads V_t at every t (DpOptions)
  bool uses_beta;                // SearchOptions::beta weighs complexity
};

// The search's fixed inputs, as orders read them.
struct OrderInputs {
  const Automaton* automaton = nullptr;
  const DpSolution* dp = nullptr;
  IncrementalBdm* bdm = nullptr;
  const CompletionBound* bound = nullptr;  // when traits.needs_bound
  double beta = 0;                         // when traits.uses_beta
  uint64_t all_actions = 0;                // one bit per action
};

// The paper's Algorithm 1: optimal actions only; a child's priority is the
// BDM of its prefix (complete sequences come out only heuristically sorted).
class PaperOrder {
 public:
  static constexpr OrderTraits kTraits{"cops_paper", "cops_paper", false,
                                       false,        false,        false};
  explicit PaperOrder(const OrderInputs& in) : dp_(*in.dp), bdm_(*in.bdm) {}

  uint64_t Actions(int t, StateId s) const { return dp_.OptimalMask(t, s); }
  double ChildValue(double, int, StateId, int, StateId) const { return 0; }
  double Priority(const BdmPrefix& prefix, int a, bool /*child_terminal*/,
                  double /*parent_priority*/, double /*child_value*/) const {
    return bdm_.ExtensionCost(prefix, static_cast<Symbol>(a));
  }

 private:
  const DpSolution& dp_;
  IncrementalBdm& bdm_;
};

// The admissible bound on the BDM of any completion of `prefix` extended by
// a to T + 1 symbols (the exact BDM when the child is complete).
inline double CompletionCost(IncrementalBdm& bdm, const CompletionBound& bound,
                             const BdmPrefix& prefix, int a,
                             bool child_terminal) {
  BdmPrefix child = prefix;
  bdm.ExtendInPlace(child, static_cast<Symbol>(a));
  return child_terminal ? bdm.Cost(child) : bound.Bound(bdm, child);
}

// Optimal actions only; priority = CompletionCost, never below the
// parent's: sequences come out in certified non-decreasing BDM.
class ExactOrder {
 public:
  static constexpr OrderTraits kTraits{"cops_exact", "cops_exact", true,
                                       false,        false,        false};
  explicit ExactOrder(const OrderInputs& in)
      : dp_(*in.dp), bdm_(*in.bdm), bound_(*in.bound) {}

  uint64_t Actions(int t, StateId s) const { return dp_.OptimalMask(t, s); }
  double ChildValue(double, int, StateId, int, StateId) const { return 0; }
  double Priority(const BdmPrefix& prefix, int a, bool child_terminal,
                  double parent_priority, double /*child_value*/) const {
    return std::max(CompletionCost(bdm_, bound_, prefix, a, child_terminal),
                    parent_priority);
  }

 private:
  const DpSolution& dp_;
  IncrementalBdm& bdm_;
  const CompletionBound& bound_;
};

// R - beta K: every action; a node's value is the reward lost so far
// (V_0(s_0) - R_{0:t-1} - V_t(s_t) >= 0), and priority = that value + beta *
// CompletionCost, never below the parent's: sequences come out in
// non-increasing Psi = R - beta * BDM.
class PsiOrder {
 public:
  static constexpr OrderTraits kTraits{
      "psi", "psi (R - beta K)", true, true, true, true};
  explicit PsiOrder(const OrderInputs& in)
      : automaton_(*in.automaton),
        dp_(*in.dp),
        bdm_(*in.bdm),
        bound_(*in.bound),
        beta_(in.beta),
        all_actions_(in.all_actions) {}

  uint64_t Actions(int, StateId) const { return all_actions_; }
  // The value of the child reached by action a from state s at stage t,
  // whose parent's value is `parent_value`.
  double ChildValue(double parent_value, int t, StateId s, int a,
                    StateId next) const {
    const double lost =
        std::max(0.0, dp_.Value(t, s) - automaton_.Reward(t, s, a) -
                          dp_.Value(t + 1, next));
    return parent_value + lost;
  }
  double Priority(const BdmPrefix& prefix, int a, bool child_terminal,
                  double parent_priority, double child_value) const {
    return std::max(child_value + beta_ * CompletionCost(bdm_, bound_, prefix,
                                                         a, child_terminal),
                    parent_priority);
  }

 private:
  const Automaton& automaton_;
  const DpSolution& dp_;
  IncrementalBdm& bdm_;
  const CompletionBound& bound_;
  const double beta_;
  const uint64_t all_actions_;
};

// Calls f(std::type_identity<Order>{}) for the mode's order: the one place
// a mode is tied to its class.
template <typename F>
decltype(auto) WithSearchOrder(SearchMode mode, F&& f) {
  switch (mode) {
    case SearchMode::kCopsExact:
      return f(std::type_identity<ExactOrder>{});
    case SearchMode::kPsi:
      return f(std::type_identity<PsiOrder>{});
    case SearchMode::kCopsPaper:
      break;
  }
  return f(std::type_identity<PaperOrder>{});
}

inline const OrderTraits& TraitsOf(SearchMode mode) {
  return WithSearchOrder(mode, [](auto order) -> const OrderTraits& {
    return decltype(order)::type::kTraits;
  });
}

inline std::string_view SearchModeName(SearchMode mode) {
  return TraitsOf(mode).name;
}

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_SEARCH_ORDER_H_

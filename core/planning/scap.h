// SCAP (Algorithm 2): dynamic programming over stages of l actions.
//
// The horizon's T + 1 steps are cut into stages of `stage_length` (the last
// one shorter when T + 1 is not a multiple; see StageLengths()). With
// V_{K+1} = 0:
//  * hard (eq. 6): V_k(s) = max over a in A_k of r^l_k(s, a) + V_{k+1}(f^l(s,
//  a))
//    with A_k an AdmissibleSet: branch and bound over its trie, bounded by
//    the unconstrained stage values U_d (plain DP inside the stage, which
//    alone answers when A_k = A^l);
//  * soft (eq. 5): V_k(s) = max over a in A^l of
//    r^l_k(s, a) - beta_k K(a) + V_{k+1}(f^l(s, a)): branch and bound over
//    A^l from the greedy unconstrained sequence as incumbent, pruning a
//    prefix once its reward plus U_d minus beta_k times the admissible
//    CompletionBound of the prefix cannot beat the best so far (so candidates
//    stop as soon as beta_k K exceeds any possible gain).
// V is computed for every state; Extract() runs the argmax forward from any
// start. Tie rule: among sequences of exactly equal value the one found
// first wins. Both versions search actions in decreasing unconstrained value
// r_t + U_{d+1} (lowest action among exact ties); A_k = A^l takes the lowest
// optimal action at every step, and the soft version starts from that greedy
// sequence.
// A stage whose A_k is empty makes V_k = -inf.
//
// ScapSolution is immutable after solving; safe to share across threads.
// The solvers run on the calling thread. Both take an optional WorkBudget:
// charged the solution's memory before solving, polled at least every few
// thousand trie or search nodes, and its stop status returned (no partial
// solution).
#ifndef KPLAN_CORE_PLANNING_SCAP_H_
#define KPLAN_CORE_PLANNING_SCAP_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/automaton/automaton.h"
#include "core/budget/work_budget.h"
#include "core/complexity/bdm.h"
#include "core/planning/admissible_set.h"
#include "core/planning/stage_classes.h"

namespace kplan {

// Stage lengths for `steps` = T + 1 steps: stage_length repeated, then the
// remainder if any. REQUIRES: steps >= 1, stage_length >= 1.
std::vector<int> StageLengths(int steps, int stage_length);

struct ScapPlan {
  std::vector<int> actions;              // a_0..a_T
  std::vector<StateId> states;           // s_0..s_{T+1}
  double reward = 0;                     // sum of r_t
  std::vector<double> stage_complexity;  // K(a_k) per stage
  double objective = 0;  // hard: reward; soft: reward - sum beta_k K(a_k)
};

class ScapSolution {
 public:
  int num_stages() const { return static_cast<int>(lengths_.size()); }
  int num_states() const { return num_states_; }
  int stage_start(int k) const { return starts_[k]; }
  int stage_length(int k) const { return lengths_[k]; }
  // V_k(s), k = 0..num_stages() (V at num_stages() is 0).
  double Value(int k, StateId s) const {
    return values_[static_cast<size_t>(k) * num_states_ + s];
  }
  // The chosen stage-k sequence from s (packed, see stage_classes.h).
  SequenceCode Choice(int k, StateId s) const {
    return choice_[static_cast<size_t>(k) * num_states_ + s];
  }

  // Forward extraction from `start`. FAILED_PRECONDITION if V_0(start) is
  // -inf (some stage admits no sequence); INVALID_ARGUMENT for a bad start.
  // REQUIRES: automaton and estimator are the ones solved with.
  absl::StatusOr<ScapPlan> Extract(const Automaton& automaton,
                                   const BdmEstimator& estimator,
                                   StateId start) const;

 private:
  friend class ScapSolver;
  ScapSolution() = default;

  int num_states_ = 0;
  std::vector<int> starts_, lengths_;
  std::vector<double> betas_;         // soft only (else zeros)
  std::vector<double> values_;        // [k][s], k = 0..K+1
  std::vector<SequenceCode> choice_;  // [k][s], k = 0..K
};

class ScapSolver {
 public:
  // The solvers' rules on the automaton and the stage length, for callers
  // that validate before any work: INVALID_ARGUMENT unless 1 <=
  // stage_length <= StageClasses::kMaxLength and num_actions <= 15 (actions
  // are packed in 4 bits).
  static absl::Status CheckShape(const Automaton& automaton, int stage_length);

  // Hard version. sets[k] is A_k for stage k (lengths must match
  // StageLengths(T + 1, stage_length)); a single set is used for every stage
  // of its length. INVALID_ARGUMENT on mismatched lengths or action counts.
  static absl::StatusOr<ScapSolution> SolveHard(
      const Automaton& automaton, int stage_length,
      absl::Span<const AdmissibleSet* const> sets,
      WorkBudget* budget = nullptr);

  // Soft version with K = BDM under (table, config). betas has one entry
  // per stage or a single one for all, each finite and >= 0.
  // INVALID_ARGUMENT also for an invalid config or a table alphabet smaller
  // than the number of actions.
  static absl::StatusOr<ScapSolution> SolveSoft(
      const Automaton& automaton, int stage_length,
      std::shared_ptr<const CtmTable> table, BdmConfig config,
      absl::Span<const double> betas, WorkBudget* budget = nullptr);
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_SCAP_H_

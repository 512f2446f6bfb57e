// Finite-horizon dynamic programming (Algorithm 1, step 1).
//
// V_{T+1}(s) = 0, Q_t(s, a) = r_t(s, a) + V_{t+1}(f_t(s, a)),
// V_t(s) = max_a Q_t(s, a), and the optimal action sets
// Pi(t, s) = {a : Q_t(s, a) >= V_t(s) - tol(V_t(s))} with
// tol(v) = tolerance * max(1, |v|): actions within a relative (for large
// values) or absolute (for values below 1) tolerance of the best are optimal,
// so that sums of rewards that differ only by rounding tie.
//
// Memory-lean: stores V ((T + 2) * |S| doubles) and Pi as one 64-bit action
// mask per (t, s); Q is recomputed on demand.
//
// DpSolution is immutable after Solve(); safe to share across threads (the
// server may cache one per automaton).
#ifndef KPLAN_CORE_PLANNING_DYNAMIC_PROGRAMMING_H_
#define KPLAN_CORE_PLANNING_DYNAMIC_PROGRAMMING_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/automaton/automaton.h"
#include "core/budget/work_budget.h"

namespace kplan {

struct DpOptions {
  double tolerance = 1e-9;  // see tol(v) above; must be in [0, 1)
};

class DpSolution {
 public:
  // Bytes Solve() allocates for an automaton of this shape.
  static int64_t BytesFor(int num_states, int horizon) {
    return (int64_t{horizon} + 2) * num_states * 8 +
           (int64_t{horizon} + 1) * num_states * 8;
  }

  // INVALID_ARGUMENT if options.tolerance is outside [0, 1). `budget` (may
  // be null) is charged BytesFor() first and polled as layers are solved;
  // its stop status is returned.
  static absl::StatusOr<DpSolution> Solve(const Automaton& automaton,
                                          DpOptions options = {},
                                          WorkBudget* budget = nullptr);

  int horizon() const { return horizon_; }
  int num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }
  double tolerance() const { return tolerance_; }

  // V_t(s). REQUIRES: 0 <= t <= horizon() + 1, s < num_states().
  double Value(int t, StateId s) const {
    return values_[static_cast<size_t>(t) * num_states_ + s];
  }
  // Q_t(s, a). REQUIRES: automaton is the one solved, 0 <= t <= horizon().
  double Q(const Automaton& automaton, int t, StateId s, ActionId a) const {
    return automaton.Reward(t, s, a) + Value(t + 1, automaton.Next(t, s, a));
  }
  // Pi(t, s) as a mask: bit a set iff a is optimal.
  // REQUIRES: 0 <= t <= horizon(), s < num_states().
  uint64_t OptimalMask(int t, StateId s) const {
    return masks_[static_cast<size_t>(t) * num_states_ + s];
  }
  bool IsOptimal(int t, StateId s, ActionId a) const {
    return (OptimalMask(t, s) >> a) & 1;
  }
  size_t bytes() const {
    return values_.capacity() * sizeof(double) +
           masks_.capacity() * sizeof(uint64_t);
  }

 private:
  DpSolution() = default;

  int horizon_ = 0;
  int num_states_ = 0;
  int num_actions_ = 0;
  double tolerance_ = 0;
  std::vector<double> values_;   // [t][s], t = 0..T+1
  std::vector<uint64_t> masks_;  // [t][s], t = 0..T
};

// Number of optimal action sequences (a_0..a_T, all in Pi) from a state.
struct OptimalSequenceCount {
  // Exact, saturating at UINT64_MAX (the paper's 60 x 60 room has ~10^34).
  uint64_t count = 0;
  // log2 of the count to double precision, at any size.
  double log2 = 0;
};
// REQUIRES: dp was solved for automaton.
OptimalSequenceCount CountOptimalSequences(const Automaton& automaton,
                                           const DpSolution& dp, StateId start);

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_DYNAMIC_PROGRAMMING_H_

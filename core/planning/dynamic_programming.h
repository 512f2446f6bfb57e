// Finite-horizon dynamic programming (Algorithm 1, step 1).
//
// V_{T+1}(s) = 0, Q_t(s, a) = r_t(s, a) + V_{t+1}(f_t(s, a)),
// V_t(s) = max_a Q_t(s, a), and the optimal action sets
// Pi(t, s) = {a : Q_t(s, a) >= V_t(s) - tol(V_t(s))} with
// tol(v) = tolerance * max(1, |v|): actions within a relative (for large
// values) or absolute (for values below 1) tolerance of the best are optimal,
// so that sums of rewards that differ only by rounding tie.
//
// Memory-lean: Pi is one action mask per (t, s) in the narrowest of 8, 16,
// 32 or 64 bits that holds |A| (1 byte for a 4-connected grid); V is kept
// for every t ((T + 2) * |S| doubles) or, with keep_all_values = false, as
// the two rolling layers the recursion needs (V_0 and V_1: 2 * |S| doubles),
// which is all COPS and SolveOptimal read. Q is recomputed on demand.
//
// DpSolution is immutable after Solve(); safe to share across threads (the
// server may cache one per automaton).
#ifndef KPLAN_CORE_PLANNING_DYNAMIC_PROGRAMMING_H_
#define KPLAN_CORE_PLANNING_DYNAMIC_PROGRAMMING_H_

#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

#include "absl/status/statusor.h"
#include "core/automaton/automaton.h"
#include "core/budget/work_budget.h"

namespace kplan {

struct DpOptions {
  double tolerance = 1e-9;  // see tol(v) above; must be in [0, 1)
  // false keeps V_0 only (Value(t, s) then REQUIRES t == 0): enough for COPS
  // and SolveOptimal, not for the R - beta K search, which reads V_t at every
  // step. Saves T * |S| * 8 bytes.
  bool keep_all_values = true;
};

class DpSolution {
 public:
  // Bytes Solve() allocates (and bytes() then reports) for an automaton of
  // this shape with this DpOptions::keep_all_values.
  static int64_t BytesFor(int num_states, int horizon, int num_actions,
                          bool keep_all_values) {
    const int64_t layers = keep_all_values ? int64_t{horizon} + 2 : 2;
    const int64_t width = MaskBytes(num_actions);
    return layers * num_states * int64_t{sizeof(double)} +
           (int64_t{horizon} + 1) * num_states * width + kMaskWord - width;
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
  // Whether V_t is kept for every t (DpOptions::keep_all_values).
  bool has_all_values() const { return has_all_values_; }

  // V_t(s). REQUIRES: 0 <= t <= horizon() + 1 if has_all_values(), else
  // t == 0; s < num_states().
  double Value(int t, StateId s) const {
    return values_[static_cast<size_t>(t) * num_states_ + s];
  }
  // Q_t(s, a). REQUIRES: automaton is the one solved, 0 <= t <= horizon(),
  // has_all_values().
  double Q(const Automaton& automaton, int t, StateId s, ActionId a) const {
    return automaton.Reward(t, s, a) + Value(t + 1, automaton.Next(t, s, a));
  }
  // Pi(t, s) as a mask: bit a set iff a is optimal.
  // REQUIRES: 0 <= t <= horizon(), s < num_states().
  // One unaligned 8-byte load and an AND, whatever the width: no branch on
  // the hot path of PlanSearch (masks_ is padded so the load stays inside).
  uint64_t OptimalMask(int t, StateId s) const {
    static_assert(std::endian::native == std::endian::little,
                  "the masks are read as little-endian words");
    const size_t i = static_cast<size_t>(t) * num_states_ + s;
    uint64_t word;
    std::memcpy(&word, masks_.data() + (i << mask_shift_), sizeof(word));
    return word & entry_mask_;
  }
  bool IsOptimal(int t, StateId s, ActionId a) const {
    return (OptimalMask(t, s) >> a) & 1;
  }
  size_t bytes() const {
    return values_.capacity() * sizeof(double) + masks_.capacity();
  }

 private:
  static constexpr int kMaskWord = sizeof(uint64_t);
  // Bytes of one mask: the narrowest of 1, 2, 4, 8 that holds the actions.
  static constexpr int MaskBytes(int num_actions) {
    return num_actions <= 8    ? 1
           : num_actions <= 16 ? 2
           : num_actions <= 32 ? 4
                               : 8;
  }

  DpSolution() = default;
  template <typename Mask>
  absl::Status SolveLayers(const Automaton& automaton, double tolerance,
                           WorkBudget* budget);

  int horizon_ = 0;
  int num_states_ = 0;
  int num_actions_ = 0;
  double tolerance_ = 0;
  bool has_all_values_ = true;
  int mask_shift_ = 0;          // log2 of MaskBytes(num_actions_)
  uint64_t entry_mask_ = 0;     // the low 8 << mask_shift_ bits
  std::vector<double> values_;  // [t][s], t = 0..T+1, or t = 0, 1 (rolling)
  // [t][s], t = 0..T, MaskBytes each, little-endian, then kMaskWord -
  // MaskBytes bytes of padding for OptimalMask's 8-byte load.
  std::vector<uint8_t> masks_;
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

// Simulator: runs one complete Turing machine on a blank tape.
//
// The tape is a fixed buffer of 2 * step_limit + 3 cells (and a word of slack)
// allocated once, so a run never allocates and never needs bounds checks: in
// step_limit steps the head cannot leave it. Only the visited cells are cleared
// between runs.
//
// Optional non-halting filters stop a run early when the machine provably
// never halts; they change no outcome (the tests compare them with plain
// simulation up to the step limit):
//  * start escapee (checked before the first step, which rejects about 40%
//    of uniformly drawn machines at almost no cost): the chain of
//    blank-reading entries from the start state moves one way through a
//    cycle of states, so the machine runs over blank tape forever;
//  * unreachable halt: no halting entry is reachable from the start state in
//    the machine's state graph;
//  * escapee: the same as the start escapee from a fresh cell beyond the
//    visited segment later in the run;
//  * cycles and translated cycles (see cycle_detector.h).
//
// Not thread-safe: one Simulator per thread.
#ifndef KPLAN_CORE_CTM_SIMULATOR_H_
#define KPLAN_CORE_CTM_SIMULATOR_H_

#include <cstdint>
#include <vector>

#include "absl/types/span.h"
#include "core/complexity/symbols.h"
#include "core/ctm/cycle_detector.h"
#include "core/ctm/machine.h"

namespace kplan::ctm {

class Simulator {
 public:
  struct Result {
    bool halted = false;
    uint64_t steps = 0;  // transitions executed, the halting one included
    // Visited tape segment after the halting write; valid until the next
    // Run(). Empty unless halted.
    absl::Span<const Symbol> output;
  };

  // REQUIRES: step_limit >= 1.
  Simulator(const MachineSpace& space, uint64_t step_limit,
            bool use_filters = true);

  // A machine halts if it executes a halting entry within step_limit
  // transitions. `table` holds space.entries() entries, row-major by state.
  Result Run(const TransitionTable& table);

  // Steps executed by all runs so far (for throughput figures).
  uint64_t total_steps() const { return total_steps_; }

 private:
  // Steps run before the filters start: most halting machines halt sooner,
  // and a run this short costs less than analyzing the machine.
  static constexpr uint64_t kPlainSteps = 8;

  // Whether entering `row` on a blank cell starts a chain of blank-reading
  // entries that all move `dir` (+1 / -1) through a cycle of states.
  bool BlankChainEscapes(const Transition* entries, uint32_t row,
                         int dir) const;

  // False if no halting entry is reachable from the start state.
  bool HaltReachable(const Transition* entries) const;

  // Whether a machine entering `row` on a fresh cell past the right (dir +1)
  // or left (-1) edge never comes back; computed once per state and run.
  bool Escapes(const Transition* entries, uint32_t row, int dir) {
    const int side = dir > 0 ? 1 : 0;
    const uint32_t bit = 1u << state_of_row_[row];
    if ((escape_known_[side] & bit) == 0) {
      escape_known_[side] |= bit;
      if (BlankChainEscapes(entries, row, dir)) escape_[side] |= bit;
    }
    return (escape_[side] & bit) != 0;
  }

  MachineSpace space_;
  uint64_t step_limit_;
  bool use_filters_;
  std::vector<Symbol> tape_;
  int64_t center_;
  int64_t last_lo_;
  int64_t last_hi_;
  uint64_t total_steps_ = 0;
  CycleDetector cycles_;
  uint8_t state_of_row_[kMaxEntries];  // row / symbols, without dividing
  // Per side (0 left, 1 right), bit per state: escape computed / escapes.
  uint32_t escape_known_[2] = {0, 0};
  uint32_t escape_[2] = {0, 0};
};

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_SIMULATOR_H_

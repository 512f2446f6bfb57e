// Simulator: runs one complete Turing machine on a blank tape.
//
// The tape is a fixed buffer of 2 * step_limit + 3 cells allocated once, so a
// run never allocates and never needs bounds checks: in step_limit steps the
// head cannot leave it. Only the visited cells are cleared between runs.
//
// Optional non-halting filters stop a run early when the machine provably
// never halts; they change no outcome (the tests compare them with plain
// simulation up to the step limit):
//  * unreachable halt: no halting entry is reachable from the start state in
//    the machine's state graph;
//  * escapee: the head stands on a fresh cell beyond the visited segment and
//    the chain of blank-reading entries keeps moving outward through a cycle
//    of states, so it runs over blank tape forever;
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
  static constexpr uint64_t kPlainSteps = 16;

  // Fills escape_left_/escape_right_ for `table`; false if no halting entry
  // is reachable from the start state.
  bool Analyze(const TransitionTable& table);

  MachineSpace space_;
  uint64_t step_limit_;
  bool use_filters_;
  std::vector<Symbol> tape_;
  int64_t center_;
  int64_t last_lo_;
  int64_t last_hi_;
  uint64_t total_steps_ = 0;
  CycleDetector cycles_;
  // escape_*_[row]: a machine entering state row/m on a fresh cell beyond
  // that edge never comes back.
  uint8_t state_of_row_[kMaxEntries];  // row / symbols, without dividing
  bool escape_left_[kMaxEntries];
  bool escape_right_[kMaxEntries];
};

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_SIMULATOR_H_

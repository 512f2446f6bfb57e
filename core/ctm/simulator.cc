#include "core/ctm/simulator.h"

#include <algorithm>
#include <cstring>

#include "absl/base/optimization.h"

namespace kplan::ctm {

Simulator::Simulator(const MachineSpace& space, uint64_t step_limit,
                     bool use_filters)
    : space_(space), step_limit_(step_limit), use_filters_(use_filters) {
  tape_.assign(2 * step_limit_ + 3 + 8, 0);
  center_ = static_cast<int64_t>(step_limit_) + 1;
  last_lo_ = last_hi_ = center_;
  for (int row = 0; row < kMaxEntries; ++row) {
    state_of_row_[row] = static_cast<uint8_t>(row / space_.symbols());
  }
}

bool Simulator::BlankChainEscapes(const Transition* entries, uint32_t row,
                                  int dir) const {
  // n blank-reading entries in a row that all move `dir` visit n + 1 states,
  // so one repeats and the chain loops forever. Branch-free: the outcome is
  // close to a coin flip, so an early exit would mostly mispredict.
  bool escapes = true;
  for (int k = 0; k < space_.states(); ++k) {
    const Transition t = entries[row];
    escapes &= t.move == dir;
    row = t.next_row;
  }
  return escapes;
}

bool Simulator::HaltReachable(const Transition* entries) const {
  const int n = space_.states();
  const int m = space_.symbols();
  uint32_t successors[kMaxStates];
  uint32_t halts = 0;
  for (int q = 0; q < n; ++q) {
    uint32_t mask = 0;
    for (int a = 0; a < m; ++a) {
      const Transition t = entries[q * m + a];
      const uint32_t moves = t.move != 0;
      mask |= moves << state_of_row_[t.next_row];
      halts |= (moves ^ 1) << q;
    }
    successors[q] = mask;
  }
  // States reachable from the start state: n - 1 rounds reach them all.
  uint32_t reach = 1;
  for (int round = 1; round < n; ++round) {
    uint32_t next = reach;
    for (int q = 0; q < n; ++q) {
      next |= successors[q] & (0u - ((reach >> q) & 1u));
    }
    reach = next;
  }
  return (reach & halts) != 0;
}

Simulator::Result Simulator::Run(const TransitionTable& table) {
  Result result;
  const Transition* entries = table.data();
  if (use_filters_ && entries[0].move != 0 &&
      BlankChainEscapes(entries, 0, entries[0].move)) {
    // Never touches the tape: what the previous run left stays to clear.
    return result;
  }
  // Clear what the previous run visited.
  Symbol* tape = tape_.data();
  // Word stores: the segment is mostly a few cells, shorter than the set-up
  // of a memset call. The tape has a word of slack past its end for this.
  for (int64_t word = last_lo_ & ~int64_t{7}; word <= last_hi_; word += 8) {
    const uint64_t zero = 0;
    std::memcpy(tape + word, &zero, sizeof(zero));
  }
  int64_t pos = center_, lo = center_, hi = center_;
  uint32_t row = 0;
  uint32_t symbol = 0;  // tape[pos]
  uint64_t steps = 0;
  const uint64_t limit = step_limit_;
  // Most halting machines halt within a few steps: run those plainly and
  // analyze only the machines still running.
  const uint64_t plain_limit =
      use_filters_ ? std::min(limit, kPlainSteps) : limit;
  bool halted = false;
  while (steps < plain_limit) {
    const Transition t = entries[row + symbol];
    // Both neighbours are loaded before the move is known, so the next
    // symbol is a select rather than a load that waits for the entry.
    const Symbol left = tape[pos - 1], right = tape[pos + 1];
    tape[pos] = t.write;
    ++steps;
    if (t.move == 0) {
      halted = true;
      break;
    }
    pos += t.move;
    symbol = t.move > 0 ? right : left;
    row = t.next_row;
    lo = std::min(lo, pos);
    hi = std::max(hi, pos);
  }
  if (!halted && steps < limit && HaltReachable(entries)) {
    escape_known_[0] = escape_known_[1] = 0;
    escape_[0] = escape_[1] = 0;
    cycles_.Begin(steps, pos);
    CycleDetector::Hot hot = cycles_.hot();
    while (steps < limit) {
      const Transition t = entries[row + symbol];
      const Symbol left = tape[pos - 1], right = tape[pos + 1];
      tape[pos] = t.write;
      ++steps;
      if (t.move == 0) {
        halted = true;
        break;
      }
      pos += t.move;
      symbol = t.move > 0 ? right : left;
      row = t.next_row;
      int edge = 0;
      if (pos > hi) {
        hi = pos;
        if (Escapes(entries, row, 1)) break;
        edge = 1;
      } else if (pos < lo) {
        lo = pos;
        if (Escapes(entries, row, -1)) break;
        edge = -1;
      }
      CycleDetector::Step(hot, pos);
      if (ABSL_PREDICT_FALSE(
              CycleDetector::NeedsEvent(hot, pos, steps, edge))) {
        CycleDetector::Hot copy = hot;
        const bool never_halts =
            cycles_.Event(copy, tape, pos, row, lo, hi, steps, edge);
        hot = copy;
        if (never_halts) break;
      }
    }
  }
  last_lo_ = lo;
  last_hi_ = hi;
  total_steps_ += steps;
  result.steps = steps;
  result.halted = halted;
  if (halted) {
    result.output =
        absl::MakeConstSpan(tape + lo, static_cast<size_t>(hi - lo + 1));
  }
  return result;
}

}  // namespace kplan::ctm

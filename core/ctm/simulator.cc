#include "core/ctm/simulator.h"

#include <algorithm>

namespace kplan::ctm {

Simulator::Simulator(const MachineSpace& space, uint64_t step_limit,
                     bool use_filters)
    : space_(space), step_limit_(step_limit), use_filters_(use_filters) {
  tape_.assign(2 * step_limit_ + 3, 0);
  center_ = static_cast<int64_t>(step_limit_) + 1;
  last_lo_ = last_hi_ = center_;
  std::fill(std::begin(escape_left_), std::end(escape_left_), false);
  std::fill(std::begin(escape_right_), std::end(escape_right_), false);
  for (int row = 0; row < kMaxEntries; ++row) {
    state_of_row_[row] = static_cast<uint8_t>(row / space_.symbols());
  }
}

bool Simulator::Analyze(const TransitionTable& table) {
  const int n = space_.states();
  const int m = space_.symbols();
  // Bit q of `halts`: a halting entry is reachable from state q in the state
  // graph. Fixed point over successor masks (n <= kMaxStates passes).
  uint32_t successors[kMaxStates];
  uint32_t halts = 0;
  for (int q = 0; q < n; ++q) {
    uint32_t mask = 0;
    for (int a = 0; a < m; ++a) {
      const Transition& t = table[q * m + a];
      if (t.move == 0) {
        halts |= 1u << q;
      } else {
        mask |= 1u << state_of_row_[t.next_row];
      }
    }
    successors[q] = mask;
  }
  for (uint32_t before = 0; before != halts;) {
    before = halts;
    for (int q = 0; q < n; ++q) {
      if (successors[q] & halts) halts |= 1u << q;
    }
  }
  if ((halts & 1u) == 0) return false;
  // Escapees: follow blank-reading entries from each state while they keep
  // moving in one direction; a repeated state means the run never returns.
  for (int dir = -1; dir <= 1; dir += 2) {
    bool* escape = dir < 0 ? escape_left_ : escape_right_;
    for (int q0 = 0; q0 < n; ++q0) {
      uint32_t seen = 0;
      uint32_t row = q0 * m;
      bool escapes = false;
      while (true) {
        const uint32_t bit = 1u << state_of_row_[row];
        if (seen & bit) {
          escapes = true;
          break;
        }
        seen |= bit;
        const Transition& t = table[row];
        if (t.move != dir) break;
        row = t.next_row;
      }
      escape[q0 * m] = escapes;
    }
  }
  return true;
}

Simulator::Result Simulator::Run(const TransitionTable& table) {
  // Clear what the previous run visited.
  std::fill(tape_.begin() + last_lo_, tape_.begin() + last_hi_ + 1, 0);
  Result result;
  Symbol* tape = tape_.data();
  const Transition* entries = table.data();
  int64_t pos = center_, lo = center_, hi = center_;
  uint32_t row = 0;
  uint64_t steps = 0;
  const uint64_t limit = step_limit_;
  // Most halting machines halt within a few steps: run those plainly and
  // analyze only the machines still running.
  const uint64_t plain_limit =
      use_filters_ ? std::min(limit, kPlainSteps) : limit;
  bool halted = false;
  while (steps < plain_limit) {
    const Transition t = entries[row + tape[pos]];
    tape[pos] = t.write;
    ++steps;
    if (t.move == 0) {
      halted = true;
      break;
    }
    pos += t.move;
    row = t.next_row;
    lo = std::min(lo, pos);
    hi = std::max(hi, pos);
  }
  if (!halted && steps < limit && Analyze(table)) {
    cycles_.Begin(steps, pos);
    while (steps < limit) {
      const Transition t = entries[row + tape[pos]];
      tape[pos] = t.write;
      ++steps;
      if (t.move == 0) {
        halted = true;
        break;
      }
      pos += t.move;
      row = t.next_row;
      int edge = 0;
      if (pos > hi) {
        hi = pos;
        if (escape_right_[row]) break;
        edge = 1;
      } else if (pos < lo) {
        lo = pos;
        if (escape_left_[row]) break;
        edge = -1;
      }
      if (cycles_.Check(tape, pos, row, lo, hi, steps, edge)) break;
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

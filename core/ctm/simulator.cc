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
}

bool Simulator::Analyze(const TransitionTable& table) {
  const int n = space_.states();
  const int m = space_.symbols();
  // States from which a halting entry is reachable: fixed point over the
  // state graph (n <= kMaxStates, so n passes suffice).
  bool can_halt[kMaxStates] = {};
  for (int q = 0; q < n; ++q) {
    for (int a = 0; a < m; ++a) {
      if (table[q * m + a].move == 0) can_halt[q] = true;
    }
  }
  for (int pass = 0; pass < n; ++pass) {
    for (int q = 0; q < n; ++q) {
      if (can_halt[q]) continue;
      for (int a = 0; a < m; ++a) {
        const Transition& t = table[q * m + a];
        if (can_halt[t.next_row / m]) {
          can_halt[q] = true;
          break;
        }
      }
    }
  }
  if (!can_halt[0]) return false;
  // Escapees: follow blank-reading entries from each state while they keep
  // moving in one direction; a repeated state means the run never returns.
  for (int dir = -1; dir <= 1; dir += 2) {
    bool* escape = dir < 0 ? escape_left_ : escape_right_;
    for (int q0 = 0; q0 < n; ++q0) {
      bool seen[kMaxStates] = {};
      int q = q0;
      bool escapes = false;
      while (true) {
        if (seen[q]) {
          escapes = true;
          break;
        }
        seen[q] = true;
        const Transition& t = table[q * m];
        if (t.move != dir) break;
        q = t.next_row / m;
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
  const bool* escape_left = escape_left_;
  const bool* escape_right = escape_right_;
  static constexpr bool kNever[kMaxEntries] = {};
  if (use_filters_) {
    if (!Analyze(table)) {
      last_lo_ = last_hi_ = center_;
      return result;
    }
  } else {
    escape_left = escape_right = kNever;
  }
  Symbol* tape = tape_.data();
  const Transition* entries = table.data();
  int64_t pos = center_, lo = center_, hi = center_;
  uint32_t row = 0;
  uint64_t steps = 0;
  const uint64_t limit = step_limit_;
  while (steps < limit) {
    const Transition t = entries[row + tape[pos]];
    tape[pos] = t.write;
    ++steps;
    if (t.move == 0) {
      result.halted = true;
      break;
    }
    pos += t.move;
    row = t.next_row;
    if (pos > hi) {
      hi = pos;
      if (escape_right[row]) break;
    } else if (pos < lo) {
      lo = pos;
      if (escape_left[row]) break;
    }
  }
  last_lo_ = lo;
  last_hi_ = hi;
  total_steps_ += steps;
  result.steps = steps;
  if (result.halted) {
    result.output = absl::MakeConstSpan(tape + lo, static_cast<size_t>(hi - lo + 1));
  }
  return result;
}

}  // namespace kplan::ctm

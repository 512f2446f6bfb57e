// A deliberately plain reference for the CTM engine: every machine of an
// (n, m) space, one by one, on its own tape, no reductions, no filters. It
// shares no code with core/ctm so the engine is checked against an
// independent reading of the machine convention.
#ifndef KPLAN_TESTS_CTM_REFERENCE_ENUMERATION_H_
#define KPLAN_TESTS_CTM_REFERENCE_ENUMERATION_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace kplan::ctm::testing {

struct ReferenceCounts {
  uint64_t machines = 0;
  uint64_t halting = 0;
  std::map<std::string, uint64_t> outputs;  // digit string -> machines
};

inline ReferenceCounts EnumerateAllMachines(int n, int m, int step_limit) {
  const int entries = n * m;
  const int choices = 2 * n * m + m;
  struct Entry {
    int write, move, next;  // move 0: halt
  };
  // Choice c: c < m halts writing c; else (c - m) = write + m * (dir + 2 *
  // next).
  std::vector<Entry> decode(choices);
  for (int c = 0; c < choices; ++c) {
    if (c < m) {
      decode[c] = {c, 0, 0};
    } else {
      const int r = c - m;
      decode[c] = {r % m, (r / m) % 2 == 0 ? -1 : 1, r / (2 * m)};
    }
  }
  ReferenceCounts out;
  std::vector<int> digits(entries, 0);
  std::vector<int> tape(2 * step_limit + 3);
  while (true) {
    ++out.machines;
    std::fill(tape.begin(), tape.end(), 0);
    int pos = step_limit + 1, lo = pos, hi = pos, state = 0;
    bool halted = false;
    for (int step = 1; step <= step_limit; ++step) {
      const Entry& e = decode[digits[state * m + tape[pos]]];
      tape[pos] = e.write;
      if (e.move == 0) {
        halted = true;
        break;
      }
      pos += e.move;
      lo = std::min(lo, pos);
      hi = std::max(hi, pos);
      state = e.next;
    }
    if (halted) {
      ++out.halting;
      std::string s;
      for (int i = lo; i <= hi; ++i)
        s.push_back(static_cast<char>('0' + tape[i]));
      ++out.outputs[s];
    }
    int k = 0;
    while (k < entries && ++digits[k] == choices) digits[k++] = 0;
    if (k == entries) break;
  }
  return out;
}

}  // namespace kplan::ctm::testing

#endif  // KPLAN_TESTS_CTM_REFERENCE_ENUMERATION_H_

// CycleDetector: proves that a deterministic stretch of a run never halts.
//
// Fed the configuration after every step of a stretch in which every entry
// read is known (a whole run of a complete machine, or a run of a partial
// machine between two branchings), it reports when
//  * the configuration (state, head, visited segment) repeats a snapshot
//    taken earlier in the stretch: a cycle; or
//  * the head reaches a fresh cell beyond an edge in the same state as at an
//    earlier such record, and the cells it read since that record, shifted,
//    equal those it read then: the stretch repeats itself shifted forever
//    (a translated cycler), since beyond the edge the tape is blank.
// Either way the machine can only re-read entries already used in the
// stretch, none of which halts. Snapshots are taken at doubling step counts
// (Brent's trick), so a cycle is caught within about twice its onset plus
// period, at O(1) amortized cost per step.
//
// Not thread-safe; one per simulator.
#ifndef KPLAN_CORE_CTM_CYCLE_DETECTOR_H_
#define KPLAN_CORE_CTM_CYCLE_DETECTOR_H_

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/complexity/symbols.h"

namespace kplan::ctm {

class CycleDetector {
 public:
  // Starts a stretch at step count `steps` with the head at `pos`.
  void Begin(uint64_t steps, int64_t pos) {
    begin_ = steps;
    reach_left_ = reach_right_ = pos;
    right_.valid = left_.valid = false;
    right_.next = left_.next = 8;
    cycle_next_ = 16;
    cycle_pos_ = -1;
  }

  // Call after each step that moved the head to `pos` in state row `row`;
  // [lo, hi] is the visited segment, `edge` is +1 / -1 if pos is a fresh
  // cell past the right / left edge, else 0. True: the run never halts.
  bool Check(const Symbol* tape, int64_t pos, uint32_t row, int64_t lo,
             int64_t hi, uint64_t steps, int edge) {
    reach_left_ = std::min(reach_left_, pos);
    reach_right_ = std::max(reach_right_, pos);
    const uint64_t local = steps - begin_;
    if (edge > 0) {
      if (Translated(right_, 1, tape, pos, row, reach_left_, lo, local)) {
        return true;
      }
      if (right_.valid && right_.pos == pos) reach_left_ = pos;
    } else if (edge < 0) {
      if (Translated(left_, -1, tape, pos, row, reach_right_, hi, local)) {
        return true;
      }
      if (left_.valid && left_.pos == pos) reach_right_ = pos;
    } else if (pos == cycle_pos_ && row == cycle_row_ && lo == cycle_lo_ &&
               hi == cycle_hi_ &&
               std::equal(cycle_cells_.begin(), cycle_cells_.end(),
                          tape + lo)) {
      return true;
    }
    if (local == cycle_next_) {
      cycle_next_ *= 2;
      cycle_pos_ = pos;
      cycle_row_ = row;
      cycle_lo_ = lo;
      cycle_hi_ = hi;
      cycle_cells_.assign(tape + lo, tape + hi + 1);
    }
    return false;
  }

 private:
  // Snapshot at a record (head on a fresh cell past one edge).
  struct Record {
    bool valid = false;
    uint32_t row = 0;
    int64_t pos = 0;
    int64_t far = 0;            // the other edge of the visited segment
    uint64_t next = 0;          // local step count of the next snapshot
    std::vector<Symbol> cells;  // tape from pos back to far, then
  };

  // `reach`: how far back towards the other edge the head went since the
  // snapshot. Takes a new snapshot when due.
  bool Translated(Record& rec, int dir, const Symbol* tape, int64_t pos,
                  uint32_t row, int64_t reach, int64_t far, uint64_t local) {
    if (rec.valid && rec.row == row) {
      const int64_t depth = (rec.pos - reach) * dir;
      if (depth <= static_cast<int64_t>(rec.cells.size()) - 1) {
        const int64_t shift = pos - rec.pos;
        bool same = true;
        for (int64_t k = 0; k <= depth && same; ++k) {
          same = rec.cells[k] == tape[rec.pos - dir * k + shift];
        }
        if (same) return true;
      }
    }
    if (local >= rec.next) {
      rec.valid = true;
      rec.row = row;
      rec.pos = pos;
      rec.far = far;
      rec.next = 2 * local;
      const int64_t n = (pos - far) * dir + 1;
      rec.cells.resize(n);
      for (int64_t k = 0; k < n; ++k) rec.cells[k] = tape[pos - dir * k];
    }
    return false;
  }

  uint64_t begin_ = 0;
  int64_t reach_left_ = 0, reach_right_ = 0;
  Record right_, left_;
  uint64_t cycle_next_ = 0;
  int64_t cycle_pos_ = -1, cycle_lo_ = 0, cycle_hi_ = 0;
  uint32_t cycle_row_ = 0;
  std::vector<Symbol> cycle_cells_;
};

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_CYCLE_DETECTOR_H_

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

#include "absl/base/attributes.h"
#include "absl/base/optimization.h"
#include "core/complexity/symbols.h"

namespace kplan::ctm {

class CycleDetector {
 public:
  // The state every step touches. A caller running its own step loop keeps
  // a copy in locals (stores to the tape may alias members, which would
  // keep them in memory) and calls Event() only for the steps that need it.
  struct Hot {
    int64_t reach_left = 0, reach_right = 0;  // head range since a record
    int64_t cycle_pos = -1;                   // head at the cycle snapshot
    uint64_t cycle_step = 0;                  // step count of the next one
  };

  // Starts a stretch at step count `steps` with the head at `pos`.
  void Begin(uint64_t steps, int64_t pos) {
    begin_ = steps;
    hot_.reach_left = hot_.reach_right = pos;
    right_.valid = left_.valid = false;
    right_.next = left_.next = 8;
    cycle_next_ = 16;
    hot_.cycle_pos = -1;
    hot_.cycle_step = begin_ + cycle_next_;
  }

  const Hot& hot() const { return hot_; }

  // Call after each step that moved the head to `pos` in state row `row`;
  // [lo, hi] is the visited segment, `edge` is +1 / -1 if pos is a fresh
  // cell past the right / left edge, else 0. True: the run never halts.
  bool Check(const Symbol* tape, int64_t pos, uint32_t row, int64_t lo,
             int64_t hi, uint64_t steps, int edge) {
    Step(hot_, pos);
    if (ABSL_PREDICT_TRUE(!NeedsEvent(hot_, pos, steps, edge))) return false;
    return CheckEvent(tape, pos, row, lo, hi, steps - begin_, edge);
  }

  // Check() split for a caller's own loop over a copy `hot` of hot(): after
  // each step call Step(), and Event() if NeedsEvent(); both as Check().
  static void Step(Hot& hot, int64_t pos) {
    hot.reach_left = std::min(hot.reach_left, pos);
    hot.reach_right = std::max(hot.reach_right, pos);
  }
  static bool NeedsEvent(const Hot& hot, int64_t pos, uint64_t steps,
                         int edge) {
    return edge != 0 || pos == hot.cycle_pos || steps == hot.cycle_step;
  }
  bool Event(Hot& hot, const Symbol* tape, int64_t pos, uint32_t row,
             int64_t lo, int64_t hi, uint64_t steps, int edge) {
    hot_ = hot;
    const bool never_halts =
        CheckEvent(tape, pos, row, lo, hi, steps - begin_, edge);
    hot = hot_;
    return never_halts;
  }

 private:
  ABSL_ATTRIBUTE_NOINLINE bool CheckEvent(const Symbol* tape, int64_t pos,
                                          uint32_t row, int64_t lo, int64_t hi,
                                          uint64_t local, int edge) {
    if (edge > 0) {
      if (Translated(right_, 1, tape, pos, row, hot_.reach_left, lo, local)) {
        return true;
      }
      if (right_.valid && right_.pos == pos) hot_.reach_left = pos;
    } else if (edge < 0) {
      if (Translated(left_, -1, tape, pos, row, hot_.reach_right, hi, local)) {
        return true;
      }
      if (left_.valid && left_.pos == pos) hot_.reach_right = pos;
    } else if (pos == hot_.cycle_pos && row == cycle_row_ && lo == cycle_lo_ &&
               hi == cycle_hi_ &&
               std::equal(cycle_cells_.begin(), cycle_cells_.end(),
                          tape + lo)) {
      return true;
    }
    if (local == cycle_next_) {
      cycle_next_ *= 2;
      hot_.cycle_step = begin_ + cycle_next_;
      hot_.cycle_pos = pos;
      cycle_row_ = row;
      cycle_lo_ = lo;
      cycle_hi_ = hi;
      cycle_cells_.assign(tape + lo, tape + hi + 1);
    }
    return false;
  }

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
  Hot hot_;
  Record right_, left_;
  uint64_t cycle_next_ = 0;  // local step count of the next cycle snapshot
  int64_t cycle_lo_ = 0, cycle_hi_ = 0;
  uint32_t cycle_row_ = 0;
  std::vector<Symbol> cycle_cells_;
};

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_CYCLE_DETECTOR_H_

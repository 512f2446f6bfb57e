// StageClasses: every normalized sequence (class) of one stage length l over
// m actions, with its BDM, sorted by BDM once.
//
// BDM is invariant under relabeling the symbols, so the sequences of A^l
// with K <= L are exactly the labelings (injective maps of the class's d
// labels to actions: m! / (m - d)! of them) of the classes with K <= L. This
// makes SCAP's admissible sets A_k and the soft version's increasing-K scan
// cheap for any limit.
//
// Sequences are packed 4 bits per symbol, the first symbol in the highest
// used nibble, so numeric order of codes is lexicographic order.
//
// Immutable after Create(); safe to share across threads (the server caches
// one per (table, BDM config, m, l)).
#ifndef KPLAN_CORE_PLANNING_STAGE_CLASSES_H_
#define KPLAN_CORE_PLANNING_STAGE_CLASSES_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/budget/work_budget.h"
#include "core/complexity/bdm.h"

namespace kplan {

using SequenceCode = uint64_t;

// Symbol `i` of a code of `length` symbols.
inline int CodeSymbol(SequenceCode code, int length, int i) {
  return static_cast<int>((code >> (4 * (length - 1 - i))) & 0xF);
}

class StageClasses {
 public:
  static constexpr int kMaxLength = 16;

  // Default cap on the classes of one table.
  static constexpr int64_t kDefaultMaxClasses = int64_t{1} << 25;
  // Bytes a table of `classes` classes holds, and its peak while built.
  static constexpr int64_t kBytesPerClass = 25;
  static constexpr int64_t kPeakBytesPerClass = 2 * 16 + kBytesPerClass;

  // Number of classes (restricted growth strings of `length` with at most
  // `num_actions` labels: sum over d of the Stirling numbers S(length, d)),
  // computed without enumerating them; saturates at INT64_MAX.
  // REQUIRES: 1 <= length <= kMaxLength, num_actions >= 1.
  static int64_t Count(int num_actions, int length);

  // INVALID_ARGUMENT unless 1 <= length <= kMaxLength and
  // 1 <= num_actions <= the estimator's alphabet; RESOURCE_EXHAUSTED beyond
  // max_classes classes (checked with Count() before any work). Sequences
  // with no BDM block get complexity 0. `budget` (may be null) is polled
  // during enumeration and sorting and charged the table's memory.
  static absl::StatusOr<StageClasses> Create(
      const BdmEstimator& estimator, int num_actions, int length,
      int64_t max_classes = kDefaultMaxClasses, WorkBudget* budget = nullptr);

  int length() const { return length_; }
  int num_actions() const { return num_actions_; }
  size_t size() const { return codes_.size(); }

  // Class i in increasing order of complexity (ties: lexicographic).
  SequenceCode code(size_t i) const { return codes_[i]; }
  double complexity(size_t i) const { return complexity_[i]; }
  int distinct(size_t i) const { return distinct_[i]; }
  // m! / (m - d)!: how many sequences class i stands for.
  uint64_t labelings(size_t i) const { return labelings_[distinct_[i]]; }

  // Number of classes with complexity <= limit (a prefix of the order).
  size_t ClassesAtMost(double limit) const;
  // Number of sequences of A^l with complexity <= limit.
  uint64_t SequencesAtMost(double limit) const;
  // m^l (saturating).
  uint64_t total_sequences() const { return total_; }
  // Smallest class complexity admitting at least `count` sequences (+inf if
  // there are fewer in all).
  double LimitForCount(uint64_t count) const;

  // Calls fn(code) for every labeling of class i, in lexicographic order.
  void ForEachLabeling(size_t i,
                       const std::function<void(SequenceCode)>& fn) const;

  size_t bytes() const;

 private:
  StageClasses() = default;

  int length_ = 0;
  int num_actions_ = 0;
  uint64_t total_ = 0;
  std::vector<SequenceCode> codes_;
  std::vector<double> complexity_;
  std::vector<uint8_t> distinct_;
  std::vector<uint64_t> cumulative_;  // sequences in classes 0..i
  uint64_t labelings_[17] = {};
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_STAGE_CLASSES_H_

// OutputCounts: how many halting machines produced each output string.
//
// Counts are kept per normalized class in dense arrays indexed by
// NormalizedIndex (a class's count is the sum over all its labelings), which
// is all a CTM table needs and is a few bytes per class. For validation an
// instance can also keep exact per-string counts: they are stored per orbit
// under relabelings that fix the blank 0 (machines map bijectively onto such
// relabelings, so all strings of an orbit share one count), keyed by the
// packed orbit representative. Outputs longer than max_length count towards
// halting but are not recorded.
//
// Not thread-safe: give each thread its own instance and Merge() them.
#ifndef KPLAN_CORE_CTM_OUTPUT_COUNTS_H_
#define KPLAN_CORE_CTM_OUTPUT_COUNTS_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/complexity/normalized_index.h"
#include "core/complexity/symbols.h"

namespace kplan::ctm {

class OutputCounts {
 public:
  // Longest output that can be recorded (4-bit symbols and a 4-bit length
  // in one 64-bit key).
  static constexpr int kMaxLength = 15;

  // INVALID_ARGUMENT for a bad alphabet or max_length outside 1..kMaxLength
  // (or too many classes for NormalizedIndex).
  static absl::StatusOr<OutputCounts> Create(int alphabet, int max_length,
                                             bool track_strings = false);

  int alphabet() const { return index_->alphabet(); }
  int max_length() const { return index_->max_length(); }
  const NormalizedIndex& index() const { return *index_; }
  const std::shared_ptr<const NormalizedIndex>& shared_index() const {
    return index_;
  }
  bool tracks_strings() const { return track_strings_; }

  // Machines accounted for (run, or completed analytically).
  uint64_t machines() const { return machines_; }
  // Of which halted within the step limit.
  uint64_t halting_machines() const { return halting_machines_; }
  // Denominator of the output distribution: halting machines, counted once
  // per recorded orientation (twice when mirror images are recorded).
  uint64_t halting_weight() const { return halting_weight_; }
  // Weight of halting outputs longer than max_length.
  uint64_t too_long_weight() const { return too_long_weight_; }

  void AddMachines(uint64_t n) { machines_ += n; }
  void AddHaltingMachines(uint64_t n) { halting_machines_ += n; }

  // Records `weight` halting machines with output s[0..length). With
  // `mirrored`, also records the reversed string (the output of the
  // machines with L and R swapped) with the same weight.
  void Record(const Symbol* s, int length, uint64_t weight, bool mirrored) {
    halting_weight_ += mirrored ? 2 * weight : weight;
    if (length > max_length()) {
      too_long_weight_ += mirrored ? 2 * weight : weight;
      return;
    }
    RecordOne(s, length, weight);
    if (mirrored) {
      Symbol reversed[kMaxLength];
      for (int i = 0; i < length; ++i) reversed[i] = s[length - 1 - i];
      RecordOne(reversed, length, weight);
    }
  }

  // Sum of the counts of all labelings of normalized string `index` of
  // `length`.
  uint64_t ClassCount(int length, uint32_t index) const {
    return class_counts_[length - 1][index];
  }
  // All class counts of `length`, indexed by NormalizedIndex.
  const std::vector<uint64_t>& class_counts(int length) const {
    return class_counts_[length - 1];
  }
  // Adds counts kept elsewhere (a checkpoint): per-length class counts of
  // this instance's shape and the totals they came with. REQUIRES:
  // class_counts has max_length() rows of the index's sizes.
  void AddCounts(const std::vector<std::vector<uint64_t>>& class_counts,
                 uint64_t machines, uint64_t halting_machines,
                 uint64_t halting_weight, uint64_t too_long_weight);

  // Exact count of one string. REQUIRES: tracks_strings(), 1 <= s.size() <=
  // max_length(), symbols < alphabet().
  uint64_t StringCount(absl::Span<const Symbol> s) const;
  // Number of strings in the orbit of s under relabelings fixing 0.
  uint64_t OrbitSize(absl::Span<const Symbol> s) const;

  // Back to no machines, keeping the arrays (no allocation).
  void Clear();

  // Adds another instance's counts. REQUIRES: same alphabet, max_length and
  // string tracking.
  void Merge(const OutputCounts& other);

 private:
  OutputCounts(std::shared_ptr<const NormalizedIndex> index,
               bool track_strings);

  void RecordOne(const Symbol* s, int length, uint64_t weight) {
    class_counts_[length - 1]
                 [index_->IndexOf(absl::MakeConstSpan(s, length))] += weight;
    if (track_strings_) orbit_counts_[OrbitKey(s, length)] += weight;
  }

  // Packs the representative of the orbit of s under relabelings that fix
  // 0: non-blank symbols renumbered 1, 2, ... in order of first appearance.
  static uint64_t OrbitKey(const Symbol* s, int length);

  std::shared_ptr<const NormalizedIndex> index_;
  bool track_strings_ = false;
  std::vector<std::vector<uint64_t>> class_counts_;  // [length-1][class]
  absl::flat_hash_map<uint64_t, uint64_t> orbit_counts_;
  uint64_t machines_ = 0;
  uint64_t halting_machines_ = 0;
  uint64_t halting_weight_ = 0;
  uint64_t too_long_weight_ = 0;
};

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_OUTPUT_COUNTS_H_

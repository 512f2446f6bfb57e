// CompletionBound: a tighter admissible BDM bound for search.
//
// IncrementalBdm::LowerBound(prefix, final_length) charges the blocks still
// to complete only the least CTM of any block, or the little that copies of
// earlier blocks cost. This bound, for the kIgnore and kRecursive
// partitions, also looks at the open block (the one being filled):
//  * if no completed block begins with the open block's symbols, the open
//    block will be a new distinct block, so it costs at least the least CTM
//    over every completion of its normalized prefix (a min over the
//    normalized-string tree, computed once per table), plus what the blocks
//    after it cost at least;
//  * otherwise it may be a copy, and the blocks still to complete cost at
//    least one new block or, all copies, log2((c + j) / c) for j blocks and
//    c the largest multiplicity so far.
// The final tail (kRecursive) is charged likewise. The result is never below
// IncrementalBdm::LowerBound, and never above the BDM of any extension of the
// prefix to final_length symbols; docs/planning.md has the proof.
//
// Immutable after Create(); safe to share across threads and searches (it
// depends on the table, the config and the tail length only).
#ifndef KPLAN_CORE_PLANNING_COMPLETION_BOUND_H_
#define KPLAN_CORE_PLANNING_COMPLETION_BOUND_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/complexity/bdm.h"
#include "core/complexity/ctm_table.h"
#include "core/complexity/incremental_bdm.h"

namespace kplan {

class CompletionBound {
 public:
  // Bounds for sequences of exactly final_length symbols. INVALID_ARGUMENT
  // for an invalid config. For kCorrelated the bound is IncrementalBdm's.
  static absl::StatusOr<CompletionBound> Create(
      std::shared_ptr<const CtmTable> table, BdmConfig config,
      uint32_t final_length);

  uint32_t final_length() const { return final_length_; }
  const BdmConfig& config() const { return config_; }

  // REQUIRES: bdm has this table and config; p.length <= final_length().
  double Bound(const IncrementalBdm& bdm, const BdmPrefix& p) const;

  size_t bytes() const;

 private:
  CompletionBound() = default;
  // min_[n][i]: least CTM at `target` over completions of string i of length
  // n (n = 1..target-1; min_[0] is unused).
  static std::vector<std::vector<double>> BuildMins(const CtmTable& table,
                                                    int target);

  std::shared_ptr<const CtmTable> table_;
  BdmConfig config_;
  uint32_t final_length_ = 0;
  uint32_t rest_ = 0;       // final_length % block
  bool tail_kept_ = false;  // kRecursive and rest >= min_length
  // first_full_[n][i]: index at the block length of the first completion of
  // string i of length n (n = 1..block-1); completions are contiguous.
  static std::vector<std::vector<uint32_t>> BuildFirsts(
      const NormalizedIndex& index, int target);

  std::vector<std::vector<double>> full_min_;
  std::vector<std::vector<uint32_t>> first_full_;
  std::vector<std::vector<double>> tail_min_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_COMPLETION_BOUND_H_

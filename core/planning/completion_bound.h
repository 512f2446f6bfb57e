// CompletionBound: a tighter admissible BDM bound for search.
//
// IncrementalBdm::LowerBound(prefix, final_length) charges the open block
// (the one being filled) only the least CTM of any block of its length. This
// adds, for the kIgnore and kRecursive partitions, the least CTM over every
// completion of the open block's normalized prefix -- to a full block, or to
// the final tail when the open block is the tail -- computed once per table
// as a min over the normalized-string tree (one double per normalized string
// of length < the target length). A completion may also repeat an earlier
// block, which costs at least log2((c + 1) / c) for c = completed blocks, so
// the open block is charged the smaller of the two. The result is never below
// IncrementalBdm::LowerBound, and never above the BDM of any extension of the
// prefix to final_length symbols.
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
  std::vector<std::vector<double>> full_min_;
  std::vector<std::vector<double>> tail_min_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_COMPLETION_BOUND_H_

// Block Decomposition Method: BDM(x) = sum over distinct blocks b of the
// partition of x of CTM(b) + log2(count of b), with CTM from a CtmTable.
// Matches the published Python implementation (PyBDM) for one-dimensional
// data: blocks are distinct as raw strings, looked up normalized.
//
// Partitions (block length l <= the table's max length):
//  * kIgnore: non-overlapping blocks of length l; a shorter tail is dropped.
//  * kRecursive: as kIgnore, but a tail of length >= min_length is a block.
//  * kCorrelated: blocks of length l starting at 0, shift, 2*shift, ...
//
// BdmEstimator is immutable after Create(); safe to share across threads.
#ifndef KPLAN_CORE_COMPLEXITY_BDM_H_
#define KPLAN_CORE_COMPLEXITY_BDM_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "core/complexity/ctm_table.h"
#include "core/complexity/estimator.h"
#include "core/complexity/symbols.h"

namespace kplan {

enum class Partition { kIgnore, kRecursive, kCorrelated };

absl::string_view PartitionName(Partition partition);
// Accepts "ignore", "recursive", "correlated".
absl::StatusOr<Partition> ParsePartition(absl::string_view name);

struct BdmConfig {
  Partition partition = Partition::kRecursive;
  int block = 12;      // block length l
  int min_length = 2;  // kRecursive: shortest tail kept as a block
  int shift = 1;       // kCorrelated: distance between block starts
};

// INVALID_ARGUMENT naming the field and value unless 1 <= block <=
// table.max_length(), 1 <= min_length <= block (kRecursive) and
// shift >= 1 (kCorrelated).
absl::Status ValidateBdmConfig(const BdmConfig& config, const CtmTable& table);

// One distinct block of a decomposition.
struct BdmTerm {
  std::string block;  // raw digits
  uint64_t count = 0;
  double ctm_bits = 0;  // CTM of the block; its term is ctm + log2(count)
};

class BdmEstimator final : public ComplexityEstimator {
 public:
  static absl::StatusOr<BdmEstimator> Create(
      std::shared_ptr<const CtmTable> table, BdmConfig config);

  const CtmTable& table() const { return *table_; }
  const BdmConfig& config() const { return config_; }
  int alphabet() const override { return table_->alphabet(); }

  absl::StatusOr<double> Estimate(
      absl::Span<const Symbol> sequence) const override {
    return Estimate(sequence, nullptr);
  }

  // BDM in bits; 0 when the partition yields no block (a sequence shorter
  // than the block under kIgnore, as PyBDM). INVALID_ARGUMENT for an empty
  // sequence or a symbol outside the table's alphabet. Fills `terms` (in
  // order of first occurrence) if non-null.
  absl::StatusOr<double> Estimate(absl::Span<const Symbol> sequence,
                                  std::vector<BdmTerm>* terms) const;

  // The same without checks, for hot paths; 0 if there is no block.
  // REQUIRES: every symbol < table().alphabet(). Allocation-free for
  // sequences of up to 64 blocks.
  double EstimateUnchecked(absl::Span<const Symbol> sequence) const;

 private:
  BdmEstimator(std::shared_ptr<const CtmTable> table, BdmConfig config)
      : table_(std::move(table)), config_(config) {}

  std::shared_ptr<const CtmTable> table_;
  BdmConfig config_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_BDM_H_

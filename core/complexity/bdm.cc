#include "core/complexity/bdm.h"

#include <algorithm>
#include <cmath>

#include "absl/container/inlined_vector.h"
#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace kplan {
namespace {

// A block of the partition: [start, start + length).
struct Block {
  uint64_t code;  // symbols packed 4 bits each: identity among equal lengths
  uint32_t start;
  uint32_t length;
};

uint64_t Pack(const Symbol* s, uint32_t n) {
  uint64_t code = 0;
  for (uint32_t i = 0; i < n; ++i) code = (code << 4) | s[i];
  return code;
}

// Appends the blocks of the partition in order of position.
template <typename Out>
void Decompose(const BdmConfig& c, absl::Span<const Symbol> x, Out& out) {
  const uint32_t n = static_cast<uint32_t>(x.size());
  const uint32_t l = static_cast<uint32_t>(c.block);
  const uint32_t step = c.partition == Partition::kCorrelated
                            ? static_cast<uint32_t>(c.shift)
                            : l;
  uint32_t start = 0;
  for (; start + l <= n; start += step) {
    out.push_back(Block{Pack(x.data() + start, l), start, l});
  }
  if (c.partition == Partition::kRecursive && start < n &&
      n - start >= static_cast<uint32_t>(c.min_length)) {
    out.push_back(Block{Pack(x.data() + start, n - start), start, n - start});
  }
}

using BlockList = absl::InlinedVector<Block, 64>;

// Orders blocks so that equal blocks are adjacent; ties by position keep the
// first occurrence first.
void SortForCounting(BlockList& blocks) {
  std::sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) {
    if (a.length != b.length) return a.length < b.length;
    if (a.code != b.code) return a.code < b.code;
    return a.start < b.start;
  });
}

}  // namespace

absl::string_view PartitionName(Partition partition) {
  switch (partition) {
    case Partition::kIgnore:
      return "ignore";
    case Partition::kRecursive:
      return "recursive";
    case Partition::kCorrelated:
      return "correlated";
  }
  return "unknown";
}

absl::StatusOr<Partition> ParsePartition(absl::string_view name) {
  for (Partition p :
       {Partition::kIgnore, Partition::kRecursive, Partition::kCorrelated}) {
    if (name == PartitionName(p)) return p;
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "partition must be ignore, recursive or correlated, got \"%s\"", name));
}

absl::Status ValidateBdmConfig(const BdmConfig& config, const CtmTable& table) {
  if (config.block < 1 || config.block > table.max_length()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "block must be in 1..%d (the max length of table %s), got %d",
        table.max_length(), table.name(), config.block));
  }
  if (config.partition == Partition::kRecursive &&
      (config.min_length < 1 || config.min_length > config.block)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "min_length must be in 1..%d (the block length) for partition "
        "recursive, got %d",
        config.block, config.min_length));
  }
  if (config.partition == Partition::kCorrelated && config.shift < 1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "shift must be >= 1 for partition correlated, got %d", config.shift));
  }
  return absl::OkStatus();
}

absl::StatusOr<BdmEstimator> BdmEstimator::Create(
    std::shared_ptr<const CtmTable> table, BdmConfig config) {
  if (table == nullptr) return absl::InvalidArgumentError("table is missing");
  if (absl::Status s = ValidateBdmConfig(config, *table); !s.ok()) return s;
  return BdmEstimator(std::move(table), config);
}

double BdmEstimator::EstimateUnchecked(
    absl::Span<const Symbol> sequence) const {
  BlockList blocks;
  Decompose(config_, sequence, blocks);
  SortForCounting(blocks);
  double bits = 0;
  for (size_t i = 0; i < blocks.size();) {
    size_t j = i + 1;
    while (j < blocks.size() && blocks[j].length == blocks[i].length &&
           blocks[j].code == blocks[i].code) {
      ++j;
    }
    bits += table_->Lookup(sequence.subspan(blocks[i].start, blocks[i].length));
    if (j - i > 1) bits += std::log2(static_cast<double>(j - i));
    i = j;
  }
  return bits;
}

absl::StatusOr<double> BdmEstimator::Estimate(
    absl::Span<const Symbol> sequence, std::vector<BdmTerm>* terms) const {
  if (sequence.empty()) return absl::InvalidArgumentError("sequence is empty");
  if (absl::Status s = CheckSymbols(sequence, table_->alphabet()); !s.ok()) {
    return s;
  }
  if (terms != nullptr) {
    terms->clear();
    BlockList sorted;
    Decompose(config_, sequence, sorted);
    SortForCounting(sorted);
    // Count per distinct block, then report in order of first occurrence.
    std::vector<std::pair<uint64_t, uint64_t>> firsts;  // (start·32+len, count)
    for (size_t i = 0; i < sorted.size();) {
      size_t j = i + 1;
      while (j < sorted.size() && sorted[j].length == sorted[i].length &&
             sorted[j].code == sorted[i].code) {
        ++j;
      }
      firsts.emplace_back(uint64_t{sorted[i].start} * 32 + sorted[i].length,
                          j - i);
      i = j;
    }
    std::sort(firsts.begin(), firsts.end());
    for (auto [key, count] : firsts) {
      const size_t start = key / 32, length = key % 32;
      auto block = sequence.subspan(start, length);
      terms->push_back(
          BdmTerm{FormatDigits(block), count, table_->Lookup(block)});
    }
  }
  return EstimateUnchecked(sequence);
}

}  // namespace kplan

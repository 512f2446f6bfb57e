#include "core/planning/completion_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/status/status.h"

namespace kplan {

std::vector<std::vector<double>> CompletionBound::BuildMins(
    const CtmTable& table, int target) {
  const NormalizedIndex& index = table.index();
  std::vector<std::vector<double>> mins(std::max(target, 1));
  if (target < 2) return mins;
  std::vector<double> below(index.Size(target));
  for (uint32_t i = 0; i < below.size(); ++i) {
    below[i] = table.ValueAt(target, i);
  }
  for (int n = target - 1; n >= 1; --n) {
    const uint32_t size = index.Size(n);
    const uint32_t next_size = index.Size(n + 1);
    std::vector<double> cur(size);
    for (uint32_t i = 0; i < size; ++i) {
      const uint32_t first = index.Child(n, i, 0);
      const uint32_t end = i + 1 < size ? index.Child(n, i + 1, 0) : next_size;
      double m = below[first];
      for (uint32_t c = first + 1; c < end; ++c) m = std::min(m, below[c]);
      cur[i] = m;
    }
    mins[n] = cur;
    below = std::move(cur);
  }
  return mins;
}

std::vector<std::vector<uint32_t>> CompletionBound::BuildFirsts(
    const NormalizedIndex& index, int target) {
  std::vector<std::vector<uint32_t>> firsts(std::max(target, 1));
  for (int n = target - 1; n >= 1; --n) {
    std::vector<uint32_t> cur(index.Size(n));
    for (uint32_t i = 0; i < cur.size(); ++i) {
      const uint32_t child = index.Child(n, i, 0);
      cur[i] = n + 1 == target ? child : firsts[n + 1][child];
    }
    firsts[n] = std::move(cur);
  }
  return firsts;
}

absl::StatusOr<CompletionBound> CompletionBound::Create(
    std::shared_ptr<const CtmTable> table, BdmConfig config,
    uint32_t final_length) {
  if (table == nullptr) return absl::InvalidArgumentError("table is missing");
  if (absl::Status s = ValidateBdmConfig(config, *table); !s.ok()) return s;
  CompletionBound b;
  b.config_ = config;
  b.final_length_ = final_length;
  if (config.partition != Partition::kCorrelated) {
    const uint32_t l = static_cast<uint32_t>(config.block);
    b.rest_ = final_length % l;
    b.tail_kept_ = config.partition == Partition::kRecursive && b.rest_ > 0 &&
                   b.rest_ >= static_cast<uint32_t>(config.min_length);
    if (final_length >= l) {
      b.full_min_ = BuildMins(*table, config.block);
      b.first_full_ = BuildFirsts(table->index(), config.block);
    }
    if (b.tail_kept_)
      b.tail_min_ = BuildMins(*table, static_cast<int>(b.rest_));
  }
  b.table_ = std::move(table);
  return b;
}

size_t CompletionBound::bytes() const {
  size_t n = 0;
  for (const auto& v : full_min_) n += v.capacity() * sizeof(double);
  for (const auto& v : tail_min_) n += v.capacity() * sizeof(double);
  for (const auto& v : first_full_) n += v.capacity() * sizeof(uint32_t);
  return n;
}

double CompletionBound::Bound(const IncrementalBdm& bdm,
                              const BdmPrefix& p) const {
  const double base = bdm.LowerBound(p, final_length_);
  if (config_.partition == Partition::kCorrelated) return base;
  const uint32_t l = static_cast<uint32_t>(config_.block);
  const uint32_t done = p.length / l;
  const uint32_t total = final_length_ / l;
  double tail = 0;
  double future = 0;  // the j full blocks still to complete, open one included
  if (done < total) {
    const uint32_t j = total - done;
    const double c = bdm.MaxCount(p);
    const double new_block = table_->MinValue(config_.block);
    // No new distinct block: every future block copies a completed one.
    const double all_copies = c > 0 ? std::log2((c + j) / c)
                                    : std::numeric_limits<double>::infinity();
    // A copy of some completed block (multiplicity <= c) alongside a new
    // block costs at least log2((c + 1) / c) more.
    const double copy_floor =
        c > 0 ? std::min(new_block + std::log2((c + 1) / c), all_copies)
              : all_copies;
    if (p.open_length == 0) {
      future = std::min(new_block, all_copies);
    } else {
      // The open block new: its least completion, then the j - 1 others are
      // a new block or copies onto a multiplicity of at most max(c, 1).
      const double c1 = std::max(c, 1.0);
      const double others =
          j > 1 ? std::min(new_block, std::log2((c1 + j - 1) / c1)) : 0;
      future = full_min_[p.open_length][p.index] + others;
      if (copy_floor < future) {
        const uint32_t first = first_full_[p.open_length][p.index];
        const uint32_t end = p.index + 1 < first_full_[p.open_length].size()
                                 ? first_full_[p.open_length][p.index + 1]
                                 : table_->index().Size(config_.block);
        if (bdm.OpenBlockMayRepeat(p, first, end)) future = copy_floor;
      }
    }
    if (tail_kept_) tail = table_->MinValue(static_cast<int>(rest_));
  } else if (tail_kept_) {
    // A complete tail (p.length == final_length) is shorter than a block, so
    // it is a new distinct block: its own value. tail_min_ only covers
    // partial tails (lengths 1..rest_ - 1).
    tail = p.open_length == rest_
               ? table_->ValueAt(static_cast<int>(rest_), p.index)
           : p.open_length > 0 ? tail_min_[p.open_length][p.index]
                               : table_->MinValue(static_cast<int>(rest_));
  }
  return std::max(base, p.full_bits + future + tail);
}

}  // namespace kplan

#include "core/complexity/incremental_bdm.h"

#include <algorithm>
#include <cmath>

#include "absl/status/status.h"

namespace kplan {
namespace {

constexpr uint64_t kNoLabels = ~uint64_t{0};  // every symbol unseen
constexpr size_t kLog2Steps = 4096;

}  // namespace

absl::StatusOr<IncrementalBdm> IncrementalBdm::Create(
    std::shared_ptr<const CtmTable> table, BdmConfig config, ChunkPool* pool) {
  if (table == nullptr) return absl::InvalidArgumentError("table is missing");
  if (absl::Status s = ValidateBdmConfig(config, *table); !s.ok()) return s;
  return IncrementalBdm(std::move(table), config, pool);
}

IncrementalBdm::IncrementalBdm(std::shared_ptr<const CtmTable> table,
                               BdmConfig config, ChunkPool* pool)
    : table_(std::move(table)),
      config_(config),
      chain_(pool),
      log2_step_(kLog2Steps) {
  for (size_t c = 1; c < kLog2Steps; ++c) {
    log2_step_[c] = std::log2(static_cast<double>(c + 1)) -
                    std::log2(static_cast<double>(c));
  }
}

BdmPrefix IncrementalBdm::Empty() const {
  BdmPrefix p;
  p.code = config_.partition == Partition::kCorrelated ? 0 : kNoLabels;
  return p;
}

void IncrementalBdm::CompleteBlock(BdmPrefix& p, uint64_t code,
                                   uint32_t index) {
  // The newest earlier copy of this block knows how many copies precede it.
  uint32_t earlier = 0;
  uint32_t max_count = 0;
  if (p.chain != 0) max_count = chain_[p.chain - 1].max_count;
  for (uint32_t e = p.chain; e != 0; e = chain_[e - 1].prev) {
    const ChainEntry& c = chain_[e - 1];
    if (c.code == code && c.index == index) {
      earlier = c.count;
      break;
    }
  }
  if (earlier == 0) {
    p.full_bits += table_->ValueAt(config_.block, index);
  } else {
    p.full_bits += earlier < kLog2Steps
                       ? log2_step_[earlier]
                       : std::log2(earlier + 1.0) - std::log2(earlier);
  }
  const uint32_t count = earlier + 1;
  // Searches reserve ahead; other callers grow here, as a vector would.
  chain_.PushBack(
      ChainEntry{code, index, p.chain, std::max(max_count, count), count});
  p.chain = static_cast<uint32_t>(chain_.size());
}

void IncrementalBdm::ExtendCorrelated(BdmPrefix& p, Symbol symbol) {
  ++p.length;
  const int l = config_.block;
  p.code = (p.code << 4) | symbol;
  const int shift = config_.shift;
  if (p.length >= static_cast<uint32_t>(l) &&
      (p.length - static_cast<uint32_t>(l)) % static_cast<uint32_t>(shift) ==
          0) {
    Symbol window[NormalizedIndex::kMaxLength];
    for (int i = 0; i < l; ++i) {
      window[i] = static_cast<Symbol>((p.code >> (4 * (l - 1 - i))) & 0xF);
    }
    const uint64_t raw =
        l == 16 ? p.code : p.code & ((uint64_t{1} << (4 * l)) - 1);
    CompleteBlock(p, raw,
                  table_->index().IndexOf(absl::MakeConstSpan(window, l)));
  }
}

void IncrementalBdm::CloseBlock(BdmPrefix& p) {
  CompleteBlock(p, p.code, p.index);
  p.code = kNoLabels;
  p.index = 0;
  p.open_length = 0;
  p.open_distinct = 0;
}

bool IncrementalBdm::OpenBlockMayRepeat(const BdmPrefix& p, uint32_t first,
                                        uint32_t end) const {
  // The symbols the open block uses: nibbles of its label map other than 0xF.
  // A completed block starts with the same symbols iff its normalized string
  // extends the open one's and it gives those symbols the same labels.
  const uint64_t unseen = ~p.code;
  const uint64_t seen = ((unseen | unseen >> 1 | unseen >> 2 | unseen >> 3) &
                         0x1111111111111111ull) *
                        0xF;
  for (uint32_t e = p.chain; e != 0; e = chain_[e - 1].prev) {
    const ChainEntry& c = chain_[e - 1];
    if (c.index >= first && c.index < end && ((c.code ^ p.code) & seen) == 0) {
      return true;
    }
  }
  return false;
}

double IncrementalBdm::LowerBound(const BdmPrefix& p,
                                  uint32_t final_length) const {
  const uint32_t l = static_cast<uint32_t>(config_.block);
  uint32_t done = 0, total = 0;  // completed blocks now / at final_length
  double tail = 0;
  if (config_.partition == Partition::kCorrelated) {
    const uint32_t s = static_cast<uint32_t>(config_.shift);
    done = p.length >= l ? (p.length - l) / s + 1 : 0;
    total = final_length >= l ? (final_length - l) / s + 1 : 0;
  } else {
    done = p.length / l;
    total = final_length / l;
    const uint32_t rest = final_length % l;
    if (config_.partition == Partition::kRecursive && rest > 0 &&
        rest >= static_cast<uint32_t>(config_.min_length)) {
      tail = table_->MinValue(static_cast<int>(rest));  // always distinct
    }
  }
  double future = 0;
  if (total > done) {
    const uint32_t j = total - done;
    // Each future block is new (>= the least CTM of its length) or a copy;
    // copies cost least when all pile onto the most frequent block.
    future = table_->MinValue(config_.block);
    if (p.chain != 0) {
      const double c = chain_[p.chain - 1].max_count;
      future = std::min(future, std::log2((c + j) / c));
    }
  }
  return p.full_bits + future + tail;
}

}  // namespace kplan

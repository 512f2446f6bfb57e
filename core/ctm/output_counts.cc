#include "core/ctm/output_counts.h"

#include <algorithm>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace kplan::ctm {

absl::StatusOr<OutputCounts> OutputCounts::Create(int alphabet, int max_length,
                                                  bool track_strings) {
  if (max_length < 1 || max_length > kMaxLength) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_length must be in 1..%d, got %d", kMaxLength, max_length));
  }
  absl::StatusOr<NormalizedIndex> index =
      NormalizedIndex::Create(alphabet, max_length);
  if (!index.ok()) return index.status();
  return OutputCounts(
      std::make_shared<const NormalizedIndex>(*std::move(index)),
      track_strings);
}

OutputCounts::OutputCounts(std::shared_ptr<const NormalizedIndex> index,
                           bool track_strings)
    : index_(std::move(index)), track_strings_(track_strings) {
  class_counts_.resize(index_->max_length());
  for (int n = 1; n <= index_->max_length(); ++n) {
    class_counts_[n - 1].assign(index_->Size(n), 0);
  }
}

uint64_t OutputCounts::OrbitKey(const Symbol* s, int length) {
  uint8_t label[16];
  for (int i = 0; i < 16; ++i) label[i] = 0xFF;
  label[0] = 0;
  uint8_t next = 1;
  uint64_t key = static_cast<uint64_t>(length) << 60;
  for (int i = 0; i < length; ++i) {
    uint8_t& l = label[s[i]];
    if (l == 0xFF) l = next++;
    key |= static_cast<uint64_t>(l) << (4 * i);
  }
  return key;
}

uint64_t OutputCounts::OrbitSize(absl::Span<const Symbol> s) const {
  bool seen[16] = {};
  int distinct_nonblank = 0;
  for (Symbol c : s) {
    if (c != 0 && !seen[c]) {
      seen[c] = true;
      ++distinct_nonblank;
    }
  }
  // Injective relabelings of the k non-blank symbols into the m-1 non-blank
  // symbols: (m-1)! / (m-1-k)!.
  uint64_t size = 1;
  for (int i = 0; i < distinct_nonblank; ++i) size *= alphabet() - 1 - i;
  return size;
}

uint64_t OutputCounts::StringCount(absl::Span<const Symbol> s) const {
  auto it = orbit_counts_.find(OrbitKey(s.data(), static_cast<int>(s.size())));
  if (it == orbit_counts_.end()) return 0;
  return it->second / OrbitSize(s);
}

void OutputCounts::Clear() {
  for (std::vector<uint64_t>& row : class_counts_) {
    std::fill(row.begin(), row.end(), 0);
  }
  orbit_counts_.clear();
  machines_ = halting_machines_ = halting_weight_ = too_long_weight_ = 0;
}

void OutputCounts::AddCounts(
    const std::vector<std::vector<uint64_t>>& class_counts, uint64_t machines,
    uint64_t halting_machines, uint64_t halting_weight,
    uint64_t too_long_weight) {
  for (size_t n = 0; n < class_counts_.size(); ++n) {
    std::vector<uint64_t>& mine = class_counts_[n];
    const std::vector<uint64_t>& theirs = class_counts[n];
    for (size_t i = 0; i < mine.size(); ++i) mine[i] += theirs[i];
  }
  machines_ += machines;
  halting_machines_ += halting_machines;
  halting_weight_ += halting_weight;
  too_long_weight_ += too_long_weight;
}

void OutputCounts::Merge(const OutputCounts& other) {
  AddCounts(other.class_counts_, other.machines_, other.halting_machines_,
            other.halting_weight_, other.too_long_weight_);
  for (const auto& [key, count] : other.orbit_counts_) {
    orbit_counts_[key] += count;
  }
}

}  // namespace kplan::ctm

#include "core/complexity/normalized_index.h"

#include <algorithm>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace kplan {

absl::StatusOr<NormalizedIndex> NormalizedIndex::Create(int alphabet,
                                                        int max_length) {
  if (alphabet < kMinAlphabet || alphabet > kMaxAlphabet) {
    return absl::InvalidArgumentError(
        absl::StrFormat("alphabet must be in %d..%d, got %d", kMinAlphabet,
                        kMaxAlphabet, alphabet));
  }
  if (max_length < 1 || max_length > kMaxLength) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_length must be in 1..%d, got %d", kMaxLength, max_length));
  }
  NormalizedIndex index;
  index.alphabet_ = alphabet;
  index.max_length_ = max_length;
  constexpr int kWidth = kMaxAlphabet + 2;
  index.completions_.assign(static_cast<size_t>(max_length + 1) * kWidth, 0);
  for (int k = 0; k <= alphabet; ++k) index.completions_[k] = 1;
  for (int r = 1; r <= max_length; ++r) {
    for (int k = 0; k <= alphabet; ++k) {
      uint64_t c = k * index.completions_[(r - 1) * kWidth + k];
      if (k < alphabet) c += index.completions_[(r - 1) * kWidth + k + 1];
      index.completions_[r * kWidth + k] = c;
    }
  }
  if (index.Completions(max_length - 1, 1) > kMaxStringsPerLength) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_length %d is too long for alphabet %d: %d normalized strings "
        "exceed the limit of %d per length",
        max_length, alphabet, index.Completions(max_length - 1, 1),
        kMaxStringsPerLength));
  }
  // Walk the strings of each length in lexicographic order; the children of
  // consecutive strings are consecutive at the next length.
  index.first_child_.resize(max_length - 1);
  index.distinct_.resize(max_length);
  index.distinct_[0].assign(1, 1);  // length 1: "0" uses one label
  for (int n = 1; n < max_length; ++n) {
    const std::vector<uint8_t>& distinct_of = index.distinct_[n - 1];
    std::vector<uint32_t>& first = index.first_child_[n - 1];
    first.resize(distinct_of.size());
    std::vector<uint8_t>& next_distinct = index.distinct_[n];
    next_distinct.reserve(index.Size(n + 1));
    uint32_t next = 0;
    for (size_t i = 0; i < distinct_of.size(); ++i) {
      first[i] = next;
      const int k = distinct_of[i];
      for (int c = 0; c < k; ++c) next_distinct.push_back(k);
      if (k < alphabet) next_distinct.push_back(k + 1);
      next += static_cast<uint32_t>(std::min(k + 1, alphabet));
    }
  }
  return index;
}

void NormalizedIndex::StringAt(int length, uint32_t index, Symbol* out) const {
  uint64_t rest = index;
  int distinct = 0;
  for (int i = 0; i < length; ++i) {
    const uint64_t per_label = Completions(length - 1 - i, distinct);
    uint64_t label = rest / per_label;
    // Label `distinct` (a new one) leads to Completions(.., distinct + 1)
    // strings, which may exceed per_label: clamp to the new label.
    if (label > static_cast<uint64_t>(distinct)) label = distinct;
    rest -= label * per_label;
    out[i] = static_cast<Symbol>(label);
    if (static_cast<int>(label) == distinct) ++distinct;
  }
}

}  // namespace kplan

// NormalizedIndex: a dense, lexicographic numbering of normalized strings.
//
// A string is normalized when its symbols are relabeled in order of first
// appearance ("2241" -> "0012"); normalized strings are restricted growth
// strings. For an alphabet m and each length n in 1..max_length, the normalized
// strings of length n are numbered 0..Size(n)-1 in lexicographic order, so a
// CTM table is a plain array per length. IndexOf() normalizes and ranks any
// block in one allocation-free O(n) pass; Child() extends an index by one
// symbol in O(1) for incremental use.
//
// Immutable after Create(); safe to share across threads.
#ifndef KPLAN_CORE_COMPLEXITY_NORMALIZED_INDEX_H_
#define KPLAN_CORE_COMPLEXITY_NORMALIZED_INDEX_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/complexity/symbols.h"

namespace kplan {

class NormalizedIndex {
 public:
  // Largest number of normalized strings of one length that a table may hold;
  // keeps a table of doubles under 512 MiB per length.
  static constexpr uint64_t kMaxStringsPerLength = uint64_t{1} << 26;
  // Longest block (symbols are packed 4 bits each into 64-bit words).
  static constexpr int kMaxLength = 16;

  // INVALID_ARGUMENT unless 2 <= alphabet <= kMaxAlphabet,
  // 1 <= max_length <= kMaxLength and Size(max_length) <= kMaxStringsPerLength.
  static absl::StatusOr<NormalizedIndex> Create(int alphabet, int max_length);

  int alphabet() const { return alphabet_; }
  int max_length() const { return max_length_; }

  // Number of normalized strings of `length`. REQUIRES: 1 <= length <= max.
  uint32_t Size(int length) const {
    return static_cast<uint32_t>(Completions(length - 1, 1));
  }

  // Index of the normalized form of `block` among strings of its length.
  // REQUIRES: 1 <= block.size() <= max_length(), every symbol < alphabet().
  uint32_t IndexOf(absl::Span<const Symbol> block) const {
    uint8_t label[16];
    for (int s = 0; s < alphabet_; ++s) label[s] = 0xFF;
    const int n = static_cast<int>(block.size());
    int distinct = 0;
    uint64_t rank = 0;
    for (int i = 0; i < n; ++i) {
      const int before = distinct;
      uint8_t& l = label[block[i]];
      if (l == 0xFF) l = static_cast<uint8_t>(distinct++);
      // Every smaller label at position i keeps `before` labels in use and
      // accounts for all completions of the remaining positions.
      rank += l * Completions(n - 1 - i, before);
    }
    return static_cast<uint32_t>(rank);
  }

  // Index (at length + 1) of the string with index `index` at `length`
  // extended by normalized label `label`. REQUIRES: length < max_length(),
  // label <= number of distinct labels in that string, label < alphabet().
  uint32_t Child(int length, uint32_t index, int label) const {
    return first_child_[length - 1][index] + static_cast<uint32_t>(label);
  }

  // Writes the normalized string with `index` at `length` into out[0..length).
  void StringAt(int length, uint32_t index, Symbol* out) const;

  // Number of distinct labels in the string with `index` at `length` (one
  // byte per string, kept from Create's walk: loading a table reads it for
  // every row, where StringAt would divide `length` times).
  int Distinct(int length, uint32_t index) const {
    return distinct_[length - 1][index];
  }

  // Number of ways to fill `remaining` positions after a prefix that uses
  // `distinct` labels.
  uint64_t Completions(int remaining, int distinct) const {
    return completions_[remaining * (kMaxAlphabet + 2) + distinct];
  }

 private:
  NormalizedIndex() = default;

  int alphabet_ = 0;
  int max_length_ = 0;
  std::vector<uint64_t> completions_;  // [remaining][distinct]
  // first_child_[n-1][i]: index at length n+1 of string i of length n + "0".
  std::vector<std::vector<uint32_t>> first_child_;
  // distinct_[n-1][i]: labels used by string i of length n.
  std::vector<std::vector<uint8_t>> distinct_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_NORMALIZED_INDEX_H_

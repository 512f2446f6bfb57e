#include "core/complexity/lz76.h"

#include "absl/status/status.h"

namespace kplan {

uint32_t Lz76Complexity(absl::Span<const Symbol> s) {
  const size_t n = s.size();
  if (n == 0) return 0;
  if (n == 1) return 1;
  // Kaspar-Schuster: grow the current phrase [l, l + k) while it is a copy of
  // a substring starting at some i < l; a mismatch against every i ends it.
  size_t i = 0, k = 1, l = 1, k_max = 1;
  uint32_t c = 1;
  while (true) {
    if (s[i + k - 1] == s[l + k - 1]) {
      ++k;
      if (l + k > n) {
        ++c;
        break;
      }
    } else {
      if (k > k_max) k_max = k;
      ++i;
      if (i == l) {
        ++c;
        l += k_max;
        if (l + 1 > n) break;
        i = 0;
        k = 1;
        k_max = 1;
      } else {
        k = 1;
      }
    }
  }
  return c;
}

absl::StatusOr<double> Lz76Estimator::Estimate(
    absl::Span<const Symbol> sequence) const {
  if (sequence.empty()) {
    return absl::InvalidArgumentError("sequence is empty");
  }
  if (absl::Status s = CheckSymbols(sequence, alphabet_); !s.ok()) return s;
  return static_cast<double>(Lz76Complexity(sequence));
}

}  // namespace kplan

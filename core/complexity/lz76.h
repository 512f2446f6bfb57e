// Lempel-Ziv 76 complexity (Kaspar & Schuster, Phys. Rev. A 36, 1987): the
// number of phrases in the LZ76 exhaustive-history parsing of a sequence.
// The paper names it as the alternative to BDM; it needs no table and is
// defined for any alphabet.
//
// Lz76Estimator is immutable; safe to share across threads.
#ifndef KPLAN_CORE_COMPLEXITY_LZ76_H_
#define KPLAN_CORE_COMPLEXITY_LZ76_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/complexity/estimator.h"
#include "core/complexity/symbols.h"

namespace kplan {

// Phrase count c(n); 0 for the empty sequence. O(n^2) worst case, no
// allocation.
uint32_t Lz76Complexity(absl::Span<const Symbol> sequence);

class Lz76Estimator final : public ComplexityEstimator {
 public:
  // REQUIRES: kMinAlphabet <= alphabet <= kMaxAlphabet.
  explicit Lz76Estimator(int alphabet) : alphabet_(alphabet) {}

  int alphabet() const override { return alphabet_; }
  // INVALID_ARGUMENT for an empty sequence or a symbol >= alphabet().
  absl::StatusOr<double> Estimate(
      absl::Span<const Symbol> sequence) const override;

 private:
  int alphabet_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_LZ76_H_

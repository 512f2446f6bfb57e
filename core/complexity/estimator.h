// ComplexityEstimator: the one interface every complexity estimate is behind.
//
// An estimator maps a symbol sequence to an estimate of its Kolmogorov
// complexity. Implementations: BdmEstimator (bdm.h, bits via CTM tables) and
// Lz76Estimator (lz76.h, Lempel-Ziv 76 phrase count).
//
// Implementations are immutable after creation and safe to share across
// threads.
#ifndef KPLAN_CORE_COMPLEXITY_ESTIMATOR_H_
#define KPLAN_CORE_COMPLEXITY_ESTIMATOR_H_

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/complexity/symbols.h"

namespace kplan {

class ComplexityEstimator {
 public:
  virtual ~ComplexityEstimator() = default;

  // Symbols of a valid input are < alphabet().
  virtual int alphabet() const = 0;

  // INVALID_ARGUMENT (naming the position and value) for a symbol outside
  // the alphabet, or when the estimator has nothing to measure.
  virtual absl::StatusOr<double> Estimate(
      absl::Span<const Symbol> sequence) const = 0;
};

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_ESTIMATOR_H_

// EstimatorRequest: the complexity estimator a request asks for
// (kplan.v1.Estimator as plain C++), and BuildEstimator: the ready
// estimator with every default filled in. BDM reads a loaded CTM table:
// block kDefaultBlock (or the table's max length when shorter), min_length
// kDefaultMinLength (or the block when shorter), shift kDefaultShift, the
// recursive partition; LZ76 takes alphabet kMaxAlphabet unless given. Every
// error is INVALID_ARGUMENT naming "estimator.<field>" and its value.
//
// Plain values and functions; thread-compatible.
#ifndef KPLAN_CORE_REQUESTS_ESTIMATOR_REQUEST_H_
#define KPLAN_CORE_REQUESTS_ESTIMATOR_REQUEST_H_

#include <memory>
#include <optional>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/complexity/bdm.h"
#include "core/complexity/ctm_table_set.h"
#include "core/complexity/estimator.h"

namespace kplan {

inline constexpr int kDefaultBlock = 12;
inline constexpr int kDefaultMinLength = 2;
inline constexpr int kDefaultShift = 1;

enum class EstimatorKind { kBdm, kLz76 };

struct EstimatorRequest {
  EstimatorKind kind = EstimatorKind::kBdm;
  // The table's name (BDM); not owned: it must outlive BuildEstimator.
  absl::string_view table;
  Partition partition = Partition::kRecursive;
  std::optional<int> block;
  std::optional<int> min_length;
  std::optional<int> shift;
  // BDM: must match the table's; LZ76: the alphabet.
  std::optional<int> alphabet;
};

struct BuiltEstimator {
  std::unique_ptr<ComplexityEstimator> estimator;
  // Set for BDM: the same estimator, with its decomposition API and its
  // configuration as used, and its table.
  const BdmEstimator* bdm = nullptr;
  std::shared_ptr<const CtmTable> table;
};

absl::StatusOr<BuiltEstimator> BuildEstimator(const EstimatorRequest& request,
                                              const CtmTableSet& tables);

}  // namespace kplan

#endif  // KPLAN_CORE_REQUESTS_ESTIMATOR_REQUEST_H_

// Maps a kplan.v1.Estimator message to a ready core estimator.
//
// A message mapper only: the defaults and rules are core's
// (core/requests/estimator_request.h); enum values are checked here. Every
// error is INVALID_ARGUMENT and names the field ("estimator.block ...") and
// value.
#ifndef KPLAN_SERVER_ESTIMATOR_MAPPING_H_
#define KPLAN_SERVER_ESTIMATOR_MAPPING_H_

#include <memory>
#include <optional>

#include "absl/status/statusor.h"
#include "core/complexity/bdm.h"
#include "core/complexity/ctm_table_set.h"
#include "core/complexity/estimator.h"
#include "kplan/v1/complexity.pb.h"

namespace kplan::server {

struct ResolvedEstimator {
  std::unique_ptr<ComplexityEstimator> estimator;
  // Set for BDM: the same estimator, with its decomposition API, and its
  // table.
  const BdmEstimator* bdm = nullptr;
  std::shared_ptr<const CtmTable> table;
  // The request's estimator with every default filled in.
  v1::Estimator effective;
};

absl::StatusOr<ResolvedEstimator> ResolveEstimator(const v1::Estimator& proto,
                                                   const CtmTableSet& tables);

// INVALID_ARGUMENT unless the resolved BDM table has a symbol for each of
// the automaton's actions (what every planning search needs).
absl::Status CheckTableCoversActions(const ResolvedEstimator& resolved,
                                     int num_actions);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_ESTIMATOR_MAPPING_H_

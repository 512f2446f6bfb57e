#include "core/requests/estimator_request.h"

#include <algorithm>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/complexity/lz76.h"
#include "core/complexity/symbols.h"
#include "core/util/quote.h"

namespace kplan {
namespace {

absl::Status Prefixed(const absl::Status& s) {
  return absl::Status(s.code(), absl::StrCat("estimator.", s.message()));
}

}  // namespace

absl::StatusOr<BuiltEstimator> BuildEstimator(const EstimatorRequest& request,
                                              const CtmTableSet& tables) {
  BuiltEstimator out;
  if (request.kind == EstimatorKind::kLz76) {
    const int alphabet = request.alphabet.value_or(kMaxAlphabet);
    if (absl::Status s = CheckAlphabet(alphabet); !s.ok()) return Prefixed(s);
    out.estimator = std::make_unique<Lz76Estimator>(alphabet);
    return out;
  }
  if (request.table.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("estimator.table is required for BDM; loaded tables: ",
                     tables.empty() ? "(none)" : tables.Names()));
  }
  std::shared_ptr<const CtmTable> table =
      tables.Find(std::string(request.table));
  if (table == nullptr) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "estimator.table %s is not loaded; loaded tables: %s",
        Quote(request.table), tables.empty() ? "(none)" : tables.Names()));
  }
  if (request.alphabet.has_value() && *request.alphabet != table->alphabet()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "estimator.alphabet %d does not match table %s (alphabet %d)",
        *request.alphabet, table->name(), table->alphabet()));
  }
  BdmConfig config;
  config.partition = request.partition;
  config.block =
      request.block.value_or(std::min(kDefaultBlock, table->max_length()));
  config.min_length =
      request.min_length.value_or(std::min(kDefaultMinLength, config.block));
  config.shift = request.shift.value_or(kDefaultShift);
  absl::StatusOr<BdmEstimator> bdm = BdmEstimator::Create(table, config);
  if (!bdm.ok()) return Prefixed(bdm.status());
  auto owned = std::make_unique<BdmEstimator>(*std::move(bdm));
  out.bdm = owned.get();
  out.estimator = std::move(owned);
  out.table = std::move(table);
  return out;
}

}  // namespace kplan

#include "server/estimator_mapping.h"

#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/requests/estimator_request.h"
#include "server/enum_check.h"

namespace kplan::server {
namespace {

// REQUIRES: CheckEnum(p) is OK.
Partition ToCore(v1::Partition p) {
  switch (p) {
    case v1::PARTITION_IGNORE:
      return Partition::kIgnore;
    case v1::PARTITION_CORRELATED:
      return Partition::kCorrelated;
    case v1::PARTITION_UNSPECIFIED:
    case v1::PARTITION_RECURSIVE:
    default:  // the generated sentinels; CheckEnum refused them
      return Partition::kRecursive;
  }
}

v1::Partition ToProto(Partition p) {
  switch (p) {
    case Partition::kIgnore:
      return v1::PARTITION_IGNORE;
    case Partition::kRecursive:
      return v1::PARTITION_RECURSIVE;
    case Partition::kCorrelated:
      return v1::PARTITION_CORRELATED;
  }
  return v1::PARTITION_UNSPECIFIED;
}

}  // namespace

absl::StatusOr<ResolvedEstimator> ResolveEstimator(const v1::Estimator& proto,
                                                   const CtmTableSet& tables) {
  if (absl::Status s = CheckEnum(proto.kind(), "estimator.kind"); !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckEnum(proto.partition(), "estimator.partition");
      !s.ok()) {
    return s;
  }
  EstimatorRequest request;
  request.kind = proto.kind() == v1::ESTIMATOR_KIND_LZ76 ? EstimatorKind::kLz76
                                                         : EstimatorKind::kBdm;
  request.table = proto.table();
  request.partition = ToCore(proto.partition());
  if (proto.has_block()) request.block = proto.block();
  if (proto.has_min_length()) request.min_length = proto.min_length();
  if (proto.has_shift()) request.shift = proto.shift();
  if (proto.has_alphabet()) request.alphabet = proto.alphabet();
  absl::StatusOr<BuiltEstimator> built = BuildEstimator(request, tables);
  if (!built.ok()) return built.status();
  ResolvedEstimator out;
  out.estimator = std::move(built->estimator);
  out.bdm = built->bdm;
  out.table = std::move(built->table);
  v1::Estimator& e = out.effective;
  if (out.bdm == nullptr) {
    e.set_kind(v1::ESTIMATOR_KIND_LZ76);
    e.set_alphabet(out.estimator->alphabet());
    return out;
  }
  const BdmConfig& config = out.bdm->config();
  e.set_kind(v1::ESTIMATOR_KIND_BDM);
  e.set_table(out.table->name());
  e.set_partition(ToProto(config.partition));
  e.set_block(config.block);
  if (config.partition == Partition::kRecursive) {
    e.set_min_length(config.min_length);
  }
  if (config.partition == Partition::kCorrelated) e.set_shift(config.shift);
  e.set_alphabet(out.table->alphabet());
  return out;
}

absl::Status CheckTableCoversActions(const ResolvedEstimator& resolved,
                                     int num_actions) {
  if (resolved.table->alphabet() >= num_actions) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrFormat(
      "estimator.table %s has alphabet %d, fewer symbols than the "
      "automaton's %d actions",
      resolved.table->name(), resolved.table->alphabet(), num_actions));
}

}  // namespace kplan::server

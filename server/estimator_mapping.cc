#include "server/estimator_mapping.h"

#include <algorithm>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/complexity/lz76.h"
#include "core/complexity/symbols.h"
#include "core/util/quote.h"
#include "server/enum_check.h"

namespace kplan::server {
namespace {

constexpr int kDefaultBlock = 12;
constexpr int kDefaultMinLength = 2;
constexpr int kDefaultShift = 1;

absl::Status Prefixed(const absl::Status& s) {
  return absl::Status(s.code(), absl::StrCat("estimator.", s.message()));
}

absl::StatusOr<Partition> ToCore(v1::Partition p) {
  if (absl::Status s = CheckEnum(p, "estimator.partition"); !s.ok()) return s;
  switch (p) {
    case v1::PARTITION_UNSPECIFIED:
    case v1::PARTITION_RECURSIVE:
      return Partition::kRecursive;
    case v1::PARTITION_IGNORE:
      return Partition::kIgnore;
    case v1::PARTITION_CORRELATED:
      return Partition::kCorrelated;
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

absl::StatusOr<ResolvedEstimator> ResolveLz76(const v1::Estimator& proto) {
  const int alphabet = proto.has_alphabet() ? proto.alphabet() : kMaxAlphabet;
  if (absl::Status s = CheckAlphabet(alphabet); !s.ok()) return Prefixed(s);
  ResolvedEstimator out;
  out.estimator = std::make_unique<Lz76Estimator>(alphabet);
  out.effective.set_kind(v1::ESTIMATOR_KIND_LZ76);
  out.effective.set_alphabet(alphabet);
  return out;
}

}  // namespace

absl::StatusOr<ResolvedEstimator> ResolveEstimator(const v1::Estimator& proto,
                                                   const CtmTableSet& tables) {
  if (absl::Status s = CheckEnum(proto.kind(), "estimator.kind"); !s.ok()) {
    return s;
  }
  if (proto.kind() == v1::ESTIMATOR_KIND_LZ76) return ResolveLz76(proto);
  if (proto.table().empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("estimator.table is required for BDM; loaded tables: ",
                     tables.empty() ? "(none)" : tables.Names()));
  }
  std::shared_ptr<const CtmTable> table = tables.Find(proto.table());
  if (table == nullptr) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "estimator.table %s is not loaded; loaded tables: %s",
        Quote(proto.table()), tables.empty() ? "(none)" : tables.Names()));
  }
  if (proto.has_alphabet() && proto.alphabet() != table->alphabet()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "estimator.alphabet %d does not match table %s (alphabet %d)",
        proto.alphabet(), table->name(), table->alphabet()));
  }
  absl::StatusOr<Partition> partition = ToCore(proto.partition());
  if (!partition.ok()) return partition.status();
  BdmConfig config;
  config.partition = *partition;
  config.block = proto.has_block()
                     ? proto.block()
                     : std::min(kDefaultBlock, table->max_length());
  config.min_length = proto.has_min_length()
                          ? proto.min_length()
                          : std::min(kDefaultMinLength, config.block);
  config.shift = proto.has_shift() ? proto.shift() : kDefaultShift;
  absl::StatusOr<BdmEstimator> bdm = BdmEstimator::Create(table, config);
  if (!bdm.ok()) return Prefixed(bdm.status());
  ResolvedEstimator out;
  auto owned = std::make_unique<BdmEstimator>(*std::move(bdm));
  out.bdm = owned.get();
  out.estimator = std::move(owned);
  out.table = table;
  v1::Estimator& e = out.effective;
  e.set_kind(v1::ESTIMATOR_KIND_BDM);
  e.set_table(table->name());
  e.set_partition(ToProto(config.partition));
  e.set_block(config.block);
  if (config.partition == Partition::kRecursive) {
    e.set_min_length(config.min_length);
  }
  if (config.partition == Partition::kCorrelated) e.set_shift(config.shift);
  e.set_alphabet(table->alphabet());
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

#include "core/complexity/ctm_table.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/complexity/ctm_counts.h"

namespace kplan {

uint64_t CtmClassSize(int alphabet, int distinct) {
  uint64_t size = 1;
  for (int i = 0; i < distinct; ++i) size *= alphabet - i;
  return size;
}

absl::StatusOr<CtmTable> CtmTable::FromCounts(std::string name,
                                              const CtmCounts& counts) {
  if (counts.halting_weight == 0) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "table %s: no machine halted, so there is no output distribution",
        name));
  }
  const NormalizedIndex& index = *counts.index;
  const int m = index.alphabet();
  const double log_halting =
      std::log2(static_cast<double>(counts.halting_weight));
  // log2 |halting| + log2 (size of the class of a string with d labels).
  double offset[kMaxAlphabet + 1];
  for (int d = 1; d <= m; ++d) {
    offset[d] =
        log_halting + std::log2(static_cast<double>(CtmClassSize(m, d)));
  }
  std::vector<std::vector<double>> values;
  for (int n = 1; n <= index.max_length(); ++n) {
    const std::vector<uint64_t>& c = counts.counts[n - 1];
    std::vector<double> row(index.Size(n),
                            std::numeric_limits<double>::quiet_NaN());
    bool any = false;
    for (uint32_t i = 0; i < row.size(); ++i) {
      if (c[i] == 0) continue;
      row[i] =
          offset[index.Distinct(n, i)] - std::log2(static_cast<double>(c[i]));
      any = true;
    }
    if (!any) break;
    values.push_back(std::move(row));
  }
  if (values.empty()) {
    return absl::FailedPreconditionError(
        absl::StrFormat("table %s: no output of length 1 was recorded", name));
  }
  if (static_cast<int>(values.size()) == index.max_length()) {
    return FromValues(std::move(name), counts.index, std::move(values),
                      counts.provenance);
  }
  return FromValues(std::move(name), m, std::move(values), counts.provenance);
}

absl::StatusOr<CtmTable> CtmTable::FromValues(
    std::string name, int alphabet, std::vector<std::vector<double>> values,
    CtmProvenance provenance) {
  absl::StatusOr<NormalizedIndex> index =
      NormalizedIndex::Create(alphabet, static_cast<int>(values.size()));
  if (!index.ok()) return index.status();
  return FromValues(std::move(name),
                    std::make_shared<const NormalizedIndex>(*std::move(index)),
                    std::move(values), std::move(provenance));
}

absl::StatusOr<CtmTable> CtmTable::FromValues(
    std::string name, std::shared_ptr<const NormalizedIndex> index,
    std::vector<std::vector<double>> values, CtmProvenance provenance) {
  const int max_length = static_cast<int>(values.size());
  if (index == nullptr || index->max_length() != max_length) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "table %s: %d lengths of values for an index of max_length %d", name,
        max_length, index == nullptr ? 0 : index->max_length()));
  }
  CtmTable table;
  table.name_ = std::move(name);
  table.provenance_ = std::move(provenance);
  table.index_ = std::move(index);
  table.present_.resize(max_length);
  table.missing_.resize(max_length);
  table.min_.resize(max_length);
  table.rows_per_length_.resize(max_length);
  for (int n = 1; n <= max_length; ++n) {
    std::vector<double>& row = values[n - 1];
    if (row.size() != table.index_->Size(n)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "table %s: length %d has %d values, expected %d normalized strings",
          table.name_, n, row.size(), table.index_->Size(n)));
    }
    double max = -1, min = std::numeric_limits<double>::infinity();
    uint64_t present = 0;
    std::vector<bool>& mask = table.present_[n - 1];
    mask.assign(row.size(), false);
    for (size_t i = 0; i < row.size(); ++i) {
      if (std::isnan(row[i])) continue;
      if (!std::isfinite(row[i]) || row[i] < 0) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "table %s: length %d string #%d has value %g; CTM values must be "
            "finite and >= 0",
            table.name_, n, i, row[i]));
      }
      mask[i] = true;
      ++present;
      max = std::max(max, row[i]);
      min = std::min(min, row[i]);
    }
    if (present == 0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "table %s: no string of length %d; every length 1..%d needs values",
          table.name_, n, max_length));
    }
    const double missing = max + 1.0;
    for (double& v : row) {
      if (std::isnan(v)) v = missing;
    }
    table.missing_[n - 1] = missing;
    table.min_[n - 1] = min;
    table.rows_per_length_[n - 1] = present;
    table.rows_ += present;
  }
  table.values_ = std::move(values);
  return table;
}

}  // namespace kplan

#include "core/ctm/counts_to_table.h"

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "absl/status/status.h"

namespace kplan::ctm {

uint64_t ClassSize(int alphabet, int distinct) {
  uint64_t size = 1;
  for (int i = 0; i < distinct; ++i) size *= alphabet - i;
  return size;
}

absl::StatusOr<CtmTable> CountsToTable(const OutputCounts& counts,
                                       std::string name,
                                       CtmProvenance provenance) {
  if (counts.halting_weight() == 0) {
    return absl::FailedPreconditionError(
        "no machine halted: there is no output distribution to convert");
  }
  const NormalizedIndex& index = counts.index();
  const int m = index.alphabet();
  const double log_halting =
      std::log2(static_cast<double>(counts.halting_weight()));
  std::vector<std::vector<double>> values;
  Symbol s[NormalizedIndex::kMaxLength];
  for (int n = 1; n <= index.max_length(); ++n) {
    std::vector<double> row(index.Size(n),
                            std::numeric_limits<double>::quiet_NaN());
    bool any = false;
    for (uint32_t i = 0; i < row.size(); ++i) {
      const uint64_t c = counts.ClassCount(n, i);
      if (c == 0) continue;
      index.StringAt(n, i, s);
      int distinct = 0;
      for (int j = 0; j < n; ++j) distinct = std::max<int>(distinct, s[j] + 1);
      row[i] = log_halting +
               std::log2(static_cast<double>(ClassSize(m, distinct))) -
               std::log2(static_cast<double>(c));
      any = true;
    }
    if (!any) break;
    values.push_back(std::move(row));
  }
  return CtmTable::FromValues(std::move(name), m, std::move(values),
                              std::move(provenance));
}

}  // namespace kplan::ctm

#include "core/ctm/counts_to_table.h"

#include <utility>
#include <vector>

namespace kplan::ctm {

CtmCounts ToCtmCounts(const OutputCounts& counts, CtmProvenance provenance) {
  CtmCounts c;
  c.index = counts.shared_index();
  c.counts.resize(counts.max_length());
  for (int n = 1; n <= counts.max_length(); ++n) {
    c.counts[n - 1] = counts.class_counts(n);
  }
  c.halting_weight = counts.halting_weight();
  c.too_long_weight = counts.too_long_weight();
  c.provenance = std::move(provenance);
  return c;
}

absl::StatusOr<CtmTable> CountsToTable(const OutputCounts& counts,
                                       std::string name,
                                       CtmProvenance provenance) {
  return CtmTable::FromCounts(std::move(name),
                              ToCtmCounts(counts, std::move(provenance)));
}

}  // namespace kplan::ctm

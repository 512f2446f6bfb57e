// CtmCounts: the integer output counts a CTM table's values are derived from.
//
// counts[n-1][i] is the number of halting machines (weighted by the exact
// symmetries the build used) whose output is a labeling of normalized string
// i of length n; halting_weight is the denominator of the distribution, so
//   CTM(class) = -log2(count / (|class| * halting_weight)),
// |class| = m! / (m - k)! labelings for k distinct symbols: the average of D
// over the labelings, as the published tables store it. Counts of disjoint
// samples of one machine space add up, which is what makes tables mergeable
// (core/ctm/merge_counts.h).
//
// A plain value; copy or move it freely.
#ifndef KPLAN_CORE_COMPLEXITY_CTM_COUNTS_H_
#define KPLAN_CORE_COMPLEXITY_CTM_COUNTS_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "core/complexity/ctm_table.h"
#include "core/complexity/normalized_index.h"

namespace kplan {

struct CtmCounts {
  std::shared_ptr<const NormalizedIndex> index;
  std::vector<std::vector<uint64_t>> counts;  // [length-1][class]
  uint64_t halting_weight = 0;
  uint64_t too_long_weight = 0;  // halting outputs longer than max_length
  CtmProvenance provenance;

  int alphabet() const { return index->alphabet(); }
  int max_length() const { return index->max_length(); }
};

// Number of labelings over `alphabet` symbols of a string with `distinct`
// distinct symbols.
uint64_t CtmClassSize(int alphabet, int distinct);

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_CTM_COUNTS_H_

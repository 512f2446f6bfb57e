// Conversion of output counts into a CTM table.
//
// CTM(class) = -log2( count(class) / (|class| * halting_weight) ), where
// count(class) sums the counts of every labeling of the class and |class| =
// m! / (m - k)! is the number of its labelings (k distinct symbols): the
// value is the average of D over the labelings, as the published tables
// store it. Classes never produced are absent (NaN). The table keeps lengths
// 1..L for the largest L at which every length has a produced class, since a
// CtmTable needs values at each length.
#ifndef KPLAN_CORE_CTM_COUNTS_TO_TABLE_H_
#define KPLAN_CORE_CTM_COUNTS_TO_TABLE_H_

#include <string>

#include "absl/status/statusor.h"
#include "core/complexity/ctm_table.h"
#include "core/ctm/output_counts.h"

namespace kplan::ctm {

// Number of labelings over `alphabet` symbols of a string with `distinct`
// distinct symbols.
uint64_t ClassSize(int alphabet, int distinct);

// FAILED_PRECONDITION if nothing halted.
absl::StatusOr<CtmTable> CountsToTable(const OutputCounts& counts,
                                       std::string name,
                                       CtmProvenance provenance);

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_COUNTS_TO_TABLE_H_

// Conversion of an OutputCounts accumulator into counts and into a CTM table
// (the formula is CtmTable::FromCounts, core/complexity/ctm_counts.h).
#ifndef KPLAN_CORE_CTM_COUNTS_TO_TABLE_H_
#define KPLAN_CORE_CTM_COUNTS_TO_TABLE_H_

#include <string>

#include "absl/status/statusor.h"
#include "core/complexity/ctm_counts.h"
#include "core/complexity/ctm_table.h"
#include "core/ctm/output_counts.h"

namespace kplan::ctm {

// The class counts of `counts` (not per-string counts) with `provenance`.
CtmCounts ToCtmCounts(const OutputCounts& counts, CtmProvenance provenance);

// FAILED_PRECONDITION if nothing halted.
absl::StatusOr<CtmTable> CountsToTable(const OutputCounts& counts,
                                       std::string name,
                                       CtmProvenance provenance);

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_COUNTS_TO_TABLE_H_

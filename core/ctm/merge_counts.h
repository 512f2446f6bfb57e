// Merging CTM counts from disjoint samples of one machine space.
//
// Counts add: a table built from machines A and one built from machines B
// (same space, step limit, lengths and mirroring; A and B disjoint) merge
// into exactly the table built from A and B at once, provenance included
// (adjacent ranges of one seed join, and the source text is derived from
// the ranges), so N shards of a run merge into that run's file byte for
// byte. Merging refuses, with the reason, anything that would count a
// machine twice or mix distributions.
#ifndef KPLAN_CORE_CTM_MERGE_COUNTS_H_
#define KPLAN_CORE_CTM_MERGE_COUNTS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/complexity/ctm_counts.h"
#include "core/complexity/ctm_table.h"

namespace kplan::ctm {

struct CountsPart {
  std::string name;  // for error messages (a file name)
  CtmCounts counts;
};

// FAILED_PRECONDITION, naming the parts and the reason, for exhaustive
// counts, different spaces/step limits/lengths/mirroring, or overlapping
// sample ranges; INVALID_ARGUMENT for no parts.
absl::StatusOr<CtmCounts> MergeCtmCounts(std::vector<CountsPart> parts);

// Counts recovered from a version-1 sampled table, which stores values
// only: count = halting_weight * |class| / 2^value, rounded, accepted only
// if every value recomputed from the counts is bit-identical to the stored
// one (so nothing is approximated). The table must record its samples
// (machines [0, samples) of its seed, as every version-1 sampled build
// ran) and halting count. FAILED_PRECONDITION, with the reason, otherwise.
absl::StatusOr<CtmCounts> RecoverCounts(const CtmTable& table);

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_MERGE_COUNTS_H_

// Numeric safety of the objective R - beta * K: the rule, in one place, that
// keeps every objective, search priority and SCAP value finite.
//
// K of any sequence of n symbols is at most MaxComplexityBits(n): BDM sums,
// over at most n distinct blocks, a CTM value (at most the table's largest
// value for the block's length, the "absent" value) plus log2 of the
// block's count (at most log2 n). With |R| <= reward_bound (the automaton's
// sum of per-step largest |reward|), requiring
//     beta * MaxComplexityBits(n) + 2 * reward_bound <= kMaxObjective
// keeps R - beta K, the regret V_0 - R (the Psi solver's priority) plus
// beta times a bound, and their sums finite with room to spare.
#ifndef KPLAN_CORE_PLANNING_OBJECTIVE_BOUNDS_H_
#define KPLAN_CORE_PLANNING_OBJECTIVE_BOUNDS_H_

#include <cstdint>
#include <string_view>

#include "absl/status/status.h"
#include "core/complexity/bdm.h"
#include "core/complexity/ctm_table.h"

namespace kplan {

// 2^1000, far below DBL_MAX (about 2^1024).
inline constexpr double kMaxObjective = 0x1p1000;

// Upper bound on BDM(x) for every x of `length` symbols. REQUIRES: config
// valid for table, length >= 0.
double MaxComplexityBits(const CtmTable& table, const BdmConfig& config,
                         int64_t length);

// INVALID_ARGUMENT naming `field` unless beta is finite, >= 0 and
// beta * max_bits + 2 * reward_bound <= kMaxObjective; the message gives the
// largest beta accepted.
absl::Status CheckBeta(double beta, double max_bits, double reward_bound,
                       std::string_view field);

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_OBJECTIVE_BOUNDS_H_

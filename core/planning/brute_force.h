// Brute-force reference for tiny instances: enumerates every action sequence
// a_0..a_T (all of A^(T+1), or only those made of optimal actions) and scores
// each with its total reward and BDM. Used by tests to check the searches.
//
// Plain functions; thread-compatible.
#ifndef KPLAN_CORE_PLANNING_BRUTE_FORCE_H_
#define KPLAN_CORE_PLANNING_BRUTE_FORCE_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/automaton/automaton.h"
#include "core/complexity/bdm.h"
#include "core/planning/dynamic_programming.h"

namespace kplan {

struct ScoredSequence {
  std::vector<int> actions;
  double reward = 0;
  double complexity = 0;  // BDM (0 if the partition yields no block)
};

struct BruteForceOptions {
  // Non-null: only sequences whose every action is in Pi(t, s_t).
  const DpSolution* optimal_only = nullptr;
  // RESOURCE_EXHAUSTED beyond this many sequences.
  int64_t max_sequences = int64_t{1} << 22;
};

// In lexicographic order of the actions. INVALID_ARGUMENT for a bad start or
// an estimator whose alphabet is smaller than the number of actions.
absl::StatusOr<std::vector<ScoredSequence>> EnumerateSequences(
    const Automaton& automaton, const BdmEstimator& estimator, StateId start,
    const BruteForceOptions& options = {});

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_BRUTE_FORCE_H_

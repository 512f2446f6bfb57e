#include "core/planning/brute_force.h"

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/complexity/symbols.h"

namespace kplan {

absl::StatusOr<std::vector<ScoredSequence>> EnumerateSequences(
    const Automaton& automaton, const BdmEstimator& estimator, StateId start,
    const BruteForceOptions& options) {
  if (absl::Status s = automaton.CheckStart(start, "start"); !s.ok()) return s;
  if (automaton.num_actions() > estimator.table().alphabet()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "table alphabet must be >= the number of actions %d, got %d",
        automaton.num_actions(), estimator.table().alphabet()));
  }
  const int steps = automaton.steps();
  const int m = automaton.num_actions();
  std::vector<ScoredSequence> out;
  // Iterative depth-first enumeration: action[t] is the action at depth t,
  // -1 before the first one is tried.
  std::vector<int> action(steps, -1);
  std::vector<StateId> state(steps + 1, start);
  std::vector<double> reward(steps + 1, 0.0);
  std::vector<Symbol> symbols(steps);
  int t = 0;
  while (t >= 0) {
    int a = action[t] + 1;
    while (a < m && options.optimal_only != nullptr &&
           !options.optimal_only->IsOptimal(t, state[t], a)) {
      ++a;
    }
    if (a >= m) {
      action[t] = -1;
      --t;
      continue;
    }
    action[t] = a;
    symbols[t] = static_cast<Symbol>(a);
    reward[t + 1] = reward[t] + automaton.Reward(t, state[t], a);
    state[t + 1] = automaton.Next(t, state[t], a);
    if (t + 1 < steps) {
      ++t;
      continue;
    }
    if (static_cast<int64_t>(out.size()) >= options.max_sequences) {
      return absl::ResourceExhaustedError(absl::StrFormat(
          "more than max_sequences = %d sequences", options.max_sequences));
    }
    ScoredSequence& seq = out.emplace_back();
    seq.actions = action;
    seq.reward = reward[steps];
    seq.complexity = estimator.EstimateUnchecked(symbols);
  }
  return out;
}

}  // namespace kplan

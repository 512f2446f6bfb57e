#include "core/planning/dynamic_programming.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace kplan {

absl::StatusOr<DpSolution> DpSolution::Solve(const Automaton& automaton,
                                             DpOptions options) {
  if (!(options.tolerance >= 0 && options.tolerance < 1)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "tolerance must be in [0, 1), got %g", options.tolerance));
  }
  DpSolution dp;
  dp.horizon_ = automaton.horizon();
  dp.num_states_ = automaton.num_states();
  dp.num_actions_ = automaton.num_actions();
  dp.tolerance_ = options.tolerance;
  const size_t n = static_cast<size_t>(dp.num_states_);
  const int m = dp.num_actions_;
  dp.values_.assign((static_cast<size_t>(dp.horizon_) + 2) * n, 0.0);
  dp.masks_.assign((static_cast<size_t>(dp.horizon_) + 1) * n, 0);
  for (int t = dp.horizon_; t >= 0; --t) {
    const StateId* next = automaton.NextRow(t);
    const double* reward = automaton.RewardRow(t);
    const double* v_next = &dp.values_[(t + 1) * n];
    double* v = &dp.values_[t * n];
    uint64_t* mask = &dp.masks_[t * n];
    for (size_t s = 0; s < n; ++s) {
      const size_t row = s * m;
      double best = -std::numeric_limits<double>::infinity();
      for (int a = 0; a < m; ++a) {
        best = std::max(best, reward[row + a] + v_next[next[row + a]]);
      }
      const double threshold =
          best - options.tolerance * std::max(1.0, std::fabs(best));
      uint64_t bits = 0;
      for (int a = 0; a < m; ++a) {
        if (reward[row + a] + v_next[next[row + a]] >= threshold) {
          bits |= uint64_t{1} << a;
        }
      }
      v[s] = best;
      mask[s] = bits;
    }
  }
  return dp;
}

uint64_t CountOptimalSequences(const Automaton& automaton, const DpSolution& dp,
                               StateId start) {
  const size_t n = static_cast<size_t>(automaton.num_states());
  const int m = automaton.num_actions();
  std::vector<uint64_t> count(n, 1), next_count(n);
  for (int t = automaton.horizon(); t >= 0; --t) {
    for (size_t s = 0; s < n; ++s) {
      uint64_t total = 0;
      const uint64_t mask = dp.OptimalMask(t, static_cast<StateId>(s));
      for (int a = 0; a < m; ++a) {
        if (!((mask >> a) & 1)) continue;
        const uint64_t c = count[automaton.Next(t, s, a)];
        total = (total > UINT64_MAX - c) ? UINT64_MAX : total + c;
      }
      next_count[s] = total;
    }
    count.swap(next_count);
  }
  return count[start];
}

}  // namespace kplan

#include "core/planning/dynamic_programming.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace kplan {

absl::StatusOr<DpSolution> DpSolution::Solve(const Automaton& automaton,
                                             DpOptions options,
                                             WorkBudget* budget) {
  if (!(options.tolerance >= 0 && options.tolerance < 1)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "tolerance must be in [0, 1), got %g", options.tolerance));
  }
  if (absl::Status s = ChargeBudget(
          budget,
          BytesFor(automaton.num_states(), automaton.horizon(),
                   automaton.num_actions(), options.keep_all_values),
          "dynamic programming");
      !s.ok()) {
    return s;
  }
  DpSolution dp;
  dp.horizon_ = automaton.horizon();
  dp.num_states_ = automaton.num_states();
  dp.num_actions_ = automaton.num_actions();
  dp.tolerance_ = options.tolerance;
  dp.has_all_values_ = options.keep_all_values;
  const int width = MaskBytes(dp.num_actions_);
  dp.mask_shift_ = std::countr_zero(static_cast<unsigned>(width));
  dp.entry_mask_ =
      width == kMaskWord ? ~uint64_t{0} : (uint64_t{1} << (8 * width)) - 1;
  const size_t n = static_cast<size_t>(dp.num_states_);
  const size_t layers =
      options.keep_all_values ? static_cast<size_t>(dp.horizon_) + 2 : 2;
  dp.values_.assign(layers * n, 0.0);
  dp.masks_.assign(
      (static_cast<size_t>(dp.horizon_) + 1) * n * width + (kMaskWord - width),
      0);
  absl::Status st;
  switch (width) {
    case 1:
      st = dp.SolveLayers<uint8_t>(automaton, options.tolerance, budget);
      break;
    case 2:
      st = dp.SolveLayers<uint16_t>(automaton, options.tolerance, budget);
      break;
    case 4:
      st = dp.SolveLayers<uint32_t>(automaton, options.tolerance, budget);
      break;
    default:
      st = dp.SolveLayers<uint64_t>(automaton, options.tolerance, budget);
      break;
  }
  if (!st.ok()) return st;
  return dp;
}

template <typename Mask>
absl::Status DpSolution::SolveLayers(const Automaton& automaton,
                                     double tolerance, WorkBudget* budget) {
  const size_t n = static_cast<size_t>(num_states_);
  const int m = num_actions_;
  // A layer is |S| * |A| steps; poll about every 2^16.
  const size_t poll_states = std::max<size_t>(1, (size_t{1} << 16) / m);
  size_t until_poll = 1;  // poll before the first state, too
  for (int t = horizon_; t >= 0; --t) {
    const StateId* next = automaton.NextRow(t);
    const double* reward = automaton.RewardRow(t);
    // Rolling layers: V_t in layer t % 2, so V_0 ends in layer 0 and the
    // untouched zeros of layer (T + 1) % 2 are V_{T+1}.
    const size_t v_layer = has_all_values_ ? t : t & 1;
    const size_t v_next_layer = has_all_values_ ? t + 1 : (t + 1) & 1;
    const double* v_next = &values_[v_next_layer * n];
    double* v = &values_[v_layer * n];
    uint8_t* mask = &masks_[static_cast<size_t>(t) * n * sizeof(Mask)];
    for (size_t s = 0; s < n; ++s) {
      if (--until_poll == 0) {
        until_poll = poll_states;
        if (absl::Status st = CheckBudget(budget); !st.ok()) return st;
      }
      const size_t row = s * m;
      double best = -std::numeric_limits<double>::infinity();
      for (int a = 0; a < m; ++a) {
        best = std::max(best, reward[row + a] + v_next[next[row + a]]);
      }
      const double threshold =
          best - tolerance * std::max(1.0, std::fabs(best));
      uint64_t bits = 0;
      for (int a = 0; a < m; ++a) {
        if (reward[row + a] + v_next[next[row + a]] >= threshold) {
          bits |= uint64_t{1} << a;
        }
      }
      v[s] = best;
      // memcpy, not a Mask* store: the buffer holds bytes (aliasing).
      const Mask narrow = static_cast<Mask>(bits);
      std::memcpy(mask + s * sizeof(Mask), &narrow, sizeof(Mask));
    }
  }
  return absl::OkStatus();
}

OptimalSequenceCount CountOptimalSequences(const Automaton& automaton,
                                           const DpSolution& dp,
                                           StateId start) {
  const size_t n = static_cast<size_t>(automaton.num_states());
  const int m = automaton.num_actions();
  // Exact counts saturate. Next to them each state's count is kept as
  // mantissa * 2^exponent with a 64-bit exponent of its own: counts of
  // different states can differ by more than a double's range (a state that
  // cannot reach the goal lets every action tie), so one shared scale would
  // underflow the small ones.
  struct Scaled {
    double mantissa;  // in [0.5, 1)
    int64_t exponent;
  };
  // Exponent of a zero count: far below any real one, far from overflow.
  constexpr int64_t kZeroExponent = -(int64_t{1} << 40);
  std::vector<uint64_t> count(n, 1), next_count(n);
  std::vector<Scaled> approx(n, Scaled{0.5, 1}), next_approx(n);
  for (int t = automaton.horizon(); t >= 0; --t) {
    for (size_t s = 0; s < n; ++s) {
      uint64_t total = 0;
      int64_t top = std::numeric_limits<int64_t>::min();
      const uint64_t mask = dp.OptimalMask(t, static_cast<StateId>(s));
      for (int a = 0; a < m; ++a) {
        if (!((mask >> a) & 1)) continue;
        const StateId next = automaton.Next(t, s, a);
        const uint64_t c = count[next];
        total = (total > UINT64_MAX - c) ? UINT64_MAX : total + c;
        top = std::max(top, approx[next].exponent);
      }
      double sum = 0;  // in units of 2^top; at most m <= 64 terms below 1
      for (int a = 0; a < m; ++a) {
        if (!((mask >> a) & 1)) continue;
        const Scaled& c = approx[automaton.Next(t, s, a)];
        const int64_t shift = c.exponent - top;  // <= 0
        if (shift > -1100) {
          sum += std::ldexp(c.mantissa, static_cast<int>(shift));
        }
      }
      next_count[s] = total;
      if (sum == 0) {  // no optimal action (not produced by Solve)
        next_approx[s] = Scaled{0, kZeroExponent};
        continue;
      }
      int e = 0;
      const double mantissa = std::frexp(sum, &e);
      next_approx[s] = Scaled{mantissa, top + e};
    }
    count.swap(next_count);
    approx.swap(next_approx);
  }
  const Scaled& c = approx[start];
  return {count[start],
          std::log2(c.mantissa) + static_cast<double>(c.exponent)};
}

}  // namespace kplan

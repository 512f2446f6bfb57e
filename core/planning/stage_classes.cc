#include "core/planning/stage_classes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/budget/budgeted_sort.h"
#include "core/complexity/symbols.h"

namespace kplan {

int64_t StageClasses::Count(int num_actions, int length) {
  // S(n, d) = d * S(n - 1, d) + S(n - 1, d - 1); row n = length. The values
  // for length <= 16 stay below 2^40, so only the sum can saturate.
  int64_t row[kMaxLength + 1] = {1};
  for (int n = 1; n <= length; ++n) {
    for (int d = n; d >= 1; --d) row[d] = d * row[d] + row[d - 1];
    row[0] = 0;
  }
  int64_t total = 0;
  for (int d = 1; d <= std::min(num_actions, length); ++d) total += row[d];
  return total;
}

absl::StatusOr<StageClasses> StageClasses::Create(const BdmEstimator& estimator,
                                                  int num_actions, int length,
                                                  int64_t max_classes,
                                                  WorkBudget* budget) {
  if (length < 1 || length > kMaxLength) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "stage length must be in 1..%d, got %d", kMaxLength, length));
  }
  if (num_actions < 1 || num_actions > estimator.table().alphabet()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "num_actions must be in 1..%d (the table alphabet), got %d",
        estimator.table().alphabet(), num_actions));
  }
  const int64_t count = Count(num_actions, length);
  if (count > max_classes) {
    return absl::ResourceExhaustedError(absl::StrFormat(
        "%d classes of length %d over %d actions, more than max_classes = %d",
        count, length, num_actions, max_classes));
  }
  if (absl::Status st =
          ChargeBudget(budget, count * 16, "enumerating stage classes");
      !st.ok()) {
    return st;
  }
  StageClasses c;
  c.length_ = length;
  c.num_actions_ = num_actions;
  c.labelings_[0] = 1;
  for (int d = 1; d <= 16; ++d) {
    c.labelings_[d] =
        d <= num_actions ? c.labelings_[d - 1] * (num_actions - d + 1) : 0;
  }
  c.total_ = 1;
  for (int i = 0; i < length; ++i) {
    c.total_ = c.total_ > UINT64_MAX / num_actions ? UINT64_MAX
                                                   : c.total_ * num_actions;
  }
  // Restricted growth strings with at most num_actions labels.
  std::vector<std::pair<double, SequenceCode>> all;
  all.reserve(static_cast<size_t>(count));
  Symbol s[kMaxLength];
  bool stop = false;
  BudgetTicker ticker(budget);
  // gen(i, k): fill s[i..) after a prefix using k labels.
  std::function<void(int, int)> gen = [&](int i, int k) {
    if (stop) return;
    if (i == length) {
      if (!ticker.Tick()) {
        stop = true;
        return;
      }
      SequenceCode code = 0;
      for (int j = 0; j < length; ++j) code = (code << 4) | s[j];
      all.emplace_back(
          estimator.EstimateUnchecked(absl::MakeConstSpan(s, length)), code);
      return;
    }
    const int top = std::min(k, num_actions - 1);
    for (int v = 0; v <= top; ++v) {
      s[i] = static_cast<Symbol>(v);
      gen(i + 1, std::max(k, v + 1));
    }
  };
  gen(0, 0);
  if (stop) return ticker.status();
  if (absl::Status st = SortWithBudget(all, budget); !st.ok()) return st;
  if (absl::Status st =
          ChargeBudget(budget, count * kBytesPerClass, "storing stage classes");
      !st.ok()) {
    return st;
  }
  c.codes_.reserve(all.size());
  c.complexity_.reserve(all.size());
  c.distinct_.reserve(all.size());
  c.cumulative_.reserve(all.size());
  uint64_t running = 0;
  for (const auto& [k, code] : all) {
    int d = 0;
    for (int j = 0; j < length; ++j)
      d = std::max(d, CodeSymbol(code, length, j) + 1);
    c.codes_.push_back(code);
    c.complexity_.push_back(k);
    c.distinct_.push_back(static_cast<uint8_t>(d));
    running += c.labelings_[d];
    c.cumulative_.push_back(running);
  }
  all.clear();
  all.shrink_to_fit();
  if (budget != nullptr) budget->Release(count * 16);
  return c;
}

size_t StageClasses::ClassesAtMost(double limit) const {
  return static_cast<size_t>(
      std::upper_bound(complexity_.begin(), complexity_.end(), limit) -
      complexity_.begin());
}

uint64_t StageClasses::SequencesAtMost(double limit) const {
  const size_t n = ClassesAtMost(limit);
  return n == 0 ? 0 : cumulative_[n - 1];
}

double StageClasses::LimitForCount(uint64_t count) const {
  const auto it =
      std::lower_bound(cumulative_.begin(), cumulative_.end(), count);
  if (it == cumulative_.end()) return std::numeric_limits<double>::infinity();
  return complexity_[it - cumulative_.begin()];
}

void StageClasses::ForEachLabeling(
    size_t i, const std::function<void(SequenceCode)>& fn) const {
  const SequenceCode cls = codes_[i];
  const int d = distinct_[i];
  int map[16];
  bool used[16] = {};
  // Depth-first over injective maps label -> action, lexicographic in the
  // actions given to labels 0, 1, ...; labels appear in order in the class,
  // so this is lexicographic order of the resulting sequences.
  std::function<void(int)> assign = [&](int label) {
    if (label == d) {
      SequenceCode code = 0;
      for (int j = 0; j < length_; ++j) {
        code = (code << 4) |
               static_cast<SequenceCode>(map[CodeSymbol(cls, length_, j)]);
      }
      fn(code);
      return;
    }
    for (int a = 0; a < num_actions_; ++a) {
      if (used[a]) continue;
      used[a] = true;
      map[label] = a;
      assign(label + 1);
      used[a] = false;
    }
  };
  assign(0);
}

size_t StageClasses::bytes() const {
  return codes_.capacity() * sizeof(SequenceCode) +
         complexity_.capacity() * sizeof(double) + distinct_.capacity() +
         cumulative_.capacity() * sizeof(uint64_t);
}

}  // namespace kplan

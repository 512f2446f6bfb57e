// SortWithBudget: std::sort for vectors too large to sort between two
// budget polls (tens of millions of stage classes or codes take seconds).
//
// Sorts runs of kRun elements, then merges runs pairwise through a buffer
// of the same size (charged to the budget first), polling the budget after
// every run and every few thousand merged elements. The result equals
// std::sort's whenever `less` is a strict total order on the values (equal
// elements are indistinguishable). On a budget stop the vector holds its
// elements in an unspecified order and the stop status is returned.
#ifndef KPLAN_CORE_BUDGET_BUDGETED_SORT_H_
#define KPLAN_CORE_BUDGET_BUDGETED_SORT_H_

#include <algorithm>
#include <cstddef>
#include <vector>

#include "absl/status/status.h"
#include "core/budget/work_budget.h"

namespace kplan {

template <typename T, typename Less = std::less<T>>
absl::Status SortWithBudget(std::vector<T>& v, WorkBudget* budget,
                            Less less = Less()) {
  constexpr size_t kRun = size_t{1} << 16;
  const size_t n = v.size();
  for (size_t begin = 0; begin < n; begin += kRun) {
    std::sort(v.begin() + begin, v.begin() + std::min(n, begin + kRun), less);
    if (absl::Status s = CheckBudget(budget); !s.ok()) return s;
  }
  if (n <= kRun) return absl::OkStatus();
  const int64_t buffer_bytes = static_cast<int64_t>(n * sizeof(T));
  if (absl::Status s = ChargeBudget(budget, buffer_bytes, "sorting"); !s.ok()) {
    return s;
  }
  std::vector<T> buffer(n);
  BudgetTicker ticker(budget);
  absl::Status status;
  std::vector<T>* from = &v;
  std::vector<T>* to = &buffer;
  for (size_t width = kRun; width < n && status.ok(); width *= 2) {
    for (size_t begin = 0; begin < n && status.ok(); begin += 2 * width) {
      const size_t mid = std::min(n, begin + width);
      const size_t end = std::min(n, begin + 2 * width);
      size_t i = begin, j = mid, k = begin;
      const T* a = from->data();
      T* out = to->data();
      while (i < mid && j < end) {
        // Stable: an element of the left run goes first among equals.
        out[k++] = less(a[j], a[i]) ? a[j++] : a[i++];
        if (!ticker.Tick()) break;
      }
      status = ticker.status();
      if (!status.ok()) break;
      std::copy(a + i, a + mid, out + k);
      k += mid - i;
      std::copy(a + j, a + end, out + k);
    }
    std::swap(from, to);
  }
  if (status.ok() && from != &v) v.swap(buffer);
  buffer.clear();
  buffer.shrink_to_fit();
  if (budget != nullptr) budget->Release(buffer_bytes);
  return status;
}

}  // namespace kplan

#endif  // KPLAN_CORE_BUDGET_BUDGETED_SORT_H_

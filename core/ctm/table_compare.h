// Comparison of two CTM tables over the same alphabet: Spearman rank
// correlation and mean absolute difference over the strings present in both
// (per length and pooled over all lengths), and each table's coverage.
//
// Pure functions of const tables; safe to call from any thread.
#ifndef KPLAN_CORE_CTM_TABLE_COMPARE_H_
#define KPLAN_CORE_CTM_TABLE_COMPARE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/complexity/ctm_table.h"

namespace kplan::ctm {

struct LengthComparison {
  int length = 0;          // 0 for the pooled figures
  uint64_t classes = 0;    // normalized strings of this length
  uint64_t present_a = 0;  // present in table A
  uint64_t present_b = 0;
  uint64_t shared = 0;  // present in both
  double spearman = 0;  // NaN if fewer than 2 shared or no variance
  double mean_abs_diff = 0;
};

struct TableComparison {
  std::vector<LengthComparison> lengths;  // 1..min(max lengths)
  LengthComparison overall;
};

// Spearman's rho with average ranks for ties; NaN if undefined.
// REQUIRES: x.size() == y.size().
double SpearmanCorrelation(absl::Span<const double> x,
                           absl::Span<const double> y);

// INVALID_ARGUMENT if the alphabets differ.
absl::StatusOr<TableComparison> CompareTables(const CtmTable& a,
                                              const CtmTable& b);

// Human-readable table of a comparison.
std::string FormatComparison(const TableComparison& c);

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_TABLE_COMPARE_H_

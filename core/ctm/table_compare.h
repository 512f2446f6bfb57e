// Comparison of two CTM tables over the same alphabet: Spearman rank
// correlation and mean absolute difference over the strings present in both
// (per length and pooled over all lengths), each table's coverage, and how
// far apart the BDM values they give to random sequences are.
//
// Pure functions of const tables; safe to call from any thread.
#ifndef KPLAN_CORE_CTM_TABLE_COMPARE_H_
#define KPLAN_CORE_CTM_TABLE_COMPARE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/complexity/bdm.h"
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

// Random sequences for comparing BDM values. kUniform: symbols uniform, so
// almost every long block is one of the most complex strings. kStructured:
// like the published reference vectors and like plans, a third each of
// uniform symbols over a random subset of 1..m symbols, periodic sequences
// (period 1..12, a uniform pattern) and runs (uniform symbols, run lengths
// geometric with a mean drawn from 1..8).
enum class SequenceKind { kUniform, kStructured };

// BDM of random sequences under both tables: `sequences` sequences with
// lengths uniform in 1..max_length, drawn from Rng(seed, 0)
// (core/ctm/random.h), so the set is fixed by (alphabet, kind, count,
// length, seed).
struct BdmAgreement {
  SequenceKind kind = SequenceKind::kUniform;
  int sequences = 0;
  int max_length = 0;
  uint64_t seed = 0;
  BdmConfig config;
  double mean_abs_diff = 0;
  double max_abs_diff = 0;
  double mean_a = 0;  // mean BDM under each table
  double mean_b = 0;
};

// INVALID_ARGUMENT if the alphabets differ or the config does not suit
// both tables.
absl::StatusOr<BdmAgreement> CompareBdm(std::shared_ptr<const CtmTable> a,
                                        std::shared_ptr<const CtmTable> b,
                                        const BdmConfig& config,
                                        SequenceKind kind, int sequences,
                                        int max_length, uint64_t seed);

// Human-readable table of a comparison.
std::string FormatComparison(const TableComparison& c);
std::string FormatBdmAgreement(const BdmAgreement& a);

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_TABLE_COMPARE_H_

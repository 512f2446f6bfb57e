// CtmTable: CTM complexities (bits) of every normalized string of length
// 1..max_length over an alphabet of m symbols.
//
// Values are stored densely per length, indexed by NormalizedIndex, so a
// lookup of any block (normalized or not) is allocation-free and O(length).
// A string absent from the source data gets that length's largest value plus
// one bit (the published convention); Present() tells which were absent.
//
// Immutable after construction; safe to share across threads (the server
// holds tables as std::shared_ptr<const CtmTable>).
#ifndef KPLAN_CORE_COMPLEXITY_CTM_TABLE_H_
#define KPLAN_CORE_COMPLEXITY_CTM_TABLE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/complexity/normalized_index.h"
#include "core/complexity/symbols.h"

namespace kplan {

// Machines [begin, end) of seed's random stream (sampled tables): the unit
// in which samples are split into shards and merged.
struct CtmSampleRange {
  uint64_t seed = 0;
  uint64_t begin = 0;
  uint64_t end = 0;
  friend bool operator==(const CtmSampleRange&,
                         const CtmSampleRange&) = default;
};

// Where a table's numbers come from; enough to reproduce it.
struct CtmProvenance {
  std::string method;  // "published", "exhaustive" or "sampled"
  int states = 0;      // Turing machine class (states, symbols); 0 if unknown
  int symbols = 0;
  uint64_t samples = 0;     // machines run (sampled) or enumerated
  uint64_t halting = 0;     // of which halted within the step limit
  uint64_t step_limit = 0;  // 0 if unknown
  uint64_t seed = 0;        // sampled runs only: the first range's seed
  std::string source;       // free text: command line, publication, file
  // Sampled tables with counts: each halting output was also recorded
  // reversed, and the machines behind the counts (sorted, disjoint, adjacent
  // ranges of one seed joined).
  bool mirrored = false;
  std::vector<CtmSampleRange> sample_ranges;
};

struct CtmCounts;

class CtmTable {
 public:
  // Builds a table from per-length value arrays: values[n-1] has
  // NormalizedIndex::Size(n) entries, NaN where a string is absent. Every
  // length must have at least one present value; values must be finite and
  // non-negative.
  static absl::StatusOr<CtmTable> FromValues(
      std::string name, int alphabet, std::vector<std::vector<double>> values,
      CtmProvenance provenance);
  // Values derived from integer counts (see ctm_counts.h); lengths 1..L for
  // the largest L at which every length has a produced class.
  // FAILED_PRECONDITION if nothing halted.
  static absl::StatusOr<CtmTable> FromCounts(std::string name,
                                             const CtmCounts& counts);
  // The same over an existing index (its max_length must be values.size()).
  static absl::StatusOr<CtmTable> FromValues(
      std::string name, std::shared_ptr<const NormalizedIndex> index,
      std::vector<std::vector<double>> values, CtmProvenance provenance);

  CtmTable(CtmTable&&) = default;
  CtmTable& operator=(CtmTable&&) = default;

  const std::string& name() const { return name_; }
  int alphabet() const { return index_->alphabet(); }
  int max_length() const { return index_->max_length(); }
  const CtmProvenance& provenance() const { return provenance_; }
  const NormalizedIndex& index() const { return *index_; }

  // Number of strings present in the source data (all lengths / one length).
  uint64_t rows() const { return rows_; }
  uint64_t rows(int length) const { return rows_per_length_[length - 1]; }

  // CTM bits of `block` (normalized on the fly).
  // REQUIRES: 1 <= block.size() <= max_length(), every symbol < alphabet().
  double Lookup(absl::Span<const Symbol> block) const {
    return values_[block.size() - 1][index_->IndexOf(block)];
  }
  // CTM bits of the normalized string `index` of `length`.
  double ValueAt(int length, uint32_t index) const {
    return values_[length - 1][index];
  }
  // Whether that string was present in the source data.
  bool Present(int length, uint32_t index) const {
    return present_[length - 1][index];
  }
  // Value given to absent strings of `length` (largest present + 1 bit).
  double MissingValue(int length) const { return missing_[length - 1]; }
  // Smallest value of `length`: a lower bound on any block of that length.
  double MinValue(int length) const { return min_[length - 1]; }

 private:
  CtmTable() = default;

  std::string name_;
  CtmProvenance provenance_;
  std::shared_ptr<const NormalizedIndex> index_;
  std::vector<std::vector<double>> values_;  // absent -> missing_
  std::vector<std::vector<bool>> present_;
  std::vector<double> missing_;
  std::vector<double> min_;
  std::vector<uint64_t> rows_per_length_;
  uint64_t rows_ = 0;
};

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_CTM_TABLE_H_

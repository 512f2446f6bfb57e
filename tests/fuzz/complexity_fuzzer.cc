// Fuzzes the complexity estimators over arbitrary symbol streams and
// configs: BdmEstimator (checked and unchecked), IncrementalBdm with its
// lower bounds, CompletionBound, and LZ76, on small synthetic CTM tables.
//
// Input: table, partition, block, min_length, shift, a symbol mode, then one
// byte per symbol (at most kMaxSymbols). Besides memory safety and UB it
// checks what the headers promise:
//  * Estimate() fails exactly for an invalid config, an empty sequence or a
//    symbol outside the alphabet, and then equals EstimateUnchecked() and
//    the sum of its terms;
//  * IncrementalBdm::Cost() of every prefix equals the BDM of that prefix;
//  * both LowerBound()s and CompletionBound::Bound() of every prefix are <=
//    the BDM of the whole sequence;
//  * LZ76 gives 1..n phrases for n symbols and its estimator agrees.
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/complexity/bdm.h"
#include "core/complexity/incremental_bdm.h"
#include "core/complexity/lz76.h"
#include "core/planning/completion_bound.h"
#include "fuzz/fuzz_input.h"
#include "support/test_tables.h"

namespace kplan::fuzz {
namespace {

constexpr size_t kMaxSymbols = 128;

// Alphabets 2, 4 (with absent strings) and 9; small enough to build at start.
const std::vector<std::shared_ptr<const CtmTable>>& Tables() {
  static const auto* tables = new std::vector<std::shared_ptr<const CtmTable>>{
      testing::MakeTestTable(2, 10, 11), testing::MakeTestTable(4, 7, 12, 5),
      testing::MakeTestTable(9, 5, 13, 3)};
  return *tables;
}

void CheckLz76(absl::Span<const Symbol> symbols, int alphabet) {
  const uint32_t phrases = Lz76Complexity(symbols);
  if (symbols.empty()) {
    FUZZ_CHECK(phrases == 0);
  } else {
    FUZZ_CHECK(phrases >= 1 && phrases <= symbols.size());
  }
  const Lz76Estimator lz(alphabet);
  const absl::StatusOr<double> estimate = lz.Estimate(symbols);
  const bool valid = !symbols.empty() && CheckSymbols(symbols, alphabet).ok();
  FUZZ_CHECK(estimate.ok() == valid);
  if (valid) FUZZ_CHECK(*estimate == phrases);
}

void CheckBdm(const std::shared_ptr<const CtmTable>& table,
              const BdmConfig& config, absl::Span<const Symbol> symbols) {
  const absl::Status valid_config = ValidateBdmConfig(config, *table);
  absl::StatusOr<BdmEstimator> bdm = BdmEstimator::Create(table, config);
  FUZZ_CHECK(bdm.ok() == valid_config.ok());
  absl::StatusOr<IncrementalBdm> incremental =
      IncrementalBdm::Create(table, config);
  FUZZ_CHECK(incremental.ok() == valid_config.ok());
  if (!bdm.ok()) return;

  std::vector<BdmTerm> terms;
  const absl::StatusOr<double> estimate = bdm->Estimate(symbols, &terms);
  const bool valid_symbols =
      !symbols.empty() && CheckSymbols(symbols, table->alphabet()).ok();
  FUZZ_CHECK(estimate.ok() == valid_symbols);
  if (!estimate.ok()) return;
  FUZZ_CHECK(std::isfinite(*estimate) && *estimate >= 0);
  const double unchecked = bdm->EstimateUnchecked(symbols);
  FUZZ_CHECK(Near(*estimate, unchecked));
  double sum = 0;
  for (const BdmTerm& t : terms) {
    FUZZ_CHECK(t.count >= 1);
    sum += t.ctm_bits + std::log2(static_cast<double>(t.count));
  }
  FUZZ_CHECK(Near(sum, *estimate));

  const uint32_t n = static_cast<uint32_t>(symbols.size());
  absl::StatusOr<CompletionBound> bound =
      CompletionBound::Create(table, config, n);
  FUZZ_CHECK_OK(bound);
  BdmPrefix prefix = incremental->Empty();
  for (uint32_t i = 0; i <= n; ++i) {
    if (i > 0) prefix = incremental->Extend(prefix, symbols[i - 1]);
    FUZZ_CHECK(prefix.length == i);
    const double cost = incremental->Cost(prefix);
    const double direct =
        i == 0 ? 0.0 : bdm->EstimateUnchecked(symbols.subspan(0, i));
    FUZZ_CHECK(Near(cost, direct));
    FUZZ_CHECK(incremental->LowerBound(prefix) <= unchecked + 1e-9);
    const double to_end = incremental->LowerBound(prefix, n);
    FUZZ_CHECK(to_end <= unchecked + 1e-9 * std::max(1.0, unchecked));
    const double completion = bound->Bound(*incremental, prefix);
    FUZZ_CHECK(completion <= unchecked + 1e-9 * std::max(1.0, unchecked));
  }
}

// One input: the entry point below runs it.
void FuzzOne(FuzzInput& in) {
  const auto& tables = Tables();
  const std::shared_ptr<const CtmTable>& table =
      tables[in.Byte() % tables.size()];
  BdmConfig config;
  const uint8_t partition = in.Byte();
  config.partition = partition % 3 == 0   ? Partition::kIgnore
                     : partition % 3 == 1 ? Partition::kRecursive
                                          : Partition::kCorrelated;
  // Mostly valid values, one past each edge now and then.
  config.block = in.RangeOrAny(0, table->max_length() + 1);
  // (block may be any int here, INT_MAX included: no block + 1.)
  config.min_length = in.RangeOrAny(0, config.block < table->max_length() + 1
                                           ? config.block + 1
                                           : table->max_length() + 2);
  config.shift = in.RangeOrAny(0, 20);
  // Symbol mode: in range of the table's alphabet, or any digit 0..9 (so
  // some are outside it), or raw bytes.
  const uint8_t mode = in.Byte() % 4;
  std::vector<Symbol> symbols;
  while (in.remaining() > 0 && symbols.size() < kMaxSymbols) {
    const uint8_t b = in.Byte();
    symbols.push_back(mode <= 1   ? b % table->alphabet()
                      : mode == 2 ? b % 10
                                  : b);
  }
  CheckLz76(symbols, table->alphabet());
  CheckBdm(table, config, symbols);
}

}  // namespace
}  // namespace kplan::fuzz

KPLAN_FUZZ_ENTRY_POINT(FuzzOne)

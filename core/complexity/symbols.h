// Symbols and digit strings: the alphabet every estimator and table speaks.
//
// A sequence is a span of Symbol values 0..m-1 for an alphabet of m symbols
// (2 <= m <= kMaxAlphabet). At the edges (files, the CLI, the API) sequences
// are digit strings, one decimal digit per symbol.
#ifndef KPLAN_CORE_COMPLEXITY_SYMBOLS_H_
#define KPLAN_CORE_COMPLEXITY_SYMBOLS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"

namespace kplan {

using Symbol = uint8_t;

inline constexpr int kMinAlphabet = 2;
inline constexpr int kMaxAlphabet = 9;

// Parses a digit string ("0120") into symbols. Every digit must be < alphabet.
// Errors name the offending character and its position.
absl::StatusOr<std::vector<Symbol>> ParseDigits(absl::string_view digits,
                                                int alphabet);

// Formats symbols as a digit string. REQUIRES: every symbol <= 9.
std::string FormatDigits(absl::Span<const Symbol> symbols);

// OK iff every symbol is < alphabet; otherwise INVALID_ARGUMENT naming the
// first offending position and value.
absl::Status CheckSymbols(absl::Span<const Symbol> symbols, int alphabet);

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_SYMBOLS_H_

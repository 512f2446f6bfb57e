// Symbols and digit strings: the alphabet every estimator and table speaks.
//
// A sequence is a span of Symbol values 0..m-1 for an alphabet of m symbols
// (2 <= m <= kMaxAlphabet). At the edges (files, the CLI, the API) sequences
// are digit strings, one decimal digit per symbol. The rules for both live
// here once; callers only add where the value came from (a field path).
#ifndef KPLAN_CORE_COMPLEXITY_SYMBOLS_H_
#define KPLAN_CORE_COMPLEXITY_SYMBOLS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"

namespace kplan {

using Symbol = uint8_t;

inline constexpr int kMinAlphabet = 2;
inline constexpr int kMaxAlphabet = 9;

// OK iff kMinAlphabet <= alphabet <= kMaxAlphabet; otherwise
// INVALID_ARGUMENT "alphabet must be in 2..9, got 12".
absl::Status CheckAlphabet(int alphabet);

// Parses a digit string ("0120") into symbols; every character must be a
// digit < alphabet. INVALID_ARGUMENT naming the first offending character
// (escaped) and its position: "symbol '2' at position 2 is outside the
// alphabet 0..1". REQUIRES: kMinAlphabet <= alphabet <= kMaxAlphabet.
absl::StatusOr<std::vector<Symbol>> ParseDigits(absl::string_view digits,
                                                int alphabet);
// The same into `out` (resized to digits.size(); its capacity is reused).
// On error `out` holds unspecified symbols.
absl::Status ParseDigits(absl::string_view digits, int alphabet,
                         std::vector<Symbol>* out);

// Formats symbols as a digit string. REQUIRES: every symbol <= 9.
std::string FormatDigits(absl::Span<const Symbol> symbols);
// The digit string of a sequence over `alphabet` symbols (e.g. an action
// sequence of an automaton with `alphabet` actions), or nullopt when the
// alphabet has no digit form (more than kMaxAlphabet symbols: no estimator
// reads such strings). REQUIRES: 0 <= every symbol < alphabet.
std::optional<std::string> FormatDigits(absl::Span<const int> symbols,
                                        int alphabet);

// OK iff every symbol is < alphabet; otherwise INVALID_ARGUMENT naming the
// first offending position and value.
absl::Status CheckSymbols(absl::Span<const Symbol> symbols, int alphabet);

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_SYMBOLS_H_

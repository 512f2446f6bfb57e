#include "core/complexity/symbols.h"

#include "absl/status/status.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace kplan {

absl::StatusOr<std::vector<Symbol>> ParseDigits(absl::string_view digits,
                                                int alphabet) {
  std::vector<Symbol> out;
  out.reserve(digits.size());
  for (size_t i = 0; i < digits.size(); ++i) {
    const char c = digits[i];
    if (c < '0' || c > '9' || c - '0' >= alphabet) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "character %s at position %d is not a digit 0..%d",
          absl::CHexEscape(absl::string_view(&c, 1)), i, alphabet - 1));
    }
    out.push_back(static_cast<Symbol>(c - '0'));
  }
  return out;
}

std::string FormatDigits(absl::Span<const Symbol> symbols) {
  std::string out(symbols.size(), '0');
  for (size_t i = 0; i < symbols.size(); ++i) out[i] = '0' + symbols[i];
  return out;
}

absl::Status CheckSymbols(absl::Span<const Symbol> symbols, int alphabet) {
  for (size_t i = 0; i < symbols.size(); ++i) {
    if (symbols[i] >= alphabet) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "symbol %d at position %d is outside the alphabet 0..%d", symbols[i],
          i, alphabet - 1));
    }
  }
  return absl::OkStatus();
}

}  // namespace kplan

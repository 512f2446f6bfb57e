#include "core/complexity/symbols.h"

#include "absl/status/status.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_format.h"

namespace kplan {

absl::Status CheckAlphabet(int alphabet) {
  if (alphabet < kMinAlphabet || alphabet > kMaxAlphabet) {
    return absl::InvalidArgumentError(
        absl::StrFormat("alphabet must be in %d..%d, got %d", kMinAlphabet,
                        kMaxAlphabet, alphabet));
  }
  return absl::OkStatus();
}

absl::Status ParseDigits(absl::string_view digits, int alphabet,
                         std::vector<Symbol>* out) {
  out->resize(digits.size());
  for (size_t i = 0; i < digits.size(); ++i) {
    const char c = digits[i];
    if (c < '0' || c > '9' || c - '0' >= alphabet) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "symbol '%s' at position %d is outside the alphabet 0..%d",
          absl::CHexEscape(digits.substr(i, 1)), i, alphabet - 1));
    }
    (*out)[i] = static_cast<Symbol>(c - '0');
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<Symbol>> ParseDigits(absl::string_view digits,
                                                int alphabet) {
  std::vector<Symbol> out;
  if (absl::Status s = ParseDigits(digits, alphabet, &out); !s.ok()) return s;
  return out;
}

std::string FormatDigits(absl::Span<const Symbol> symbols) {
  std::string out(symbols.size(), '0');
  for (size_t i = 0; i < symbols.size(); ++i) out[i] += symbols[i];
  return out;
}

std::optional<std::string> FormatDigits(absl::Span<const int> symbols,
                                        int alphabet) {
  if (alphabet > kMaxAlphabet) return std::nullopt;
  std::string out(symbols.size(), '0');
  for (size_t i = 0; i < symbols.size(); ++i) out[i] += symbols[i];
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

#include "core/util/quote.h"

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"

namespace kplan {
namespace {

bool IsBareLogChar(char c) {
  if (absl::ascii_isalnum(static_cast<unsigned char>(c))) return true;
  switch (c) {
    case '-':
    case '_':
    case '.':
    case ':':
    case '/':
    case '+':
    case '@':
    case '%':
    case '[':
    case ']':
      return true;
    default:
      return false;
  }
}

}  // namespace

std::string Quote(absl::string_view s, size_t max_bytes) {
  if (s.size() <= max_bytes)
    return absl::StrCat("\"", absl::CHexEscape(s), "\"");
  return absl::StrCat("\"", absl::CHexEscape(s.substr(0, max_bytes)), "...\" (",
                      s.size(), " bytes)");
}

std::string QuoteIfNeeded(absl::string_view s, size_t max_bytes) {
  bool bare = !s.empty() && s.size() <= max_bytes;
  for (size_t i = 0; bare && i < s.size(); ++i) bare = IsBareLogChar(s[i]);
  return bare ? std::string(s) : Quote(s, max_bytes);
}

std::string Truncate(absl::string_view s, size_t max_bytes) {
  if (s.size() <= max_bytes) return std::string(s);
  const std::string tail = absl::StrCat("... (", s.size(), " bytes)");
  const size_t keep = max_bytes > tail.size() ? max_bytes - tail.size() : 0;
  return absl::StrCat(s.substr(0, keep), tail);
}

}  // namespace kplan

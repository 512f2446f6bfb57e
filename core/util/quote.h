// Rendering strings a caller sent (table names, action names, any request
// text) for status messages and logs.
//
// A status message travels in HTTP/2 trailers, where gRPC refuses more than
// a few KiB, and a log line is read by terminals and parsers: a user string
// must never appear raw or unbounded in either. Quote() C-escapes it (so a
// newline or a terminal escape cannot forge a line) and keeps at most a
// prefix of it.
//
// Plain functions; thread-safe.
#ifndef KPLAN_CORE_UTIL_QUOTE_H_
#define KPLAN_CORE_UTIL_QUOTE_H_

#include <cstddef>
#include <string>

#include "absl/strings/string_view.h"

namespace kplan {

// Most bytes of a user string Quote() shows by default.
inline constexpr size_t kQuotePrefixBytes = 128;

// `s` C-escaped (absl::CHexEscape: \n, \", \\, \x1b...) between double
// quotes. Past `max_bytes` bytes of input only the first `max_bytes` are
// shown, followed by "..." inside the quotes and the original length:
//   Quote("stay")                 -> "stay"
//   Quote("a\nb")                 -> "a\nb"
//   Quote(std::string(9000, 'a')) -> "aa...a..." (9000 bytes)
// The result is printable ASCII, at most 4 * max_bytes + 40 bytes.
std::string Quote(absl::string_view s, size_t max_bytes = kQuotePrefixBytes);

// For `key=value` log fields: `s` itself when it is non-empty, at most
// `max_bytes` long and made only of [A-Za-z0-9] and "-_.:/+@%[]", otherwise
// Quote(s, max_bytes). "kplan-b4-d12" stays bare; "a b", "x\ny" and "" are
// quoted, so a value can neither split into two fields nor into two lines.
std::string QuoteIfNeeded(absl::string_view s,
                          size_t max_bytes = kQuotePrefixBytes);

// `s` when it is at most `max_bytes` long; otherwise its first bytes and
// "... (N bytes)" with N the original length, `max_bytes` in all. Does not
// escape: for text already built from escaped parts (a status message).
// REQUIRES: max_bytes >= 32.
std::string Truncate(absl::string_view s, size_t max_bytes);

}  // namespace kplan

#endif  // KPLAN_CORE_UTIL_QUOTE_H_

// kplan's command line: flags parsed into their absl flags without letting
// Abseil exit the process (every flag error is bad usage, exit status 2),
// and checks of flag values whose messages show the value as given.
#ifndef KPLAN_CLIENT_COMMAND_LINE_H_
#define KPLAN_CLIENT_COMMAND_LINE_H_

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/reflection.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace kplan::client {

// Sets the flags in argv[1..] (--name=value, --name value, --name and
// --noname for booleans, "--" ends the flags) and returns the positional
// arguments in order. Every problem is collected into one
// INVALID_ARGUMENT naming the flag and the text given: an unknown flag, a
// value that does not parse, a missing or empty value (Abseil's --flagfile
// and --fromenv are not kplan's: unknown flags). The usage flags
// (--help, --helpfull, --helpon, ...) are recorded for
// absl::flags_internal::HandleUsageFlags.
absl::StatusOr<std::vector<std::string>> ParseCommandLine(int argc,
                                                          char** argv);

// The names of the flags given on the command line, sorted.
std::vector<std::string> GivenFlags();

// OK iff every flag given is in `common` or `accepted`; else the
// INVALID_ARGUMENT naming the first other one, which `subcommand` would
// ignore.
absl::Status CheckFlagsApply(absl::string_view subcommand,
                             const std::vector<absl::string_view>& common,
                             const std::vector<absl::string_view>& accepted);

// The text given for flag `name` on the command line (its last occurrence),
// or, if it was not given, the flag's current value.
std::string GivenText(absl::string_view name);

// INVALID_ARGUMENT "--NAME must be RULE, got TEXT" with the text as given.
absl::Status FlagError(absl::string_view name, absl::string_view rule);

// The value of an optional numeric flag, or its error if given and below
// `min` (or, for doubles, not finite).
template <typename T>
absl::StatusOr<std::optional<T>> FlagAtLeast(
    const absl::Flag<std::optional<T>>& flag, T min) {
  const std::optional<T> value = absl::GetFlag(flag);
  if (!value.has_value()) return value;
  bool ok = *value >= min;
  if constexpr (std::is_floating_point_v<T>) ok = ok && std::isfinite(*value);
  if (!ok) {
    return FlagError(absl::GetFlagReflectionHandle(flag).Name(),
                     std::is_floating_point_v<T>
                         ? absl::StrCat("finite and >= ", min)
                         : absl::StrCat(">= ", min));
  }
  return value;
}

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_COMMAND_LINE_H_

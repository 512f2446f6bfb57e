#include "core/util/pem_file.h"

#include <string>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/util/read_file.h"

namespace kplan {
namespace {

// Whether a line of `pem` is "-----BEGIN <...><label>-----".
bool HasBlock(absl::string_view pem, absl::string_view label) {
  const std::string end = absl::StrCat(label, "-----");
  for (absl::string_view line : absl::StrSplit(pem, '\n')) {
    line = absl::StripTrailingAsciiWhitespace(line);  // CRLF files
    if (absl::StartsWith(line, "-----BEGIN ") && absl::EndsWith(line, end)) {
      return true;
    }
  }
  return false;
}

}  // namespace

absl::StatusOr<std::string> ReadPemFile(absl::string_view path,
                                        absl::string_view label,
                                        absl::string_view what) {
  absl::StatusOr<std::string> pem =
      ReadFileBounded(path, kMaxPemFileBytes, what);
  if (!pem.ok()) return pem.status();
  const std::string file =
      what.empty() ? std::string(path) : absl::StrCat(what, "=", path);
  if (!HasBlock(*pem, label)) {
    return absl::InvalidArgumentError(
        absl::StrCat(file, ": not a PEM file with a ", label,
                     " (-----BEGIN ...", label, "-----)"));
  }
  if (absl::StrContains(*pem, "ENCRYPTED PRIVATE KEY") ||
      absl::StrContains(*pem, "Proc-Type: 4,ENCRYPTED")) {
    return absl::InvalidArgumentError(
        absl::StrCat(file, ": the key is encrypted; give an unencrypted key"));
  }
  return pem;
}

}  // namespace kplan

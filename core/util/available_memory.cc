#include "core/util/available_memory.h"

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"
#include "core/util/read_file.h"

namespace kplan {
namespace {

// A number of bytes in a one-line file ("max" or unreadable: 0).
int64_t ReadBytes(const char* path) {
  absl::StatusOr<std::string> text = ReadFileBounded(path, kMaxProcFileBytes);
  int64_t value = 0;
  if (!text.ok() ||
      !absl::SimpleAtoi(absl::StripAsciiWhitespace(*text), &value) ||
      value <= 0) {
    return 0;
  }
  return value;
}

// "MemTotal: <kib> kB" of /proc/meminfo, in bytes (0 if unreadable).
int64_t MemTotal() {
  absl::StatusOr<std::string> text =
      ReadFileBounded("/proc/meminfo", kMaxProcFileBytes);
  if (!text.ok()) return 0;
  for (absl::string_view line : absl::StrSplit(*text, '\n')) {
    if (!absl::ConsumePrefix(&line, "MemTotal:")) continue;
    absl::ConsumeSuffix(&line, "kB");
    int64_t kib = 0;
    if (!absl::SimpleAtoi(absl::StripAsciiWhitespace(line), &kib)) return 0;
    return kib * 1024;
  }
  return 0;
}

}  // namespace

int64_t AvailableMemoryBytes() {
  int64_t bytes = MemTotal();
  for (const char* path : {"/sys/fs/cgroup/memory.max",
                           "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    const int64_t limit = ReadBytes(path);
    // cgroup v1 reports "no limit" as a huge number.
    if (limit > 0 && (bytes == 0 || limit < bytes)) bytes = limit;
  }
  return bytes;
}

}  // namespace kplan

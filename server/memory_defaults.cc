#include "server/memory_defaults.h"

#include <algorithm>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"
#include "core/util/read_file.h"

namespace kplan::server {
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

absl::Status ResolveMemoryCaps(ServerLimits& limits, const CacheSizes& caches) {
  if (limits.max_server_memory_bytes < 0 || limits.max_memory_bytes < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--max_server_memory_bytes and --max_memory_bytes must be >= 0 (0: "
        "derived), got %d and %d",
        limits.max_server_memory_bytes, limits.max_memory_bytes));
  }
  if (limits.max_concurrent_searches < 1) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--max_concurrent_searches must be >= 1, got %d",
                        limits.max_concurrent_searches));
  }
  if (limits.max_server_memory_bytes == 0) {
    const int64_t available = AvailableMemoryBytes();
    limits.max_server_memory_bytes =
        available > 0 ? available / 4 * 3 : kUnknownMemoryServerBytes;
  }
  const int64_t fixed = static_cast<int64_t>(
      caches.dp_bytes + caches.complexity_bytes + caches.arena_pool_bytes);
  const int64_t left = limits.max_server_memory_bytes - fixed;
  if (left <= 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--max_server_memory_bytes = %d leaves nothing for requests after "
        "the caches and the chunk pool (%d bytes: --dp_cache_bytes, "
        "--complexity_cache_bytes, --arena_pool_bytes)",
        limits.max_server_memory_bytes, fixed));
  }
  if (limits.max_memory_bytes == 0) {
    limits.max_memory_bytes = std::min(kMaxDerivedSearchMemoryBytes,
                                       left / limits.max_concurrent_searches);
  }
  if (limits.max_memory_bytes > left) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--max_memory_bytes = %d does not fit in --max_server_memory_bytes = "
        "%d less the caches and pool (%d bytes left)",
        limits.max_memory_bytes, limits.max_server_memory_bytes, left));
  }
  if (limits.max_response_bytes < 1024) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--max_response_bytes must be >= 1024, got %d",
                        limits.max_response_bytes));
  }
  return absl::OkStatus();
}

}  // namespace kplan::server

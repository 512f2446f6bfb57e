#include "server/memory_defaults.h"

#include <algorithm>

#include "absl/strings/str_format.h"
#include "core/util/available_memory.h"

namespace kplan::server {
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

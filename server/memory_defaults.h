// The memory the server may count on, for the defaults of its caps: the
// cgroup's limit (v2 memory.max or v1 memory.limit_in_bytes) when there is
// one, else the machine's MemTotal; and the caps derived from it.
#ifndef KPLAN_SERVER_MEMORY_DEFAULTS_H_
#define KPLAN_SERVER_MEMORY_DEFAULTS_H_

#include <cstdint>

#include "absl/status/status.h"
#include "server/server_limits.h"
#include "server/server_state.h"

namespace kplan::server {

// Bytes available to this process (cgroup limit or MemTotal); 0 if neither
// can be read.
int64_t AvailableMemoryBytes();

// Fills the caps left at 0 (their defaults): max_server_memory_bytes = 3/4
// of AvailableMemoryBytes() (kUnknownMemoryServerBytes if unknown);
// max_memory_bytes = what is left after the caches and pool, shared by
// max_concurrent_searches, at most kMaxDerivedSearchMemoryBytes.
// INVALID_ARGUMENT naming the flag when the caches and pool do not fit in the
// bound, or one search's cap does not fit in what is left.
absl::Status ResolveMemoryCaps(ServerLimits& limits, const CacheSizes& caches);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_MEMORY_DEFAULTS_H_

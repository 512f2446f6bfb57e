// The defaults of the server's memory caps, derived from what the process
// may count on (AvailableMemoryBytes, core/util/available_memory.h).
#ifndef KPLAN_SERVER_MEMORY_DEFAULTS_H_
#define KPLAN_SERVER_MEMORY_DEFAULTS_H_

#include <cstdint>

#include "absl/status/status.h"
#include "server/server_limits.h"
#include "server/server_state.h"

namespace kplan::server {

// Fills the caps left at 0 (their defaults): max_server_memory_bytes = 3/4
// of AvailableMemoryBytes() (kUnknownMemoryServerBytes if unknown);
// max_memory_bytes = what is left after the caches and pool, shared by
// max_concurrent_searches, at most kMaxDerivedSearchMemoryBytes.
// INVALID_ARGUMENT naming the flag when the caches and pool do not fit in the
// bound, or one search's cap does not fit in what is left.
absl::Status ResolveMemoryCaps(ServerLimits& limits, const CacheSizes& caches);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_MEMORY_DEFAULTS_H_

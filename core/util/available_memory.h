// AvailableMemoryBytes: the memory this process may count on, for default
// memory bounds: the cgroup's limit (v2 memory.max or v1
// memory.limit_in_bytes) when there is one, else the machine's MemTotal.
//
// Plain function; thread-safe (it only reads files).
#ifndef KPLAN_CORE_UTIL_AVAILABLE_MEMORY_H_
#define KPLAN_CORE_UTIL_AVAILABLE_MEMORY_H_

#include <cstdint>

namespace kplan {

// Bytes available to this process; 0 if neither can be read.
int64_t AvailableMemoryBytes();

}  // namespace kplan

#endif  // KPLAN_CORE_UTIL_AVAILABLE_MEMORY_H_

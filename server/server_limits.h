// ServerLimits: the caps kplan-server enforces on every request. Set once
// from flags at start-up, then read-only. The member initializers are the
// defaults, the flags' included (server/main.cc takes them from
// kDefaultLimits): one place for each.
#ifndef KPLAN_SERVER_SERVER_LIMITS_H_
#define KPLAN_SERVER_SERVER_LIMITS_H_

#include <cstdint>

namespace kplan::server {

// What ResolveMemoryCaps (memory_defaults.h) derives the caps left at 0
// from: the server's bound when the machine's memory cannot be read, and
// the most one search gets by default.
inline constexpr int64_t kUnknownMemoryServerBytes = int64_t{16} << 30;
inline constexpr int64_t kMaxDerivedSearchMemoryBytes = int64_t{4} << 30;

struct ServerLimits {
  int max_batch_sequences = 10000;
  int max_sequence_length = 100000;
  int max_message_bytes = 16 << 20;
  // What an automaton stores: |S| * |A| entries per layer, one layer for a
  // stationary automaton (every grid world), T + 1 layers otherwise.
  int64_t max_automaton_size = int64_t{1} << 26;
  // Per search: sequences handed out, node expansions, search memory (0:
  // derived, see ResolveMemoryCaps).
  int64_t max_results = 100000;
  int64_t max_nodes = int64_t{1} << 30;
  int64_t max_memory_bytes = 0;
  // Searches (Cops, Plan, Scap) running at once; more get RESOURCE_EXHAUSTED.
  int max_concurrent_searches = 8;
  // Bound on the whole server: running requests' memory budgets + caches +
  // the chunk pool (0: derived from the cgroup limit or the machine's
  // memory, see ResolveMemoryCaps). Checked at admission.
  int64_t max_server_memory_bytes = 0;
  // Largest response message; checked (estimated) before work starts.
  int64_t max_response_bytes = 16 << 20;
};

inline constexpr ServerLimits kDefaultLimits{};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SERVER_LIMITS_H_

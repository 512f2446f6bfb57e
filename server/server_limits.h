// ServerLimits: the caps kplan-server enforces on every request. Set once
// from flags at start-up, then read-only.
#ifndef KPLAN_SERVER_SERVER_LIMITS_H_
#define KPLAN_SERVER_SERVER_LIMITS_H_

#include <cstdint>

namespace kplan::server {

struct ServerLimits {
  int max_batch_sequences = 10000;
  int max_sequence_length = 100000;
  int max_message_bytes = 16 << 20;
  // |S| * |A| * (T + 1) of an automaton.
  int64_t max_automaton_size = int64_t{1} << 26;
  // Per search: sequences handed out, node expansions, search memory.
  int64_t max_results = 100000;
  int64_t max_nodes = int64_t{1} << 30;
  int64_t max_memory_bytes = int64_t{4} << 30;
  // Searches (Cops, Plan, Scap) running at once; more get RESOURCE_EXHAUSTED.
  int max_concurrent_searches = 8;
  // Bound on the whole server: running requests' memory budgets + caches +
  // the chunk pool (main.cc derives the default from the cgroup limit or the
  // machine's memory). Checked at admission.
  int64_t max_server_memory_bytes = int64_t{16} << 30;
  // Largest response message; checked (estimated) before work starts.
  int64_t max_response_bytes = 16 << 20;
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SERVER_LIMITS_H_

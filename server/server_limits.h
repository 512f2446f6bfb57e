// ServerLimits: the caps kplan-server enforces on every request. Set once
// from flags at start-up, then read-only.
#ifndef KPLAN_SERVER_SERVER_LIMITS_H_
#define KPLAN_SERVER_SERVER_LIMITS_H_

namespace kplan::server {

struct ServerLimits {
  int max_batch_sequences = 10000;
  int max_sequence_length = 100000;
  int max_message_bytes = 16 << 20;
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_SERVER_LIMITS_H_

#include "server/admission.h"

#include <algorithm>

#include "absl/strings/str_format.h"
#include "absl/time/time.h"

namespace kplan::server {

absl::StatusOr<std::unique_ptr<Admission>> Admission::Admit(
    ServerState& state, grpc::ServerContext* context, int64_t memory_bytes,
    int64_t work_memory_bytes, int64_t max_nodes, bool slot,
    std::unique_ptr<ServerMemory::Lease> build) {
  const int64_t capacity = state.memory.capacity();
  if (memory_bytes > capacity) {
    return absl::ResourceExhaustedError(absl::StrFormat(
        "this request needs %d bytes of memory, more than the %d bytes this "
        "server gives all running requests (--max_server_memory_bytes less "
        "the caches and the chunk pool); lower budget.max_memory_bytes or "
        "the request's size",
        memory_bytes, capacity));
  }
  const int64_t built = build != nullptr ? build->units() : 0;
  std::unique_ptr<Admission> admission(
      new Admission(state, std::max<int64_t>(0, memory_bytes - built), slot,
                    std::move(build)));
  if (!admission->slot_.ok()) {
    return absl::ResourceExhaustedError(
        absl::StrFormat("%d searches are running, this server's limit "
                        "(--max_concurrent_searches); retry later",
                        state.slots.capacity()));
  }
  if (!admission->memory_.ok()) {
    return absl::ResourceExhaustedError(absl::StrFormat(
        "this request needs %d bytes of memory; %d of the %d bytes this "
        "server gives running requests (--max_server_memory_bytes) are "
        "reserved; retry later",
        memory_bytes, state.memory.used(), capacity));
  }
  WorkLimits limits;
  limits.deadline = absl::FromChrono(context->deadline());
  // At least one byte: 0 would mean "no cap".
  limits.max_memory_bytes = std::max<int64_t>(1, work_memory_bytes);
  limits.max_nodes = max_nodes;
  admission->budget_ = std::make_unique<WorkBudget>(
      limits, nullptr, [context] { return context->IsCancelled(); });
  return admission;
}

absl::Status ReserveBuild(ServerState& state, int64_t bytes,
                          std::unique_ptr<ServerMemory::Lease>& lease) {
  if (bytes > state.limits.max_memory_bytes) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "building this automaton takes %d bytes, more than this server's "
        "--max_memory_bytes = %d for a whole request; shrink the automaton",
        bytes, state.limits.max_memory_bytes));
  }
  lease = std::make_unique<ServerMemory::Lease>(&state.memory, bytes);
  if (!lease->ok()) {
    lease.reset();
    return absl::ResourceExhaustedError(absl::StrFormat(
        "building this automaton takes %d bytes of memory; %d of the %d "
        "bytes this server gives running requests (--max_server_memory_bytes) "
        "are reserved; retry later",
        bytes, state.memory.used(), state.memory.capacity()));
  }
  return absl::OkStatus();
}

}  // namespace kplan::server

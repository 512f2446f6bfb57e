// Admission: what a request holds while it works — a search slot and its
// memory reservation — and the one budget its work polls.
//
// Taken only after the request has been validated (an invalid request gets
// its INVALID_ARGUMENT even while the server is busy). Admit() refuses with
// RESOURCE_EXHAUSTED naming the flag when no slot is free or the memory does
// not fit (see ServerMemory). The budget stops at the call's deadline, when
// the client cancels or the server cancels calls at shutdown (the context is
// polled at most every WorkBudget::kPollInterval), and at the reserved
// memory.
#ifndef KPLAN_SERVER_ADMISSION_H_
#define KPLAN_SERVER_ADMISSION_H_

#include <cstdint>
#include <memory>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/budget/work_budget.h"
#include "grpcpp/grpcpp.h"
#include "server/server_memory.h"
#include "server/server_state.h"

namespace kplan::server {

class Admission {
 public:
  // `memory_bytes`: everything the request may allocate, reserved from
  // ServerMemory; `work_memory_bytes` (<= memory_bytes): the cap of
  // budget(), which its work (DP, searches, SCAP) is charged to as it grows
  // (memory_bytes when the request charges its built automaton to it too,
  // as the searches and Scap do; less when what is already allocated is
  // left out); `max_nodes`: its node budget (0: none). `slot`: whether it takes
  // a search slot. `build`: what building the request's automaton reserved
  // (ReserveBuild), part of memory_bytes: the admission keeps it and reserves
  // only the rest.
  static absl::StatusOr<std::unique_ptr<Admission>> Admit(
      ServerState& state, grpc::ServerContext* context, int64_t memory_bytes,
      int64_t work_memory_bytes, int64_t max_nodes, bool slot = true,
      std::unique_ptr<ServerMemory::Lease> build = nullptr);

  WorkBudget& budget() { return *budget_; }
  int64_t memory_bytes() const {
    return memory_.units() + (build_ != nullptr ? build_->units() : 0);
  }

 private:
  Admission(ServerState& state, int64_t memory_bytes, bool slot,
            std::unique_ptr<ServerMemory::Lease> build)
      : slot_(slot ? &state.slots : nullptr, 1),
        build_(std::move(build)),
        memory_(&state.memory, memory_bytes) {}

  Capacity::Lease slot_;
  std::unique_ptr<ServerMemory::Lease> build_;
  ServerMemory::Lease memory_;
  std::unique_ptr<WorkBudget> budget_;
};

// Memory for building a request's automaton before it is admitted (see
// BuildReservation in core/requests/build_cost.h), held by `lease` until the
// caller hands it to Admit().
// INVALID_ARGUMENT when it exceeds --max_memory_bytes (no budget could hold the
// automaton); RESOURCE_EXHAUSTED when the server's memory is in use, before
// anything is built.
absl::Status ReserveBuild(ServerState& state, int64_t bytes,
                          std::unique_ptr<ServerMemory::Lease>& lease);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_ADMISSION_H_
